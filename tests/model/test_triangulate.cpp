// SPDX-License-Identifier: GPL-3.0-or-later
// Triangulation by the empty-circumsphere rule and the topology report:
// the genus, components and boundaries of generated surfaces.
#include "mesh_checks.h"
#include "test_util.h"

#include "model/scenes/figures.h"
#include "model/scenes/generators.h"
#include "model/triangulate.h"

#include <QtTest>
#include <numbers>
#include <tuple>

using namespace surfel::model;
using namespace surfel::test;

namespace {

TopologyReport topologyOf(const World& w) { return analyze(triangulate(w.particles(), w.params().r0)); }

/// Oriented particles laid out by hand, triangulated at spacing 1 scaled by `scale`.
struct Oriented {
    std::vector<Vec3> p, n;
    void add(const Vec3& at, const Vec3& normal) {
        p.push_back(at);
        n.push_back(normal);
    }
    TopologyReport topology(double scale = 1) const {
        std::vector<Vec3> scaled(p);
        for (Vec3& x : scaled) x *= scale;
        return analyze(triangulate(scaled, n, std::vector<bool>(p.size(), true), scale));
    }
};

/// A hexagonal lattice of spacing 1 in the plane z, moved by `offset`: the points `keep` is true for.
template <class Keep>
void addLattice(Oriented& s, double z, const Vec3& normal, const Vec3& offset, Keep keep) {
    for (int i = -20; i <= 20; ++i)
        for (int j = -20; j <= 20; ++j) {
            const Vec3 at = Vec3(i + 0.5 * j, j * std::sqrt(3.0) / 2, z) + offset;
            if (keep(at)) s.add(at, normal);
        }
}

void relax(World& w, int steps) {
    for (int s = 0; s < steps; ++s) QVERIFY(w.step().ok);
}

}  // namespace

class TestTriangulate : public QObject {
    Q_OBJECT
private slots:
    void sphereIsClosedGenusZero();
    void torusHasGenusOne();
    void sheetHasOneBoundaryLoop();
    void cylinderHasTwoBoundaryLoops();
    void separateSheetsAreSeparateComponents();
    void creaseParticlesTakeTheirNeighboursWinding();
    void reportCountsNonManifoldEdges();
    void sphereAreaMatches();
    void aVacancyIsNoHoleButAGapIs();
    void aLonePatchIsNotClosedOnItself();
    void vacanciesMeetingAtACornerAreNoHoles();
    void aBentQuadKeepsOneSplit();
    void aLonePatchStaysADisc();
    void fansMeetingAtAParticleAreJoinedOrParted();
    void aStretchedSheetTriangulatesManifold();
    void aFoldsRimIsClosedWhereItsParticlesAreMissing();
    void aLongSlitInAFlatSheetStaysOpen();
    void aPatchStandingOnASheetIsNoPieceOfItsOwn();
    void theMeshIsTheSameOnAnyThreads();
};

void TestTriangulate::sphereIsClosedGenusZero() {
    World w = scenes::sphere(500);
    relax(w, 300);
    const TopologyReport t = topologyOf(w);
    QCOMPARE(t.components, 1);
    QCOMPARE(t.boundaryLoops, 0);
    QCOMPARE(t.eulerCharacteristic, 2);
    QCOMPARE(t.genus, 0);
    QCOMPARE(t.vertices, w.particles().size());   // every particle is on the surface
    verifyCleanMesh(t);
}

void TestTriangulate::torusHasGenusOne() {
    const World w = scenes::torus(1500);
    const TopologyReport t = topologyOf(w);
    QCOMPARE(t.components, 1);
    QCOMPARE(t.boundaryLoops, 0);
    QCOMPARE(t.eulerCharacteristic, 0);   // V - E + F = 0
    QCOMPARE(t.genus, 1);
    verifyCleanMesh(t);
}

void TestTriangulate::sheetHasOneBoundaryLoop() {
    World w = scenes::hexSheet(400);
    scenes::perturb(w, 0.05);
    relax(w, 200);
    const TopologyReport t = topologyOf(w);
    QCOMPARE(t.components, 1);
    QCOMPARE(t.boundaryLoops, 1);
    QCOMPARE(t.genus, 0);
    QCOMPARE(t.eulerCharacteristic, 1);
    verifyCleanMesh(t);
}

