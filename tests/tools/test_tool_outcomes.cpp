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
#include "model/scenes/figures.h"

#include <QtTest>
#include <map>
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
    void heatOnlyUnderTheBrush_data() { addCases(kStrokeCases); }
    void heatOnlyUnderTheBrush();
    void cutLeavesTwoCleanPieces_data();
    void cutLeavesTwoCleanPieces();
    void cutSlitsTheSphere_data();
    void cutSlitsTheSphere();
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

/// The aimed path of a stroke (Bench::aimed at each pointer sample).
std::vector<Vec3> aimedPath(const Bench& b, const tools::Pointer& from, const tools::Pointer& to, int moves) {
    std::vector<Vec3> out;
    for (const tools::Pointer& p : samples(from, to, moves)) out.push_back(b.aimed(p.x, p.y));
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

/// A straight cut's line in the sheet's plane z = 0: a point of it and its
/// unit direction; side() is the signed distance from it.
struct CutLine {
    Vec3 origin, along;
    double side(const Vec3& p) const { return (p - origin).dot(Vec3(-along.y(), along.x(), 0)); }
};

/// What a cut along a line left: the pieces of its triangulated surface
/// and whether each lies wholly on one side; its two largest components
/// (neighbours within 1.5 r0) and whether each lies wholly on one side, the particles
/// in neither (strays) and how many of them the knife heated, the nearest
/// particles of the two pieces, the nearest to the path, the particles
/// lost, and the mesh.
struct CutResult {
    int components = 0, strays = 0, hotStrays = 0, lost = 0, count = 0, surfacePieces = 0, fragments = 0;
    bool sidesApart = false, surfaceApart = false;
    double gap = 1e9, closest = 1e9;
    TopologyReport mesh;
};
CutResult measureCut(const World& w, const CutLine& line, int before) {
    CutResult r;
    const ParticleSet& s = w.particles();
    std::vector<int> label;
    r.components = connectedComponents(s.p, 1.5, &label);
    std::vector<int> size(r.components, 0);
    for (int l : label) ++size[l];
    std::vector<int> order(r.components);
    for (int c = 0; c < r.components; ++c) order[c] = c;
    std::sort(order.begin(), order.end(), [&](int a, int b) { return size[a] > size[b]; });
    auto pieceOf = [&](int i) { return r.components < 2 ? -1 : label[i] == order[0] ? 0 : label[i] == order[1] ? 1 : -1; };
    r.count = s.size();
    r.lost = before - s.size();
    int side[2] = {0, 0};
    for (int i = 0; i < s.size(); ++i) {
        const double x = line.side(s.p[i]);
        r.closest = std::min(r.closest, std::abs(x));
        const int k = pieceOf(i);
        if (k < 0) {
            ++r.strays;
            r.hotStrays += s.heat[i] > 0;
            continue;
        }
        side[k] |= x < 0 ? 1 : 2;
        for (int j = 0; j < i; ++j)
            if (pieceOf(j) >= 0 && pieceOf(j) != k) r.gap = std::min(r.gap, (s.p[i] - s.p[j]).norm());
    }
    r.sidesApart = r.components >= 2 && (side[0] == 1 || side[0] == 2) && (side[1] == 1 || side[1] == 2) && side[0] != side[1];
    const Mesh m = triangulate(w);
    r.mesh = analyze(m);
    // the surface's pieces: the triangulation's, each wholly on one side
    std::vector<int> parent(m.vertices.size());
    for (std::size_t v = 0; v < parent.size(); ++v) parent[v] = int(v);
    auto root = [&](int v) {
        while (parent[v] != v) v = parent[v] = parent[parent[v]];
        return v;
    };
    for (const Face& f : m.faces)
        for (int e = 1; e < 3; ++e) parent[root(f[e])] = root(f[0]);
    std::map<int, int> surfaceSide;
    std::map<int, std::set<int>> surfaceVertices;
    for (const Face& f : m.faces)
        for (int v : f) {
            surfaceSide[root(v)] |= line.side(m.vertices[v]) < 0 ? 1 : 2;
            surfaceVertices[root(v)].insert(v);
        }
    r.surfacePieces = int(surfaceSide.size());
    // the two largest pieces, one wholly on each side
    std::vector<std::pair<int, int>> bySize;   // vertices, root
    for (const auto& [piece, vs] : surfaceVertices) bySize.push_back({int(vs.size()), piece});
    std::sort(bySize.rbegin(), bySize.rend());
    r.surfaceApart = bySize.size() >= 2 && surfaceSide[bySize[0].second] + surfaceSide[bySize[1].second] == 3 &&
                     surfaceSide[bySize[0].second] != 3;
    for (std::size_t k = 2; k < bySize.size(); ++k) r.fragments += bySize[k].first;
    return r;
}


/// The width of a slit cut along `path` on a sphere about `centre`: the
/// nearest pair of particles on opposite sides of the path's middle three
/// fifths (each within 3 r0 of it; the side by the cross of the path's
/// direction and the sphere's normal there).
double slitWidth(const std::vector<Vec3>& p, const std::vector<Vec3>& path, const Vec3& centre) {
    const std::size_t skip = path.size() / 5;
    std::vector<Vec3> side[2];
    for (const Vec3& x : p) {
        std::size_t k = 0;
        for (std::size_t j = 1; j < path.size(); ++j)
            if ((x - path[j]).norm() < (x - path[k]).norm()) k = j;
        if (k < skip || k + skip >= path.size() || (x - path[k]).norm() > 3) continue;
        const Vec3 across = (path[k + 1] - path[k - 1]).cross(path[k] - centre);
        side[(x - path[k]).dot(across) < 0 ? 0 : 1].push_back(x);
    }
    double width = 1e9;
    for (const Vec3& a : side[0])
        for (const Vec3& c : side[1]) width = std::min(width, (a - c).norm());
    return width;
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
    auto b = open(Shape(shape) == Shape::Sheet ? creaseSheet() : sphereWorld(), Shape(shape), ViewKind(view));
    tools::Tool& crease = b->tool("crease");
    const double width = crease.param("width");
    const auto [from, to] = strokeAcross(*b);
    const int moves = 20;
    b->ctx->record(true);
    b->ctx->drag(crease, from, to, moves);
    b->ctx->record(false);
    const std::vector<EditRecord> rs = b->ctx->records();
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
        for (const Vec3& p : w.particles().p) top = std::max(top, std::abs(p.z()));
        qInfo("crease %s: flat after 300 steps to max |z| = %.2e r0", QTest::currentDataTag(), top);
        QVERIFY(top < 1e-3);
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
    const ParticleSet& s = w.particles();
    auto rows = [&](auto&& in) { return [&s, in](int i) { return in(rowOf(s.id[i])); }; };
    const double across = angleBetween(s, rows([](int r) { return r == 6; }), rows([](int r) { return r == 8; }));
    const double fold = angleBetween(s, rows([](int r) { return r <= 5; }), rows([](int r) { return r >= 9; }));
    qInfo("crease fold: %.1f deg between the halves, %.1f deg between the rows flanking the crease", fold, across);
    QVERIFY(std::abs(fold - 60) < 3);
    QVERIFY(across > 45);
}

// Heat only under the brush: each heat edit changes heat alone; the heated
// particles lie within the brush radius of the aimed path (plus 0.25 r0,
// the depth inference as above) and every particle within the radius less
// 0.25 r0 is heated, to the brush's amount.
void TestToolOutcomes::heatOnlyUnderTheBrush() {
    QFETCH(int, shape);
    QFETCH(int, view);
    auto b = open(Shape(shape) == Shape::Sheet ? sheetWorld() : sphereWorld(), Shape(shape), ViewKind(view));
    tools::Tool& heat = b->tool("heat");
    QVERIFY(heat.setParam("radius", 1.5) && heat.setParam("amount", 0.8));
    const auto [from, to] = strokeAcross(*b);
    const int moves = 20;
    b->ctx->record(true);
    b->ctx->drag(heat, from, to, moves);
    b->ctx->record(false);
    const std::vector<EditRecord> rs = b->ctx->records();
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
    QCOMPARE(b->doc->undoStack().count(), 1);
    QVERIFY(b->undoAllRestores());
}

void TestToolOutcomes::cutLeavesTwoCleanPieces_data() {
    QTest::addColumn<int>("shape");
    QTest::addColumn<int>("view");
    QTest::addColumn<double>("off");
    QTest::addColumn<double>("angle");
    QTest::addColumn<int>("paced");
    for (ViewKind v : {ViewKind::Top, ViewKind::Orbit}) {
        const QString view = QString("sheet ") + viewName(v);
        QTest::newRow(qPrintable(view + ", from 0.5 r0 off")) << int(Shape::Sheet) << int(v) << 0.5 << 0.0 << 0;
        QTest::newRow(qPrintable(view + ", from 6 r0 off")) << int(Shape::Sheet) << int(v) << 6.0 << 0.0 << 0;
        QTest::newRow(qPrintable(view + ", 40 degrees")) << int(Shape::Sheet) << int(v) << 6.0 << 40.0 << 0;
        QTest::newRow(qPrintable(view + ", 300 steps an event")) << int(Shape::Sheet) << int(v) << 6.0 << 0.0 << 300;
        QTest::newRow(qPrintable(view + ", 40 degrees, 300 steps an event"))
            << int(Shape::Sheet) << int(v) << 6.0 << 40.0 << 300;
    }
}

// Cut: a stroke across the sheet through (0.3, 0), along y or turned from it
// by an angle, loses no more particles than lay within the blade's half
// width of the stroke and leaves two clean pieces, one each side, beyond
// each other's reach (below). The stroke starts and ends just off the
// sheet's edges, or well off them, where no particle is drawn near the
// pointer (as a person slices through a sheet; before the stroke followed
// the sheet's plane there, a stroke from 6 r0 off in the orbited view took
// 55 particles where the blade covered 50, and by hand in the editor a
// diagonal one crumpled the sheet). The stroke is drawn as fast as the
// events come, or paced: the solver takes 300 steps between two events, as
// in the editor, where it runs at thousands of steps a second (before each
// blade cleared its earlier ones again, the slit zipped shut behind the
// knife: one piece at 50 steps an event, rims 1.9 r0 apart at 300).
void TestToolOutcomes::cutLeavesTwoCleanPieces() {
    QFETCH(int, shape);
    QFETCH(int, view);
    QFETCH(double, off);
    QFETCH(double, angle);
    QFETCH(int, paced);
    auto b = open(sheetWorld(), Shape(shape), ViewKind(view), 200, paced);
    tools::Tool& cut = b->tool("cut");
    const double halfWidth = cut.param("width"), turn = angle * M_PI / 180;
    const CutLine line{Vec3(0.3, 0, 0), Vec3(-std::sin(turn), std::cos(turn), 0)};
    double lo = 1e9, hi = -1e9;   // where the line enters and leaves the sheet
    for (const Vec3& p : b->doc->host().snapshot()->p)
        if (std::abs(line.side(p)) < 1) {
            lo = std::min(lo, (p - line.origin).dot(line.along));
            hi = std::max(hi, (p - line.origin).dot(line.along));
        }
    b->ctx->record(true);
    b->ctx->drag(cut, b->ctx->at(line.origin + (lo - off) * line.along), b->ctx->at(line.origin + (hi + off) * line.along), 30);
    b->ctx->record(false);
    const std::vector<EditRecord> rs = b->ctx->records();
    QVERIFY(!rs.empty());
    const ParticleSet& at = rs.front().before;
    int covered = 0;
    for (const Vec3& p : at.p) covered += std::abs(line.side(p)) < halfWidth;
    // what the cut leaves, 100 steps on (the solver running), and later
    QVERIFY(b->run(100));
    const CutResult left = measureCut(b->pause(), line, at.size());
    b->resume();
    QVERIFY(b->run(300));
    const CutResult later = measureCut(b->pause(), line, at.size());
    for (const CutResult* r : {&left, &later})
        qInfo("cut %s, %d steps on: surface in %d pieces (%s), %d components, %d strays (%d heated), %d lost, the "
              "blade's width covered %d; gap %.3f r0 (cutoff 2.5), nearest to the path %.3f r0; mesh: %d of %d "
              "particles, %d components, %d loops, %d non-manifold edges", QTest::currentDataTag(), r == &left ? 100 : 400, r->surfacePieces,
              r->surfaceApart ? "one each side" : "not one each side", r->components, r->strays,
              r->hotStrays, r->lost, covered, r->gap, r->closest, r->mesh.vertices, r->count, r->mesh.components,
              r->mesh.boundaryLoops, r->mesh.nonManifoldEdges);
    QVERIFY(left.lost >= 0 && left.lost <= covered);
    // Two clean pieces, one each side, 100 and 400 steps on: the surface in
    // exactly two pieces with a rim each, every particle in it, no stray,
    // none within 0.5 r0 of the path, and the pieces beyond each other's reach
    // (before the knife thinned what it pushed onto its faces, about one cut
    // in 15 re-welded and most left 1-3 strays: the pushed band, squeezed
    // into one row, buckled into the gap as it relaxed)
    for (const CutResult* r : {&left, &later}) {
        const QByteArray when = QByteArray::number(r == &left ? 100 : 400) + " steps on";
        QVERIFY2(r->surfaceApart && r->sidesApart, when.constData());
        QVERIFY2(r->components == 2 && r->strays == 0, when.constData());
        QVERIFY2(r->surfacePieces == 2 && r->mesh.boundaryLoops == 2, when.constData());
        QVERIFY2(r->mesh.vertices == r->count && r->mesh.nonManifoldEdges == 0, when.constData());
        QVERIFY2(r->closest > 0.5 && r->gap > 2.5, when.constData());
    }
    QCOMPARE(b->doc->undoStack().count(), 1);
    QVERIFY(b->undoAllRestores());
}

void TestToolOutcomes::cutSlitsTheSphere_data() {
    addCases({{Shape::Sphere, ViewKind::Top}, {Shape::Sphere, ViewKind::Front}, {Shape::Sphere, ViewKind::Orbit}});
}

// Cut on the sphere: a stroke across its face (1.2 of its drawn radius)
// opens a slit along the stroke: 100 steps on the surface (its
// triangulation) is one piece with one rim, the slit, and no more particles
// are lost than lay within the blade's half width of the aimed path, no
// particle leaves the surface and the slit stays open (below).
void TestToolOutcomes::cutSlitsTheSphere() {
    QFETCH(int, shape);
    QFETCH(int, view);
    auto b = open(sphereWorld(), Shape(shape), ViewKind(view));
    tools::Tool& cut = b->tool("cut");
    const double halfWidth = cut.param("width");
    const auto [from, to] = strokeAcross(*b);
    const int moves = 20;
    b->ctx->record(true);
    b->ctx->drag(cut, from, to, moves);
    b->ctx->record(false);
    const std::vector<EditRecord> rs = b->ctx->records();
    QVERIFY(!rs.empty());
    const std::vector<Vec3> path = aimedPath(*b, from, to, moves);
    int covered = 0;
    for (const Vec3& p : rs.front().before.p) covered += distanceToPolyline(p, path) < halfWidth;
    QVERIFY(b->run(100));
    const World w = b->pause();
    const double width = slitWidth(w.particles().p, path, b->centre);
    const int pieces = connectedComponents(w.particles().p, 1.5);
    const TopologyReport t = analyze(triangulate(w));
    const int lost = rs.front().before.size() - w.particles().size();
    b->resume();
    QVERIFY(b->run(900));
    const double widthLater = slitWidth(b->pause().particles().p, path, b->centre);
    qInfo("cut %s: %d lost, the blade's width covered %d; the slit's middle %.3f r0 wide, %.3f 1000 steps on; %d "
          "piece(s); mesh: %d of %d particles, %d components, %d loops, %d non-manifold edges", QTest::currentDataTag(),
          lost, covered, width, widthLater, pieces, t.vertices, w.particles().size(), t.components, t.boundaryLoops,
          t.nonManifoldEdges);
    QCOMPARE(t.components, 1);
    QCOMPARE(t.boundaryLoops, 1);
    QCOMPARE(t.nonManifoldEdges, 0);
    QVERIFY(lost >= 0 && lost <= covered);
    // clean rims: nothing thrown off (before the knife thinned what it pushed
    // onto its faces, 1-7 particles left the surface)
    QCOMPARE(pieces, 1);
    QCOMPARE(t.vertices, w.particles().size());
    // The slit stays open: its rims never within a neighbour's reach. The
    // sphere is made a little tight (0.975 r0), and the slit lets it out:
    // the rims bulge in and back. Measured in 8 runs from the top: 2.75-3.0
    // r0 wide 100 steps on, once 1.80 (then 2.52 1000 steps on).
    QVERIFY2(width > 1.5, qPrintable(QString("the slit %1 r0 wide").arg(width)));
    QVERIFY2(widthLater > 2, qPrintable(QString("the slit %1 r0 wide 1000 steps on").arg(widthLater)));
    QCOMPARE(b->doc->undoStack().count(), 1);
    QVERIFY(b->undoAllRestores());
}

// Stretch: grab a particle and drag it 4 r0 (on the sheet: sideways from
// the top, up from the front and the orbit; on the sphere: outwards on
// screen). The grabbed particle moves with the cursor at its depth; each
// other particle is moved by the tool's edits by the stated falloff,
// delta (1 - (d/R)^2)^2 with d its distance across the pull; as the stroke
// leaves it (the solver paused before the release) the surface is one
// piece with no hole wider than 2 r0 (widestHole: the largest empty circle
// through three particles around its centre; 1.15 r0 on the settled
// lattice) and the rule has added particles. What the surface does after
// the release is measured and reported (below).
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
    double cursorError = -1, openingAtRelease = 360, holeAtRelease = 1e9;
    int piecesAtRelease = 0, countAtRelease = 0;
    double closestAtRelease = 0;
    ParticleId grabbed = 0;
    Vec3 pinnedAt = Vec3::Zero();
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
        // at the depth the press read it at
        const double depth = cam.project(read->p[j]).z();
        const Vec3 cursor = views::pointAtDepth(cam, to.x, to.y, depth) - views::pointAtDepth(cam, from.x, from.y, depth);
        cursorError = (s->p[k] - pinnedAt - cursor).norm();
        // the surface as the stroke leaves it
        const World w = b->pause();
        openingAtRelease = widestOpening(w, pinnedAt, sheet ? 7 : 0);
        holeAtRelease = widestHole(w.particles().p);
        piecesAtRelease = connectedComponents(w.particles().p, 1.5);
        countAtRelease = w.particles().size();
        closestAtRelease = spacingStats(nearestDistances(w.particles().p)).min;
        b->resume();
    });
    b->ctx->record(false);
    QVERIFY(grabbed);
    // the falloff, edit by edit, over the particles that were there before each
    double worst = 0;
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
        for (int i = 0; i < r.before.size(); ++i) {
            const int k = r.after.indexOf(r.before.id[i]);
            if (i == c || k < 0 || pinnedBefore.count(r.before.id[i])) continue;
            Vec3 across = r.before.p[i] - r.before.p[c];
            across -= across.dot(along) * along;
            const double u = std::min(1.0, across.norm() / radius), fall = (1 - u * u) * (1 - u * u);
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
    if (sheet) {
        // Printed, not asserted (still open): a sheet pulled out of its plane
        // sinks back with the particles the pull made and settles crumpled.
        double height = 0;
        for (const Vec3& p : settled.particles().p) height = std::max(height, std::abs(p.z()));
        const TopologyReport t = analyze(triangulate(settled));
        qInfo("stretch %s: 1200 steps on the sheet is %.2f r0 out of its plane; its mesh has genus %d, %d loops, %d "
              "non-manifold vertices", QTest::currentDataTag(), height, t.genus, t.boundaryLoops, t.nonManifoldVertices);
    }
    Vec3 holeAt = Vec3::Zero();
    const double holeSettled = widestHole(settled.particles().p, &holeAt);
    qInfo("stretch %s: cursor error %.2e r0; falloff: worst deviation %.2e of the step over %d pulls within R/2",
          QTest::currentDataTag(), cursorError, worst, pulled);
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
    QVERIFY(countAtRelease > before);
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
    QCOMPARE(b->doc->undoStack().count(), 1);
    QVERIFY(b->undoAllRestores());
}

QTEST_GUILESS_MAIN(TestToolOutcomes)
#include "test_tool_outcomes.moc"
