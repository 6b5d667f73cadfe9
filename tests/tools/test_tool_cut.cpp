// SPDX-License-Identifier: GPL-3.0-or-later
// The Cut tool's outcome through the fake context (as test_tool_outcomes):
// a stroke across the sheet leaves two clean pieces, one each side of it,
// losing no more than the blade's width covers; a stroke over the sphere
// slits it. Measured on the solver paused.
#include "outcome_bench.h"
#include "model/io/scene_file.h"

#include <QtTest>
#include <map>
#include <set>

using namespace surfel;
using namespace surfel::model;
using namespace surfel::test;

class TestToolCut : public QObject {
    Q_OBJECT
private slots:
    void cutLeavesTwoCleanPieces_data();
    void cutLeavesTwoCleanPieces();
    void cutSlitsTheSphere_data();
    void cutSlitsTheSphere();
    void slowStrokeCutsOnlyTheFront_data();
    void slowStrokeCutsOnlyTheFront();
};

namespace {

/// A straight cut's line in the sheet's plane z = 0 (in the sheet's own
/// coordinates, which `pose` turns into the world's): a point of it and its
/// unit direction; side() is the signed distance of a world point from it,
/// at() how far along it the point lies, point() the world point at t.
struct CutLine {
    Vec3 origin, along;
    Quat pose = Quat::Identity();
    double side(const Vec3& p) const { return (pose.conjugate() * p - origin).dot(Vec3(-along.y(), along.x(), 0)); }
    double at(const Vec3& p) const { return (pose.conjugate() * p - origin).dot(along); }
    Vec3 point(double t) const { return pose * (origin + t * along); }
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
    double gap = 1e9, closest = 1e9, flat = 0;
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
    r.flat = outOfPlane(s.p);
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

void TestToolCut::cutLeavesTwoCleanPieces_data() {
    QTest::addColumn<int>("shape");
    QTest::addColumn<int>("view");
    QTest::addColumn<double>("off");
    QTest::addColumn<double>("angle");
    QTest::addColumn<int>("paced");
    QTest::addColumn<bool>("standing");
    QTest::addColumn<int>("moves");
    QTest::addColumn<bool>("rumpled");
    const int sheet = int(Shape::Sheet);
    auto row = [](const QString& name, int shape, int view, double off, double angle, int paced, bool standing,
                  int moves = 30, bool rumpled = false) {
        QTest::newRow(qPrintable(name)) << shape << view << off << angle << paced << standing << moves << rumpled;
    };
    for (ViewKind v : {ViewKind::Top, ViewKind::Orbit}) {
        const QString view = QString("sheet ") + viewName(v);
        row(view + ", from 0.5 r0 off", sheet, int(v), 0.5, 0, 0, false);
        row(view + ", from 6 r0 off", sheet, int(v), 6, 0, 0, false);
        row(view + ", 40 degrees", sheet, int(v), 6, 40, 0, false);
        row(view + ", 300 steps an event", sheet, int(v), 6, 0, 300, false);
        row(view + ", 40 degrees, 300 steps an event", sheet, int(v), 6, 40, 300, false);
    }
    // A flick: the press beside the sheet and one move past its other side
    // (as Qt merges the moves of a fast stroke), the pointer over the sheet
    // at no event
    for (ViewKind v : {ViewKind::Top, ViewKind::Orbit})
        row(QString("sheet %1, a flick of one event").arg(viewName(v)), sheet, int(v), 3, 0, 0, false, 1);
    row("sheet orbit, a flick of one event at 40 degrees, 300 steps an event", sheet, int(ViewKind::Orbit), 3, 40, 300,
        false, 1);
    // As by hand in the editor: the default scene (rumpled, asleep), the
    // solver taking 1,000 or 2,000 steps between two events (it runs at
    // 30,000 steps a second beside the smooth render, whose events come
    // 30 to 60 times a second), and a stroke of 6 events
    const int orbit = int(ViewKind::Orbit);
    row("default scene orbit, 1000 steps an event", sheet, orbit, 6, 0, 1000, false, 30, true);
    row("default scene orbit, 40 degrees, 2000 steps an event", sheet, orbit, 6, 40, 2000, false, 30, true);
    row("default scene orbit, 6 events, 1000 steps an event", sheet, orbit, 6, 0, 1000, false, 6, true);
    row("default scene orbit, 40 degrees, 6 events, 2000 steps an event", sheet, orbit, 6, 40, 2000, false, 6, true);
    // from Front, on the sheet stood up to face it
    const int front = int(ViewKind::Front);
    row("sheet front, standing, from 0.5 r0 off", sheet, front, 0.5, 0, 0, true);
    row("sheet front, standing, 40 degrees", sheet, front, 6, 40, 0, true);
    row("sheet front, standing, 40 degrees, 300 steps an event", sheet, front, 6, 40, 300, true);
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
// knife: one piece at 50 steps an event, rims 1.9 r0 apart at 300). The
// default scene rows pace it as the editor does beside its smooth render
// (1,000 or 2,000 steps an event, 30 or 6 events): before the knife tied
// its rims while the stroke was drawn, the rims crept back between events
// and each blade pushed and thinned them again (105 lost where the blade
// covered 73; by hand a stroke along an edge crumpled the sheet). The
// pieces lie as flat as the sheet did (0.1 r0).
void TestToolCut::cutLeavesTwoCleanPieces() {
    QFETCH(int, shape);
    QFETCH(int, view);
    QFETCH(double, off);
    QFETCH(double, angle);
    QFETCH(int, paced);
    QFETCH(bool, standing);
    QFETCH(int, moves);
    QFETCH(bool, rumpled);
    auto b = open(rumpled ? io::loadScene(SURFEL_SCENES "/default.surfel") : sheetWorld(), Shape(shape), ViewKind(view),
                  200, paced, standing);
    tools::Tool& cut = b->tool("cut");
    const double halfWidth = cut.param("width"), turn = angle * M_PI / 180;
    const CutLine line{Vec3(0.3, 0, 0), Vec3(-std::sin(turn), std::cos(turn), 0), b->pose};
    double lo = 1e9, hi = -1e9;   // where the line enters and leaves the sheet
    for (const Vec3& p : b->doc->host().snapshot()->p)
        if (std::abs(line.side(p)) < 1) {
            lo = std::min(lo, line.at(p));
            hi = std::max(hi, line.at(p));
        }
    const std::vector<EditRecord> rs =
        b->ctx->recordedDrag(cut, b->ctx->at(line.point(lo - off)), b->ctx->at(line.point(hi + off)), moves);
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
              "particles, %d components, %d loops, %d non-manifold edges; %.3f r0 out of plane", QTest::currentDataTag(), r == &left ? 100 : 400, r->surfacePieces,
              r->surfaceApart ? "one each side" : "not one each side", r->components, r->strays,
              r->hotStrays, r->lost, covered, r->gap, r->closest, r->mesh.vertices, r->count, r->mesh.components,
              r->mesh.boundaryLoops, r->mesh.nonManifoldEdges, r->flat);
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
        QVERIFY2(r->flat < 0.1, when.constData());   // the pieces lie flat where the sheet did
        QVERIFY2(r->surfacePieces == 2 && r->mesh.boundaryLoops == 2, when.constData());
        QVERIFY2(r->mesh.vertices == r->count && r->mesh.nonManifoldEdges == 0, when.constData());
        QVERIFY2(r->closest > 0.5 && r->gap > 2.5, when.constData());
        verifyCleanMesh(r->mesh);
    }
    QCOMPARE(b->doc->undoStack().count(), 1);
    QVERIFY(b->undoAllRestores());
}

void TestToolCut::cutSlitsTheSphere_data() {
    addCases({{Shape::Sphere, ViewKind::Top}, {Shape::Sphere, ViewKind::Front}, {Shape::Sphere, ViewKind::Orbit}});
}

// Cut on the sphere: a stroke across its face (1.2 of its drawn radius)
// opens a slit along the stroke: 100 steps on the surface (its
// triangulation) is one piece with one rim, the slit, and no more particles
// are lost than lay within the blade's half width of the aimed path, no
// particle leaves the surface and the slit stays open (below).
void TestToolCut::cutSlitsTheSphere() {
    QFETCH(int, shape);
    QFETCH(int, view);
    auto b = open(sphereWorld(), Shape(shape), ViewKind(view));
    tools::Tool& cut = b->tool("cut");
    const double halfWidth = cut.param("width");
    const auto [from, to] = strokeAcross(*b);
    const int moves = 20;
    const std::vector<EditRecord> rs = b->ctx->recordedDrag(cut, from, to, moves);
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
    verifyCleanMesh(t);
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

void TestToolCut::slowStrokeCutsOnlyTheFront_data() {
    QTest::addColumn<int>("view");
    QTest::addColumn<double>("scale");
    for (ViewKind v : {ViewKind::Top, ViewKind::Front, ViewKind::Orbit})
        QTest::newRow(qPrintable(caseName({Shape::Sphere, v}))) << int(v) << 1.0;
    // the rule that keeps a stroke on its surface measures depths in r0
    for (double scale : {1e-3, 1e3})
        QTest::newRow(qPrintable(QString("%1 x%2").arg(caseName({Shape::Sphere, ViewKind::Front})).arg(scale)))
            << int(ViewKind::Front) << scale;
}

// A slow stroke over the sphere: the solver takes 100 steps between two
// pointer events a third of r0 apart, so the slit opens ahead of the
// pointer and the pointer's ray passes through it to the far side. The
// stroke stays on the surface it is drawn on: nothing on the far half is
// cut, and the slit is one hole. (The stroke followed the ray to the far
// side and its blade cut through the body: on CGAL's kitten a second hole
// 18 r0 from the first.)
void TestToolCut::slowStrokeCutsOnlyTheFront() {
    QFETCH(int, view);
    QFETCH(double, scale);
    World sphere = sphereWorld();
    scenes::scaleScene(sphere, scale);
    auto b = open(std::move(sphere), Shape::Sphere, ViewKind(view), 200, 100);
    const auto [from, to] = strokeAcross(*b);
    const World before = b->doc->worldNow();
    const Vec3 forward = b->ctx->viewDirection();
    b->ctx->drag(b->tool("cut"), from, to, 40);
    QVERIFY(b->run(100));
    const World after = b->pause();
    std::set<ParticleId> left(after.particles().id.begin(), after.particles().id.end());
    int lostFront = 0, lostBack = 0;
    const ParticleSet& s = before.particles();
    for (int i = 0; i < s.size(); ++i)
        if (!left.count(s.id[i])) ++((s.p[i] - b->centre).dot(forward) > 0 ? lostBack : lostFront);
    const TopologyReport t = analyze(triangulate(after));
    qInfo("cut %s slowly: %d lost on the near half, %d on the far half; %d component(s), %d loop(s)",
          QTest::currentDataTag(), lostFront, lostBack, t.components, t.boundaryLoops);
    QVERIFY(lostFront > 0);
    QCOMPARE(lostBack, 0);
    QCOMPARE(t.components, 1);
    QCOMPARE(t.boundaryLoops, 1);
    verifyCleanMesh(t);
}

QTEST_GUILESS_MAIN(TestToolCut)
#include "test_tool_cut.moc"