void TestTriangulate::cylinderHasTwoBoundaryLoops() {
    const TopologyReport t = topologyOf(scenes::cylinder(600));
    QCOMPARE(t.components, 1);
    QCOMPARE(t.boundaryLoops, 2);
    QCOMPARE(t.genus, 0);
    verifyCleanMesh(t);
}

void TestTriangulate::separateSheetsAreSeparateComponents() {
    World a = scenes::hexSheet(200), b = scenes::hexSheet(200);
    for (int i = 0; i < b.particles().size(); ++i) {
        ParticleInit init = b.particles().get(i);
        init.p.z() += 5;   // far beyond the candidate radius
        a.particles().add(init);
    }
    const TopologyReport t = topologyOf(a);
    QCOMPARE(t.components, 2);
    QCOMPARE(t.boundaryLoops, 2);
    verifyCleanMesh(t);
}

void TestTriangulate::creaseParticlesTakeTheirNeighboursWinding() {
    World w = scenes::hexSheet(400);
    ParticleSet& s = w.particles();
    for (int i = 0; i < s.size(); ++i)
        if (std::abs(s.p[i].y()) < 0.5) {
            s.flags[i] |= ParticleFlag::Unoriented;
            s.q[i] = Quat(0, 1, 0, 0);   // an arbitrary (here flipped) frame must not matter
        }
    const Mesh m = triangulate(s, 1.0);
    const TopologyReport t = analyze(m);
    QCOMPARE(t.components, 1);
    QCOMPARE(t.inconsistentEdges, 0);
    // every face still faces +z, like the oriented particles
    for (const Face& f : m.faces) {
        const Vec3 n = (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]);
        QVERIFY(n.z() > 0);
    }
}

void TestTriangulate::reportCountsNonManifoldEdges() {
    // three triangles on one edge, and a flipped one
    Mesh m;
    m.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, 1, 0), Vec3(0.5, -1, 0), Vec3(0.5, 0, 1)};
    m.faces = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
    TopologyReport t = analyze(m);
    QCOMPARE(t.nonManifoldEdges, 1);
    m.normals.assign(5, Vec3::UnitZ());
    m.faces = {{0, 1, 2}, {0, 1, 3}};   // the second is wound against its normals
    t = analyze(m);
    QCOMPARE(t.flippedFaces, 1);
    QCOMPARE(t.inconsistentEdges, 1);
}

void TestTriangulate::sphereAreaMatches() {
    World w = scenes::sphere(2000);
    relax(w, 200);
    const auto& p = w.particles().p;
    Vec3 c = Vec3::Zero();
    for (const Vec3& x : p) c += x;
    c /= double(p.size());
    double R = 0;
    for (const Vec3& x : p) R += (x - c).norm();
    R /= double(p.size());
    const TopologyReport t = topologyOf(w);
    const double exact = 4 * std::numbers::pi * R * R;
    qInfo("triangulated area %.2f vs 4 pi r^2 = %.2f (%.2f%%)", t.area, exact, 100 * (t.area / exact - 1));
    QVERIFY(std::abs(t.area / exact - 1) < 0.02);
    QCOMPARE(t.genus, 0);
    QCOMPARE(t.boundaryLoops, 0);
}

// One particle missing from a lattice leaves a six-corner gap 2 r0 across,
// within the spacing forces' reach: the surface goes on there, and the mesh
// must not show a pinhole. Seven missing (a gap 4 r0 across) is a hole.
void TestTriangulate::aVacancyIsNoHoleButAGapIs() {
    auto withoutNear = [](double radius) {
        World w = scenes::hexSheet(400);
        const ParticleSet& s = w.particles();
        int middle = 0;
        for (int i = 0; i < s.size(); ++i)
            if (s.p[i].norm() < s.p[middle].norm()) middle = i;
        const Vec3 centre = s.p[middle];
        std::vector<ParticleId> gone;
        for (int i = 0; i < s.size(); ++i)
            if ((s.p[i] - centre).norm() < radius) gone.push_back(s.id[i]);
        for (ParticleId id : gone) w.remove(id);
        return std::pair{w, int(gone.size())};
    };
    const auto [vacancy, one] = withoutNear(0.6);
    QCOMPARE(one, 1);
    const TopologyReport a = topologyOf(vacancy);
    verifyCleanMesh(a);
    QCOMPARE(a.boundaryLoops, 1);
    const auto [gap, seven] = withoutNear(1.1);
    QCOMPARE(seven, 7);
    const TopologyReport b = topologyOf(gap);
    verifyCleanMesh(b);
    QCOMPARE(b.boundaryLoops, 2);
}

