// SPDX-License-Identifier: GPL-3.0-or-later
// One level of subdivision for export (issue 21), the discs' and Loop's:
// four faces for one, the same topology, a surface that bends more gently
// (and, through the discs, nearer the smooth one the particles sample),
// flat sheets flat, rims and creases kept where they are.
#include "mesh_checks.h"
#include "model/scenes/figures.h"
#include "model/scenes/generators.h"
#include "model/subdivide.h"
#include "model/triangulate.h"
#include "model/world.h"

#include <QtTest>
#include <map>
#include <numbers>

using namespace surfel::model;

namespace {

/// The largest distance from a sphere of radius R about the origin, over
/// the mesh's vertices and face centres.
double offSphere(const Mesh& m, double R) {
    double worst = 0;
    for (const Vec3& v : m.vertices) worst = std::max(worst, std::abs(v.norm() - R));
    for (const Face& f : m.faces)
        worst = std::max(worst, std::abs(((m.vertices[f[0]] + m.vertices[f[1]] + m.vertices[f[2]]) / 3).norm() - R));
    return worst;
}

/// The largest angle between the normals of two faces sharing an edge (degrees).
double largestBend(const Mesh& m) {
    std::map<std::pair<int, int>, std::vector<Vec3>> edges;
    for (const Face& f : m.faces) {
        const Vec3 n = (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]).normalized();
        for (int e = 0; e < 3; ++e) edges[std::minmax(f[e], f[(e + 1) % 3])].push_back(n);
    }
    double worst = 0;
    for (const auto& [edge, normals] : edges)
        if (normals.size() == 2) worst = std::max(worst, std::acos(std::clamp(normals[0].dot(normals[1]), -1.0, 1.0)));
    return worst * 180 / std::numbers::pi;
}

}  // namespace

class TestSubdivide : public QObject {
    Q_OBJECT
private slots:
    void keepsTheTopology();
    void comesNearerTheSmoothSurface();
    void flatSheetsStayFlatAndRimsInPlace();
    void creasesStaySharp();
    void anyScaleSubdividesAlike();
};

void TestSubdivide::keepsTheTopology() {
    for (const Subdivision scheme : {Subdivision::Discs, Subdivision::Loop})
    for (const World& w : {scenes::torus(800), scenes::hexSheet(300), scenes::cylinder(400)}) {
        const Mesh coarse = triangulate(w);
        const TopologyReport before = analyze(coarse);
        const Mesh fine = subdivide(coarse, scheme);
        const TopologyReport after = analyze(fine);
        surfel::test::verifyCleanMesh(after);
        QCOMPARE(after.faces, 4 * before.faces);
        QCOMPARE(after.vertices, before.vertices + before.edges);
        QCOMPARE(after.components, before.components);
        QCOMPARE(after.boundaryLoops, before.boundaryLoops);
        QCOMPARE(after.genus, before.genus);
        QCOMPARE(fine.normals.size(), fine.vertices.size());
        for (const Vec3& n : fine.normals) QVERIFY(std::abs(n.norm() - 1) < 1e-12);
    }
}

// A sphere's particles lie on it; the flat faces between them cut inside
// it. The discs' level passes through the particles and comes nearer the
// sphere between them; Loop's shrinks it a little but bends more gently
// from face to face.
void TestSubdivide::comesNearerTheSmoothSurface() {
    const World w = scenes::sphere(500);
    double R = 0;
    for (const Vec3& p : w.particles().p) R += p.norm();
    R /= w.particles().size();
    const Mesh coarse = triangulate(w);
    const Mesh discs = subdivide(coarse, Subdivision::Discs), loop = subdivide(coarse, Subdivision::Loop);
    const double before = offSphere(coarse, R), nearer = offSphere(discs, R), shrunk = offSphere(loop, R);
    for (std::size_t v = 0; v < coarse.vertices.size(); ++v) QVERIFY(discs.vertices[v] == coarse.vertices[v]);
    const double bend = largestBend(coarse), bendDiscs = largestBend(discs), bendLoop = largestBend(loop);
    qInfo("sphere of radius %.2f r0: largest distance from it %.4f r0 coarse, %.4f discs, %.4f Loop; largest bend "
          "between faces %.1f, %.1f and %.1f degrees", R, before, nearer, shrunk, bend, bendDiscs, bendLoop);
    QVERIFY(nearer < 0.5 * before);
    QVERIFY(bendDiscs < 0.75 * bend);
    QVERIFY(bendLoop < 0.75 * bend);
}

