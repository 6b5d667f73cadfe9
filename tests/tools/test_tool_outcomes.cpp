// SPDX-License-Identifier: GPL-3.0-or-later
// The outcome each tool promises (issue 20), driven by pointer presses,
// moves and releases in view pixels through a fake context (fake_context.h)
// in the Top, Front and an orbited view, on a settled sheet and a sphere,
// with the solver running. Each test also undoes everything and checks the
// world is the one the first stroke started from. Measurements are taken
// either on particles the tool holds pinned, or on the solver paused, or on
// the record of what a tool's edit did (taken around the edit itself), never
// on a world the solver keeps stepping.
#include "outcome_bench.h"
#include "model/io/scene_file.h"
#include "model/scenes/figures.h"

#include <Eigen/Eigenvalues>
#include <numbers>
#include <QtTest>
#include <set>

using namespace surfel;
using namespace surfel::model;
using namespace surfel::test;

class TestToolOutcomes : public QObject {
    Q_OBJECT
private slots:
    void creaseMarksTheRowOnly_data() { addCases(kStrokeCases); }
    void creaseMarksTheRowOnly();
    void creasedSheetFoldsSharply();
    void creaseLeavesARumpledSheetAsItWas_data();
    void creaseLeavesARumpledSheetAsItWas();
    void heatOnlyUnderTheBrush_data() { addCases(kStrokeCases); }
    void heatOnlyUnderTheBrush();
    void stretchFollowsTheCursor_data();
    void stretchFollowsTheCursor();
};

namespace {

/// What an edit changed beyond what it may: positions, frames, velocities,
/// heat or flags (outside `flagMask`), or the particles themselves. Empty
/// when nothing else changed.
QString changedBeyond(const EditRecord& r, bool heatMay, std::uint8_t flagMask) {
    const ParticleSet &a = r.before, &b = r.after;
    if (a.id != b.id) return "the particles";
    for (int i = 0; i < a.size(); ++i) {
        if (a.p[i] != b.p[i]) return "a position";
        if (a.q[i].coeffs() != b.q[i].coeffs()) return "a frame";
        if (a.v[i] != b.v[i] || a.omega[i] != b.omega[i]) return "a velocity";
        if (!heatMay && a.heat[i] != b.heat[i]) return "a heat";
        if ((a.flags[i] ^ b.flags[i]) & ~flagMask) return "a flag";
    }
    return {};
}

/// The particles an edit changed in `f` (by id).
template <class F>
std::set<ParticleId> changedBy(const std::vector<EditRecord>& rs, F&& differs) {
    std::set<ParticleId> out;
    for (const EditRecord& r : rs)
        for (int i = 0; i < r.before.size(); ++i)
            if (differs(r.before, r.after, i)) out.insert(r.before.id[i]);
    return out;
}


/// The angle (degrees) between the mean normals of two sets of particles.
double angleBetween(const ParticleSet& s, auto&& inFirst, auto&& inSecond) {
    Vec3 a = Vec3::Zero(), c = Vec3::Zero();
    for (int i = 0; i < s.size(); ++i) {
        if (inFirst(i)) a += s.normal(i);
        if (inSecond(i)) c += s.normal(i);
    }
    return std::acos(std::clamp(a.normalized().dot(c.normalized()), -1.0, 1.0)) * 180 / M_PI;
}

/// The crease figure's sheet (15 rows of 14, row 7 on the x axis, bending
/// between nearest neighbours only) with its timeline stopped: flat, and
/// folded only when the timeline is played.
World creaseSheet() {
    World w = scenes::creaseScene(false);
    w.setPlaying(false);
    return w;
}
int rowOf(ParticleId id) { return int((id - 1) / 14); }

/// The sheet's extent along a direction.
double extentAlong(const std::vector<Vec3>& p, const Vec3& d) {
    double lo = 1e300, hi = -1e300;
    for (const Vec3& x : p) lo = std::min(lo, x.dot(d)), hi = std::max(hi, x.dot(d));
    return hi - lo;
}

}  // namespace