// Three particles make one triangle whose rim is a three-corner loop; the
// hole filling must not lay the reverse face over it and close it on itself.
void TestTriangulate::aLonePatchIsNotClosedOnItself() {
    const std::vector<Vec3> p{{0, 0, 0}, {1, 0, 0}, {0.5, 0.8, 0}};
    const std::vector<Vec3> n(3, Vec3::UnitZ());
    const Mesh m = triangulate(p, n, std::vector<bool>(3, true), 1.0);
    const TopologyReport t = analyze(m);
    QCOMPARE(t.faces, 1);
    QCOMPARE(t.boundaryLoops, 1);
}

// Two vacancies in a row, one particle between them: the two six-corner
// gaps meet at that particle, which the surface's faces then touch in two
// separate fans. The walk round each gap must turn there onto its own rim
// (a walk that stopped at the shared corner left both open, a figure-eight
// loop and a non-manifold vertex: 5 of them on a 100,000-particle sphere as
// made, rectangles 1 r0 by 1.65 r0 meeting at a corner).
void TestTriangulate::vacanciesMeetingAtACornerAreNoHoles() {
    World w = scenes::hexSheet(400);
    const ParticleSet& s = w.particles();
    auto nearestTo = [&](const Vec3& x) {
        int best = 0;
        for (int i = 0; i < s.size(); ++i)
            if ((s.p[i] - x).norm() < (s.p[best] - x).norm()) best = i;
        return best;
    };
    const Vec3 middle = s.p[nearestTo(Vec3::Zero())];
    const int left = nearestTo(middle - Vec3::UnitX()), right = nearestTo(middle + Vec3::UnitX());
    QVERIFY(std::abs((s.p[left] - middle).norm() - 1) < 1e-9 && std::abs((s.p[right] - middle).norm() - 1) < 1e-9);
    const ParticleId a = s.id[left], b = s.id[right];
    w.remove(a);
    w.remove(b);
    const TopologyReport t = topologyOf(w);
    verifyCleanMesh(t);
    QCOMPARE(t.boundaryLoops, 1);   // the sheet's rim only
    QCOMPARE(t.genus, 0);
}

// A square twisted out of its plane (two opposite corners raised and
// lowered by 0.2 r0): each corner lies outside the smallest sphere of the
// other three, so all four triangles pass the empty-sphere rule, and both
// splits overlap. Kept, they ran every rim edge the same way twice (4
// inconsistent edges, each corner's faces overlapping). One split must stay.
// A particle and its six neighbours alone (a selection the Move tool lifted
// off a sheet): a disc of six faces with one rim. Its rim walks like a small
// hole's, and the hole filling had closed it from behind into a pillow of
// ten faces, four wound against the particles' normals.
void TestTriangulate::aLonePatchStaysADisc() {
    std::vector<Vec3> p{Vec3::Zero()};
    for (int k = 0; k < 6; ++k) p.push_back({std::cos(k * M_PI / 3), std::sin(k * M_PI / 3), 0});
    const TopologyReport t = analyze(triangulate(p, std::vector<Vec3>(7, Vec3::UnitZ()), std::vector<bool>(7, true), 1.0));
    QCOMPARE(t.faces, 6);
    QCOMPARE(t.components, 1);
    QCOMPARE(t.boundaryLoops, 1);
    QCOMPARE(t.genus, 0);
    verifyCleanMesh(t);
}

void TestTriangulate::aBentQuadKeepsOneSplit() {
    const std::vector<Vec3> p{{0, 0, 0}, {1, 0, 0}, {1, 1, 0.2}, {0, 1, -0.2}};
    const std::vector<Vec3> n(4, Vec3::UnitZ());
    const Mesh m = triangulate(p, n, std::vector<bool>(4, true), 1.0);
    const TopologyReport t = analyze(m);
    QCOMPARE(t.faces, 2);
    QCOMPARE(t.boundaryLoops, 1);
    QCOMPARE(t.boundaryEdges, 4);   // the square's sides; the split's diagonal has two faces
    QCOMPARE(t.genus, 0);
    verifyCleanMesh(t);
    // the two faces cover the square once (1.06 r0^2 with the twist; all
    // four covered it twice)
    QVERIFY(std::abs(t.area - 1) < 0.1);
}