void TestSubdivide::flatSheetsStayFlatAndRimsInPlace() {
    const World w = scenes::hexSheet(300);
    const Mesh coarse = triangulate(w);
    double bound = 0;   // the sheet's extent along x
    for (const Vec3& p : coarse.vertices) bound = std::max(bound, std::abs(p.x()));
    for (const Subdivision scheme : {Subdivision::Discs, Subdivision::Loop}) {
        const Mesh fine = subdivide(coarse, scheme);
        for (const Vec3& p : fine.vertices) {
            QCOMPARE(p.z(), 0.0);
            QVERIFY(std::abs(p.x()) <= bound + 1e-12);   // the rim's rules keep inside it
        }
        QCOMPARE(analyze(fine).boundaryLoops, 1);
    }
}

// The crease figure's fold: its crease row is a straight line of unoriented
// particles. Marked sharp, the row's vertices between its ends move along
// that line only (the curve rule); unmarked, Loop's mask rounds the fold
// off it.
void TestSubdivide::creasesStaySharp() {
    World w = scenes::creaseScene();
    while (w.playing()) QVERIFY(w.step().ok);
    const ParticleSet& s = w.particles();
    std::vector<char> sharp(s.size(), 0);
    std::vector<int> row;
    for (int i = 0; i < s.size(); ++i)
        if (s.has(i, ParticleFlag::Unoriented)) sharp[i] = 1, row.push_back(i);
    QVERIFY(row.size() >= 5);
    // the row's line: its two farthest particles
    int a = row.front(), b = row.front();
    for (int i : row)
        for (int j : row)
            if ((s.p[i] - s.p[j]).norm() > (s.p[a] - s.p[b]).norm()) a = i, b = j;
    const Vec3 origin = s.p[a], along = (s.p[b] - s.p[a]).normalized();
    auto offLine = [&](const Vec3& x) { return ((x - origin) - (x - origin).dot(along) * along).norm(); };
    double straight = 0;
    for (int i : row) straight = std::max(straight, offLine(s.p[i]));
    const Mesh coarse = triangulate(w);
    double kept = 0, rounded = 0;
    const Mesh withCrease = subdivide(coarse, Subdivision::Loop, sharp), without = subdivide(coarse, Subdivision::Loop);
    for (int i : row) {
        if (i == a || i == b) continue;   // the ends are on the rim, whose own curve they follow
        kept = std::max(kept, offLine(withCrease.vertices[i]));
        rounded = std::max(rounded, offLine(without.vertices[i]));
    }
    qInfo("crease row off its line: %.2e r0 as played, %.2e subdivided sharp, %.3f r0 without", straight, kept, rounded);
    QVERIFY(kept <= straight + 1e-9);
    QVERIFY(rounded > 0.05);
    surfel::test::verifyCleanMesh(analyze(withCrease));
}

// The crease figure (a fold, a crease row, a rim) scaled by 1e-3 and 1e3:
// the same faces, and every vertex where the scale puts it, to rounding.
void TestSubdivide::anyScaleSubdividesAlike() {
    World w = scenes::creaseScene();
    while (w.playing()) QVERIFY(w.step().ok);
    std::vector<char> sharp(w.particles().size());
    for (int i = 0; i < w.particles().size(); ++i) sharp[i] = w.particles().has(i, ParticleFlag::Unoriented);
    for (const Subdivision scheme : {Subdivision::Discs, Subdivision::Loop}) {
        const Mesh reference = subdivide(triangulate(w), scheme, sharp);
        for (const double scale : {1e-3, 1e3}) {
            World scaled = w;
            scenes::scaleScene(scaled, scale);
            const Mesh fine = subdivide(triangulate(scaled), scheme, sharp);
            QVERIFY(fine.faces == reference.faces);
            double worst = 0;
            for (std::size_t v = 0; v < fine.vertices.size(); ++v)
                worst = std::max(worst, (fine.vertices[v] / scale - reference.vertices[v]).norm());
            QVERIFY2(worst < 1e-9, qPrintable(QString("%1 r0 apart at scale %2").arg(worst).arg(scale)));
        }
    }
}

QTEST_GUILESS_MAIN(TestSubdivide)
#include "test_subdivide.moc"