// The stroke marks its row and changes nothing else. On the crease
// figure's sheet (rows sqrt(3)/2 r0 apart, half width 0.6 r0) a stroke
// along row 7 must mark exactly that row; on the sphere the marked
// particles must be those within the half width of the aimed path, give or
// take 0.25 r0 (the tool infers the depth from the six nearest particles on
// screen, which on a sphere of radius 5.5 r0 lie up to ~0.1 r0 behind the
// surface under the pointer).
void TestToolOutcomes::creaseMarksTheRowOnly() {
    QFETCH(int, shape);
    QFETCH(int, view);
    QFETCH(bool, standing);
    auto b = open(Shape(shape) == Shape::Sheet ? creaseSheet() : sphereWorld(), Shape(shape), ViewKind(view), 200, 0,
                  standing);
    tools::Tool& crease = b->tool("crease");
    const double width = crease.param("width");
    const auto [from, to] = strokeAcross(*b);
    const int moves = 20;
    const std::vector<EditRecord> rs = b->ctx->recordedDrag(crease, from, to, moves);
    QVERIFY(!rs.empty());
    for (const EditRecord& r : rs) {
        const QString other = changedBeyond(r, false, ParticleFlag::Unoriented);
        QVERIFY2(other.isEmpty(), qPrintable("the crease changed " + other));
    }
    const std::set<ParticleId> marked = changedBy(rs, [](const ParticleSet& a, const ParticleSet& c, int i) {
        return !(a.flags[i] & ParticleFlag::Unoriented) && (c.flags[i] & ParticleFlag::Unoriented);
    });
    const ParticleSet& at = rs.front().before;
    int rowCount = 0, inside = 0, missed = 0, stray = 0;
    double farthest = 0;
    const std::vector<Vec3> path = aimedPath(*b, from, to, moves);
    for (int i = 0; i < at.size(); ++i) {
        const bool m = marked.count(at.id[i]);
        if (Shape(shape) == Shape::Sheet) {
            const bool inRow = rowOf(at.id[i]) == 7;
            rowCount += inRow;
            missed += inRow && !m;
            stray += m && !inRow;
        } else {
            const double d = distanceToPolyline(at.p[i], path);
            if (m) farthest = std::max(farthest, d);
            inside += d < width - 0.25;
            missed += d < width - 0.25 && !m;
            stray += m && d > width + 0.25;
        }
    }
    qInfo("crease %s: %d marked (row of %d / %d within the half width less 0.25 r0), %d missed, %d astray, "
          "farthest marked %.3f r0 from the aimed path", QTest::currentDataTag(), int(marked.size()), rowCount, inside,
          missed, stray, farthest);
    QCOMPARE(missed, 0);
    QCOMPARE(stray, 0);
    // not vacuous: on the sheet the row is 14; on the sphere the band of
    // 2 x 0.6 r0 along the 6.5 r0 of the stroke holds about 9
    QVERIFY(marked.size() >= (Shape(shape) == Shape::Sheet ? 14u : 5u));
    QCOMPARE(b->ctx->strokes(), 1);
    QCOMPARE(b->doc->undoStack().count(), 1);
    if (Shape(shape) == Shape::Sheet) {
        // flat until folded: the creased row has no bending terms, but the
        // forces of a flat sheet stay in its plane
        QVERIFY(b->run(300));
        const World w = b->pause();
        double top = 0;
        for (const Vec3& p : w.particles().p) top = std::max(top, std::abs(b->local(p).z()));
        qInfo("crease %s: flat after 300 steps to max |z| = %.2e r0", QTest::currentDataTag(), top);
        QVERIFY(top < 1e-3);
        verifyExportable(w);
    }
    QVERIFY(b->undoAllRestores());
}

// Then the fold is sharp as in the crease figure (test_figures): with the
// figure's hand folding the far half 60 degrees, the rows either side of
// the crease drawn by the tool (from the top, the solver running) are bent
// by more than 45 degrees, where without the crease they bend by under 30.
void TestToolOutcomes::creasedSheetFoldsSharply() {
    auto b = open(creaseSheet(), Shape::Sheet, ViewKind::Top);
    const auto [from, to] = strokeAcross(*b);
    b->ctx->drag(b->tool("crease"), from, to, 20);
    b->doc->edit([](World& w) { w.setPlaying(true); });   // the figure's pin and folding hand
    b->doc->sync();
    QElapsedTimer t;
    t.start();
    while (b->doc->host().snapshot()->playing && t.elapsed() < 120000) QThread::msleep(5);
    const World w = b->pause();
    QVERIFY(!w.playing());
    verifyExportable(w);
    const ParticleSet& s = w.particles();
    auto rows = [&](auto&& in) { return [&s, in](int i) { return in(rowOf(s.id[i])); }; };
    const double across = angleBetween(s, rows([](int r) { return r == 6; }), rows([](int r) { return r == 8; }));
    const double fold = angleBetween(s, rows([](int r) { return r <= 5; }), rows([](int r) { return r >= 9; }));
    qInfo("crease fold: %.1f deg between the halves, %.1f deg between the rows flanking the crease", fold, across);
    QVERIFY(std::abs(fold - 60) < 3);
    QVERIFY(across > 45);
}