// Two triangles that meet only at a particle (a bow tie: the triangles
// between them are too wide for the candidate reach) give that particle two
// fans, which an importer reports as a non-manifold vertex. Where the gap
// between the fans is under 120 degrees and its far side within reach, a
// face closes it; where not, the smaller fan goes and leaves a hole.
void TestTriangulate::fansMeetingAtAParticleAreJoinedOrParted() {
    auto bowTie = [](double gap, double spoke) {
        auto at = [](double degrees, double r) {
            const double a = degrees * std::numbers::pi / 180;
            return Vec3(r * std::cos(a), r * std::sin(a), 0);
        };
        // fan one from 0 to 50 degrees, fan two from 190 to 360 - gap: the
        // far gap (140 degrees, its ends 1.88 r0 apart) never closes
        const std::vector<Vec3> p{Vec3::Zero(), at(0, spoke), at(50, 1), at(190, 1), at(360 - gap, spoke)};
        const std::vector<Vec3> n(p.size(), Vec3::UnitZ());
        return triangulate(p, n, std::vector<bool>(p.size(), true), 1.0);
    };
    // 115 degrees between spokes of 1.2 r0: ends 2.02 r0 apart, past the
    // candidate reach (1.8 r0) but within a hole's (2.25 r0)
    const Mesh joined = bowTie(115, 1.2);
    TopologyReport t = analyze(joined);
    verifyCleanMesh(t);
    QCOMPARE(t.faces, 3);
    QCOMPARE(t.components, 1);
    QCOMPARE(t.boundaryLoops, 1);
    // 125 degrees: the gap is too wide to close; one fan of the two is left
    const Mesh parted = bowTie(125, 1.2);
    t = analyze(parted);
    verifyCleanMesh(t);
    QCOMPARE(t.faces, 1);
    QCOMPARE(t.boundaryLoops, 1);
}

// The stretch figure, played to the end of its timeline: where the ball has
// broken through, the sheet crowds and folds, and particles stand off a
// common plane. Triangulated there, overlapping faces had given 24
// non-manifold vertices and 22 inconsistent edges.
void TestTriangulate::aStretchedSheetTriangulatesManifold() {
    World w = scenes::stretchScene();
    while (w.playing()) QVERIFY(w.step().ok);
    const TopologyReport t = analyze(triangulate(w));
    qInfo("stretch at step %llu: %d faces, %d component(s), %d loop(s), genus %d",
          (unsigned long long)w.stepCount(), t.faces, t.components, t.boundaryLoops, t.genus);
    verifyCleanMesh(t);
    QCOMPARE(t.degenerateFaces, 0);
    QCOMPARE(t.duplicateFaces, 0);
    QCOMPARE(t.genus, 0);
}

// A coin thinner than the spacing (0.9 r0, radius 8 r0): its faces' normals
// are opposed, and round its rim the surface turns 180 degrees within one
// spacing. Where the rim's particles are missing over a quarter turn, the
// gap is a band of 30-odd corners round the fold that the ear cuts could not
// close (their shortest ears cut along edges the far face already has, or
// left a remainder wider than the reach); fitted scans leave such bands at
// their thin parts (the bunny's ears: 2 of its loops at 10,000 points). The
// same at r0 1e-3 and 1e3.
void TestTriangulate::aFoldsRimIsClosedWhereItsParticlesAreMissing() {
    constexpr double radius = 8, thickness = 0.9;
    const auto inside = [&](const Vec3& at) { return at.head<2>().norm() <= radius; };
    Oriented coin;
    addLattice(coin, thickness / 2, Vec3::UnitZ(), Vec3::Zero(), inside);
    addLattice(coin, -thickness / 2, -Vec3::UnitZ(), Vec3(0.5, 0.29, 0), inside);
    const double rim = radius + 0.3;
    const int around = int(2 * std::numbers::pi * rim);
    for (int i = 0; i < around; ++i) {
        const double a = 2 * std::numbers::pi * i / around;
        if (a < 1.5 * std::numbers::pi) coin.add(Vec3(rim * std::cos(a), rim * std::sin(a), 0), Vec3(std::cos(a), std::sin(a), 0));
    }
    for (const double scale : {1.0, 1e-3, 1e3}) {
        const TopologyReport t = coin.topology(scale);
        QCOMPARE(t.components, 1);
        QCOMPARE(t.boundaryLoops, 0);
        QCOMPARE(t.genus, 0);
        verifyManifoldMesh(t);
    }
}