// By hand the crease is drawn on the sheet the editor opens: the default
// scene, rumpled (its particles up to 0.1 r0 out of plane, frames tilted)
// and with the default parameters (bending between all neighbours within
// the cutoff). Creased along a row, between two rows (a band two rows wide),
// down the columns (a zigzag) or at 30 degrees, and left to the solver for
// 3000 steps, it must settle as the same sheet does uncreased: as flat and
// as wide across the stroke. Without orientation terms between the crease
// and its neighbours, the band was squeezed out of the sheet instead: 0.13
// to 0.57 r0 out of plane, down the columns 7.5 r0 narrower.
void TestToolOutcomes::creaseLeavesARumpledSheetAsItWas_data() {
    QTest::addColumn<int>("view");
    QTest::addColumn<double>("angle");    // of the stroke to the rows (degrees)
    QTest::addColumn<double>("offset");   // of the stroke from the sheet's middle row (r0)
    QTest::addColumn<bool>("standing");
    QTest::newRow("top, along a row") << int(ViewKind::Top) << 0.0 << 0.0 << false;
    QTest::newRow("top, between two rows") << int(ViewKind::Top) << 0.0 << 0.43 << false;
    QTest::newRow("orbit, between two rows") << int(ViewKind::Orbit) << 0.0 << 0.43 << false;
    QTest::newRow("top, down the columns") << int(ViewKind::Top) << 90.0 << 0.0 << false;
    QTest::newRow("orbit, at 30 degrees") << int(ViewKind::Orbit) << 30.0 << 0.0 << false;
    QTest::newRow("front, standing, at 30 degrees") << int(ViewKind::Front) << 30.0 << 0.0 << true;
}

void TestToolOutcomes::creaseLeavesARumpledSheetAsItWas() {
    QFETCH(int, view);
    QFETCH(double, angle);
    QFETCH(double, offset);
    QFETCH(bool, standing);
    const World scene = io::loadScene(SURFEL_SCENES "/default.surfel");
    QVERIFY(scene.particles().size() == 400 && scene.params().orientCutoff == 0);
    const int settle = 200, pace = 20, steps = 3000;
    auto b = open(scene, Shape::Sheet, ViewKind(view), settle, pace, standing);
    auto twin = open(scene, Shape::Sheet, ViewKind(view), settle, pace, standing);
    // the middle row of the sheet as it is now (in the sheet's coordinates)
    const World now = b->pause();
    std::vector<Vec3> p0;
    for (const Vec3& p : now.particles().p) p0.push_back(b->local(p));
    std::vector<double> ys;
    for (const Vec3& p : p0) ys.push_back(p.y());
    std::nth_element(ys.begin(), ys.begin() + ys.size() / 2, ys.end());
    const double a = angle * M_PI / 180;
    const Vec3 along(std::cos(a), std::sin(a), 0), across = b->pose * Vec3(-along.y(), along.x(), 0);
    const Vec3 mid = p0[Bench::nearest(p0, Vec3(0, ys[ys.size() / 2], 0))] + offset * Vec3::UnitY();
    b->resume();
    const int moves = 20;
    tools::Tool& crease = b->tool("crease");
    const std::uint64_t before = b->doc->host().steps();
    b->ctx->drag(crease, b->ctx->at(b->pose * (mid - 7 * along)), b->ctx->at(b->pose * (mid + 7 * along)), moves);
    const World creased = b->pause();
    int marked = 0;
    for (int i = 0; i < creased.particles().size(); ++i) marked += creased.particles().has(i, ParticleFlag::Unoriented);
    // the twin takes the same steps, uncreased
    QVERIFY(b->run(steps) && twin->run(int(b->doc->host().steps() - before)));
    const World w = b->pause(), u = twin->pause();
    verifyExportable(w);
    const double flat = outOfPlane(w.particles().p), flatTwin = outOfPlane(u.particles().p);
    const double wide = extentAlong(w.particles().p, across), wideTwin = extentAlong(u.particles().p, across);
    qInfo("crease %s: %d marked; after %d steps %.4f r0 out of plane (uncreased %.4f), %.3f r0 across (uncreased "
          "%.3f, %.3f before)",
          QTest::currentDataTag(), marked, steps, flat, flatTwin, wide, wideTwin, extentAlong(now.particles().p, across));
    QVERIFY(marked >= 10);
    QVERIFY(flat < flatTwin + 0.01);
    QVERIFY(std::abs(wide - wideTwin) < 0.05);
    QVERIFY(b->undoAllRestores());
}

// Heat only under the brush: each heat edit changes heat alone; the heated
// particles lie within the brush radius of the aimed path (plus 0.25 r0,
// the depth inference as above) and every particle within the radius less
// 0.25 r0 is heated, to the brush's amount.
void TestToolOutcomes::heatOnlyUnderTheBrush() {
    QFETCH(int, shape);
    QFETCH(int, view);
    QFETCH(bool, standing);
    auto b = open(Shape(shape) == Shape::Sheet ? sheetWorld() : sphereWorld(), Shape(shape), ViewKind(view), 200, 0,
                  standing);
    tools::Tool& heat = b->tool("heat");
    QVERIFY(heat.setParam("radius", 1.5) && heat.setParam("amount", 0.8));
    const auto [from, to] = strokeAcross(*b);
    const int moves = 20;
    const std::vector<EditRecord> rs = b->ctx->recordedDrag(heat, from, to, moves);
    QVERIFY(!rs.empty());
    for (const EditRecord& r : rs) {
        const QString other = changedBeyond(r, true, 0);
        QVERIFY2(other.isEmpty(), qPrintable("the heat brush changed " + other));
    }
    // the solver may reorder the particles between edits: matched by id
    const ParticleSet &at = rs.front().before, &after = rs.back().after;
    const std::vector<Vec3> path = aimedPath(*b, from, to, moves);
    int hot = 0, missed = 0, stray = 0, wrong = 0;
    double farthest = 0;
    for (int i = 0; i < at.size(); ++i) {
        const int k = after.indexOf(at.id[i]);
        QVERIFY2(k >= 0, "the heat brush removed a particle");
        const bool h = after.heat[k] > at.heat[i];
        const double d = distanceToPolyline(at.p[i], path);
        hot += h;
        if (h) farthest = std::max(farthest, d);
        missed += d < 1.5 - 0.25 && !h;
        stray += h && d > 1.5 + 0.25;
        wrong += h && after.heat[k] != 0.8;
    }
    qInfo("heat %s: %d heated, %d missed, %d astray, farthest heated %.3f r0 from the aimed path (radius 1.5)",
          QTest::currentDataTag(), hot, missed, stray, farthest);
    QCOMPARE(missed, 0);
    QCOMPARE(stray, 0);
    QCOMPARE(wrong, 0);
    QVERIFY(hot > 20);
    verifyExportable(b->pause());
    QCOMPARE(b->doc->undoStack().count(), 1);
    QVERIFY(b->undoAllRestores());
}

// Stretch: grab a particle and drag it 4 r0 (on the sheet: sideways from
// the top, up from the front and the orbit; on the sphere: outwards on
// screen). The grabbed particle moves with the cursor, on the plane
// through it that holds the surface's normal and faces the view (within 45
// degrees of the normal, at its depth); each other particle is moved by
// the tool's edits by the stated falloff, delta (1 - (d/R)^2)^2 with d its
// distance across the pull and R the tool's radius, widened as the pull
// grows to 2 sqrt(3 r0 |pull|); as the stroke leaves it (the solver paused
// before the release) the surface is one piece with no hole wider than
// 2 r0 (widestHole: the largest empty circle through three particles
// around its centre; 1.15 r0 on the settled lattice) and the rule has
// added particles where it was stretched. Let go, it keeps its shape and
// its mesh stays clean (below).
void TestToolOutcomes::stretchFollowsTheCursor_data() {
    QTest::addColumn<int>("shape");
    QTest::addColumn<int>("view");
    QTest::addColumn<int>("paced");
    for (const Case& c : kAllCases)
        for (int paced : {0, 100}) {
            const QString name = QString("%1 %2%3").arg(c.shape == Shape::Sheet ? "sheet" : "sphere", viewName(c.view),
                                                         paced ? ", 100 steps an event" : "");
            QTest::newRow(qPrintable(name)) << int(c.shape) << int(c.view) << paced;
        }
}