// The same reach across a flat sheet: a row of ten particles missing leaves
// a slit 1.7 r0 wide and 22 corners round, a cut the user made, and its
// sides' normals agree, so no fold: it stays open.
void TestTriangulate::aLongSlitInAFlatSheetStaysOpen() {
    Oriented sheet;
    addLattice(sheet, 0, Vec3::UnitZ(), Vec3::Zero(), [](const Vec3& at) {
        const bool slit = std::abs(at.y()) < 0.1 && std::abs(at.x()) < 5;
        return at.head<2>().norm() <= 12 && !slit;
    });
    const TopologyReport t = sheet.topology();
    verifyCleanMesh(t);
    QCOMPARE(t.components, 1);
    QCOMPARE(t.boundaryLoops, 2);
}

// Particles crowded off a sheet (the stretch figure's rim, pressed against
// the ball) stand as a patch within a neighbour's reach of it, facing its
// way; no triangle joins the two. The patch is a lump on the sheet, not a
// piece: the mesh is the sheet's, with its one loop. So is a patch facing
// against the sheet over its middle, where the sheet is whole (a noisy
// fit's particles turned inside out). Facing against it at its rim (a fold's
// far side) or beyond the reach, the patch is a piece.
void TestTriangulate::aPatchStandingOnASheetIsNoPieceOfItsOwn() {
    Oriented sheet;
    addLattice(sheet, 0, Vec3::UnitZ(), Vec3::Zero(), [](const Vec3& at) { return at.head<2>().norm() <= 8; });
    const int sheetParticles = int(sheet.p.size());
    const auto sheetWithPatch = [&](const Vec3& centre, const Vec3& facing, double radius = 1.6) {
        Oriented s = sheet;
        addLattice(s, centre.z(), facing, Vec3(0.5, 0.29, 0),
                   [&](const Vec3& at) { return (at.head<2>() - centre.head<2>()).norm() <= radius; });
        return s;
    };
    const Vec3 up = Vec3::UnitZ(), down = -Vec3::UnitZ();
    for (const Vec3& facing : {up, down}) {
        const Oriented layered = sheetWithPatch(Vec3(2, 1, 0.9 * facing.z()), facing);
        QVERIFY(int(layered.p.size()) > sheetParticles + 6);
        for (const double scale : {1.0, 1e-3, 1e3}) {
            const TopologyReport t = layered.topology(scale);
            verifyCleanMesh(t);
            QCOMPARE(t.components, 1);
            QCOMPARE(t.boundaryLoops, 1);
            QCOMPARE(t.genus, 0);
            QCOMPARE(t.vertices, sheetParticles);   // the sheet's, all of them; the patch's are off the mesh
        }
    }
    // a fold's far side; beyond the reach; more than a lump's 40 faces
    for (const auto& [centre, facing, radius] : {std::tuple{Vec3(7.6, 0, -0.9), down, 1.6},
                                                 std::tuple{Vec3(2, 1, 1.6), up, 1.6},
                                                 std::tuple{Vec3(2, 1, 0.9), up, 3.6}}) {
        const Oriented piece = sheetWithPatch(centre, facing, radius);
        const TopologyReport t = piece.topology();
        QCOMPARE(t.components, 2);
        QCOMPARE(t.boundaryLoops, 2);
        QCOMPARE(t.vertices, int(piece.p.size()));
    }
}

// The candidates are searched in blocks of particles on every thread and
// joined in block order: the faces, in order, are the same on 1, 2 or 3.
void TestTriangulate::theMeshIsTheSameOnAnyThreads() {
    World w = scenes::sphere(5000);
    relax(w, 20);
    TriangulationOptions one;
    one.threads = 1;
    const Mesh reference = triangulate(w, one);
    QVERIFY(reference.faces.size() > 9000);
    for (int threads : {2, 3}) {
        TriangulationOptions opt;
        opt.threads = threads;
        QVERIFY(triangulate(w, opt).faces == reference.faces);
    }
}

QTEST_GUILESS_MAIN(TestTriangulate)
#include "test_triangulate.moc"