// Stretch: drawn as fast as the events come, or with the solver taking 100
// steps between two events (in the editor it takes hundreds).
void TestToolOutcomes::stretchFollowsTheCursor() {
    QFETCH(int, shape);
    QFETCH(int, view);
    const bool sheet = Shape(shape) == Shape::Sheet;
    QFETCH(int, paced);
    auto b = open(sheet ? sheetWorld() : sphereWorld(), Shape(shape), ViewKind(view), 200, paced);
    tools::Tool& stretch = b->tool("stretch");
    const double radius = stretch.param("radius");
    const views::Camera& cam = b->ctx->camera();
    const Vec3 right = cam.view().block<1, 3>(0, 0).transpose(), up = cam.view().block<1, 3>(1, 0).transpose();
    const SnapshotPtr s0 = b->doc->host().snapshot();
    Vec3 grab, dir;
    if (sheet) {
        grab = s0->p[Bench::nearest(s0->p, Vec3(0.3, 0.2, 0))];
        dir = ViewKind(view) == ViewKind::Top ? right : up;
    } else {
        // a front particle half way out on the drawn disc, pulled outwards
        const Vec3 c = cam.project(b->centre);
        const double r = (cam.project(b->centre + b->radius * right) - c).head<2>().norm();
        grab = s0->p[Bench::nearest(s0->p, b->aimed(c.x() + 0.45 * r, c.y() - 0.2 * r))];
        const Vec3 out = grab - b->centre;
        dir = (out - out.dot(cam.forward()) * cam.forward()).normalized();
    }
    const tools::Pointer from = b->ctx->at(grab), to = b->ctx->at(grab + 4 * dir);
    b->ctx->record(true);
    double cursorError = -1, offPull = 0, heightAtRelease = 0, openingAtRelease = 360, holeAtRelease = 1e9;
    int piecesAtRelease = 0, countAtRelease = 0;
    double closestAtRelease = 0;
    ParticleId grabbed = 0;
    Vec3 pinnedAt = Vec3::Zero(), pressNormal = Vec3::Zero();
    b->ctx->drag(stretch, from, to, 24, [&] {
        // the grabbed particle is the one the press pinned
        const std::vector<EditRecord> rs = b->ctx->records();
        for (int i = 0; !rs.empty() && i < rs.front().before.size(); ++i)
            if (!(rs.front().before.flags[i] & ParticleFlag::Fixed) && (rs.front().after.flags[i] & ParticleFlag::Fixed)) {
                grabbed = rs.front().before.id[i];
                pinnedAt = rs.front().before.p[i];
            }
        const SnapshotPtr s = b->doc->host().snapshot(), read = b->ctx->pressSnapshot();
        const auto k = std::find(s->id.begin(), s->id.end(), grabbed) - s->id.begin();
        const auto j = std::find(read->id.begin(), read->id.end(), grabbed) - read->id.begin();
        if (!grabbed || k == std::ptrdiff_t(s->id.size()) || j == std::ptrdiff_t(read->id.size())) return;
        // moved by the pointer's move on the plane through it (as the press
        // read it) that holds the surface's normal there, the mean of its
        // neighbours' within 1.5 r0, and faces the view; seen within 45
        // degrees of that normal, at the depth the press read it at
        Vec3 normal = Vec3::Zero();
        for (int m = 0; m < read->size(); ++m)
            if ((read->p[m] - read->p[j]).norm() <= 1.5) {
                const Vec3 nm = read->q[m] * Vec3::UnitZ();
                normal += nm.dot(read->q[j] * Vec3::UnitZ()) < 0 ? Vec3(-nm) : nm;
            }
        normal.normalize();
        pressNormal = normal;
        Vec3 eye, look;
        cam.ray(from.x, from.y, eye, look);
        const Vec3 facing = look - look.dot(normal) * normal;
        const double depth = cam.project(read->p[j]).z();
        const auto onDragPlane = [&](const tools::Pointer& at) -> Vec3 {
            if (facing.norm() < 0.7) return views::pointAtDepth(cam, at.x, at.y, depth);
            Vec3 o, d;
            cam.ray(at.x, at.y, o, d);
            return o + facing.dot(read->p[j] - o) / facing.dot(d) * d;
        };
        const Vec3 pulled = s->p[k] - pinnedAt;
        cursorError = (pulled - (onDragPlane(to) - onDragPlane(from))).norm();
        const Vec3 seen = cam.project(s->p[k]), was = cam.project(read->p[j]);
        if (sheet && ViewKind(view) == ViewKind::Top)
            offPull = std::abs(seen.z() - was.z());
        else if (sheet)
            offPull = std::acos(std::min(1.0, std::abs(pulled.z()) / pulled.norm())) * 180 / std::numbers::pi;
        heightAtRelease = 0;
        for (const Vec3& q : s->p) heightAtRelease = std::max(heightAtRelease, std::abs(q.z()));
        // the surface as the stroke leaves it
        const World w = b->pause();
        openingAtRelease = widestOpening(w, pinnedAt, sheet ? 7 : 0);
        holeAtRelease = widestHole(w.particles().p);
        verifyExportable(w);
        piecesAtRelease = connectedComponents(w.particles().p, 1.5);
        countAtRelease = w.particles().size();
        closestAtRelease = spacingStats(nearestDistances(w.particles().p)).min;
        b->resume();
    });
    b->ctx->record(false);
    QVERIFY(grabbed);
    // the falloff, edit by edit, over the particles that were there before each
    double worst = 0, widest = 0;
    int pulled = 0;
    const std::vector<EditRecord> rs = b->ctx->records();
    const int before = rs.front().before.size();
    std::set<ParticleId> pinnedBefore;   // the stroke pins what it pulls; the pull moves those too
    for (int i = 0; i < before; ++i)
        if (rs.front().before.flags[i] & ParticleFlag::Fixed) pinnedBefore.insert(rs.front().before.id[i]);
    for (const EditRecord& r : rs) {
        const int c = r.before.indexOf(grabbed), cAfter = r.after.indexOf(grabbed);
        if (c < 0 || cAfter < 0) continue;
        const Vec3 delta = r.after.p[cAfter] - r.before.p[c];
        if (delta.norm() == 0) continue;
        const Vec3 along = delta.normalized();
        // widened as the pull rises, so the tip is no sharper than 1.5 r0
        const double height = (r.after.p[cAfter] - pinnedAt).norm();
        const double R = std::max(radius, 2 * std::sqrt(3 * height));
        widest = std::max(widest, R);
        for (int i = 0; i < r.before.size(); ++i) {
            const int k = r.after.indexOf(r.before.id[i]);
            if (i == c || k < 0 || pinnedBefore.count(r.before.id[i])) continue;
            Vec3 across = r.before.p[i] - r.before.p[c];
            across -= across.dot(along) * along;
            const double u = std::min(1.0, across.norm() / R), fall = (1 - u * u) * (1 - u * u);
            worst = std::max(worst, (r.after.p[k] - r.before.p[i] - fall * delta).norm() / delta.norm());
            pulled += u < 0.5;
        }
    }
    QVERIFY(b->run(400));
    const World w = b->pause();
    const int pieces = connectedComponents(w.particles().p, 1.5);
    const double opening = widestOpening(w, pinnedAt, sheet ? 7 : 0), hole = widestHole(w.particles().p);
    // and once the ties have faded and the rule has stopped
    b->resume();
    QVERIFY(b->run(800));
    const World settled = b->pause();
    const int piecesSettled = connectedComponents(settled.particles().p, 1.5);
    double heightSettled = 0;
    for (const Vec3& p : settled.particles().p) heightSettled = std::max(heightSettled, std::abs(p.z()));
    const TopologyReport topo = analyze(triangulate(settled));
    qInfo("stretch %s: out of the sheet's plane %.2f r0 at the release, %.2f 1200 steps on; the mesh then has %d "
          "component(s), genus %d, %d loop(s), %d non-manifold vertices; grabbed particle %.2e %s off the pull",
          QTest::currentDataTag(), heightAtRelease, heightSettled, topo.components, topo.genus, topo.boundaryLoops,
          topo.nonManifoldVertices, offPull, sheet && ViewKind(view) != ViewKind::Top ? "degrees" : "r0");
    Vec3 holeAt = Vec3::Zero();
    const double holeSettled = widestHole(settled.particles().p, &holeAt);
    qInfo("stretch %s: cursor error %.2e r0; falloff (R up to %.2f r0): worst deviation %.2e of the step over %d "
          "pulls within R/2", QTest::currentDataTag(), cursorError, widest, worst, pulled);
    qInfo("stretch %s: at release %d -> %d particles, %d piece(s), widest opening %.0f deg, widest hole %.2f r0, "
          "closest pair %.3f r0", QTest::currentDataTag(), before, countAtRelease, piecesAtRelease, openingAtRelease,
          holeAtRelease, closestAtRelease);
    qInfo("stretch %s: 400 steps on %d particles, %d piece(s), widest opening %.0f deg, widest hole %.2f r0; "
          "1200 steps on %d particles, %d piece(s), widest hole %.2f r0 (%.1f r0 from the grab)",
          QTest::currentDataTag(), w.particles().size(), pieces, opening, hole, settled.particles().size(), piecesSettled,
          holeSettled, (holeAt - pinnedAt).norm());
    // the particle grabbed is the one under the pointer, in front (the sheet
    // edge on shows all its rows under the pointer)
    const double grabOff = (pinnedAt - grab).norm();
    qInfo("stretch %s: grabbed %.3f r0 from the particle under the pointer", QTest::currentDataTag(), grabOff);
    if (!(sheet && ViewKind(view) == ViewKind::Front)) QVERIFY(grabOff < 0.5);
    QVERIFY(cursorError >= 0 && cursorError < 1e-9);
    QVERIFY(worst < 1e-9);
    QVERIFY(pulled > 10);
    QCOMPARE(piecesAtRelease, 1);
    QVERIFY(holeAtRelease < 2);
    // the rule fills pairs from `fill` apart: where it made none, no
    // triangle of the surface has sides that long, so no hole is wider than
    // such a triangle's circumcircle (a gentle tent pulled fast stretches
    // the lattice short of that)
    const double fill = stretch.param("fill");
    QVERIFY(countAtRelease > before || holeAtRelease < 2 * fill / std::sqrt(3.0));
    // Let go, the tent sinks back as the ties fade, and stays whole: one
    // piece with no hole of 2 r0, 400 steps on and 1200 (past the fade and
    // the rule). Before the ties, with only the grabbed particle held, the
    // tent sank between events: at 100 steps an event the sheet pulled from
    // Front or the orbit was two pieces at the release and the sphere had
    // holes of 2.4 r0; and let go at once, even when drawn fast it often tore
    // (holes of 1.9 to 2.8 r0 400 steps on, under load a second piece).
    // A single vacancy is a hole 2 r0 across (its six neighbours about r0
    // from its centre), not wider; the rule leaves it, as the paper says.
    const double vacancy = 2.05;
    QCOMPARE(pieces, 1);
    QVERIFY(hole < vacancy);
    QCOMPARE(piecesSettled, 1);
    QVERIFY(holeSettled < vacancy);
    // Let go, the tent stays where it was let go (its ties are kept as the
    // world's springs), and its mesh is a clean disc (the sheet) or sphere.
    // Let go over 400 steps instead, a sheet pulled out of its plane sank
    // back with the particles the pull had made and settled crumpled (2.2 to
    // 3.8 r0 out of its plane, genus 7 to 12).
    QCOMPARE(topo.components, 1);
    QCOMPARE(topo.genus, 0);
    QCOMPARE(topo.boundaryLoops, sheet ? 1 : 0);
    verifyCleanMesh(topo);
    if (sheet && ViewKind(view) == ViewKind::Top) {
        QVERIFY(heightSettled < 0.05);   // slid within its plane, it stays flat
        QVERIFY(offPull < 1e-4);         // at the press's depth
    } else if (sheet) {
        QVERIFY(heightAtRelease > 3.9 && heightSettled > 0.95 * heightAtRelease);
        QVERIFY(offPull < 1);   // degrees: pulled out along the sheet's normal
    }
    QCOMPARE(b->doc->undoStack().count(), 1);
    QVERIFY(b->undoAllRestores());
}

QTEST_GUILESS_MAIN(TestToolOutcomes)
#include "test_tool_outcomes.moc"
