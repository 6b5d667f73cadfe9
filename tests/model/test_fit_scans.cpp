// SPDX-License-Identifier: GPL-3.0-or-later
// Fitting data that no one here made: CGAL's test models and scans, as
// Debian's libcgal-demo ships them (data.tar.gz; extracted here, never
// committed). What holds today is asserted; the topology of most of these
// models is not yet right (see the README's fitting section).
#include "model/analysis.h"
#include "model/fit.h"
#include "model/guarded_run.h"
#include "model/io/mesh_io.h"
#include "model/solver_host.h"
#include "model/spatial_index.h"
#include "mesh_checks.h"
#include "mesh_samples.h"

#include <QDir>
#include <QElapsedTimer>
#include <QFileInfo>
#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>
#include <random>

using namespace surfel::model;

namespace {

const char* kArchive = "/usr/share/doc/libcgal-dev/data.tar.gz";

/// n points on the mesh, uniform by area, the model scaled to a bounding-box diagonal of 1.
std::vector<Vec3> sampleMesh(const Mesh& m, int n, unsigned seed) {
    Eigen::AlignedBox3d box;
    for (const Vec3& v : m.vertices) box.extend(v);
    const double diag = box.diagonal().norm();
    std::vector<double> cumulative;
    double total = 0;
    for (const Face& f : m.faces) {
        total += 0.5 * (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]).norm();
        cumulative.push_back(total);
    }
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<Vec3> out;
    for (int k = 0; k < n; ++k) {
        const auto it = std::lower_bound(cumulative.begin(), cumulative.end(), u(rng) * total);
        const Face& f = m.faces[std::size_t(std::min<std::ptrdiff_t>(it - cumulative.begin(), std::ptrdiff_t(m.faces.size()) - 1))];
        double a = u(rng), b = u(rng);
        if (a + b > 1) a = 1 - a, b = 1 - b;
        const Vec3& p = m.vertices[f[0]];
        out.push_back((p + a * (m.vertices[f[1]] - p) + b * (m.vertices[f[2]] - p)) / diag);
    }
    return out;
}

/// The largest distance from a particle of the fit to its nearest sample, in r0.
double farthestFromSamples(const FitResult& r, const std::vector<Vec3>& samples) {
    const SpatialIndex index(samples);
    double worst = 0;
    for (const Vec3& p : r.world.particles().p) {
        double d = 0;
        index.nearest(p, &d);
        worst = std::max(worst, d / r.stats.r0);
    }
    return worst;
}

}  // namespace

class TestFitScans : public QObject {
    Q_OBJECT
private slots:
    void initTestCase();
    void realModelsStayOnTheirSamples_data();
    void realModelsStayOnTheirSamples();
    void aScansOwnNormalsAreUsed();
    void pointSetsReadInTheirOwnFormats();
    void aScanWithUnsignedNormalsFitsWhole();
    void aNoisyScanWithoutNormalsFitsWhole();
    void noiseLeavesNoIslands();
    void aNoisyFitsHoleFillsShareNoEdge();
    void accuracyIsNoWorseThanPoisson_data();
    void accuracyIsNoWorseThanPoisson();
    void sampledModelsHoldTheirTopologyWhenRelaxed_data();
    void sampledModelsHoldTheirTopologyWhenRelaxed();
    void fittedScansHoldTheirTopologyWhenRelaxed_data();
    void fittedScansHoldTheirTopologyWhenRelaxed();

private:
    QTemporaryDir m_dir;
    QString m_data;
};

void TestFitScans::initTestCase() {
    if (!QFileInfo::exists(kArchive)) QSKIP("CGAL's test data is not installed (apt install libcgal-demo)");
    const QStringList members{"data/meshes/bunny00.off", "data/meshes/double-torus-example.off", "data/meshes/camel.off",
                              "data/meshes/elephant-with-holes.off", "data/meshes/mannequin-devil.off",
                              "data/meshes/fandisk.off", "data/meshes/knot1.off", "data/meshes/blobby_3cc.off", "data/points_3/kitten.xyz",
                              "data/points_3/fin90_with_PCA_normals.xyz", "data/points_3/half.xyz",
                              "data/points_3/kitten.off", "data/points_3/oni.pwn", "data/points_3/oni.ply",
                              "data/points_3/cube.pwn", "data/points_3/sphere_20k.xyz"};
    QCOMPARE(QProcess::execute("tar", QStringList{"xzf", kArchive, "-C", m_dir.path()} + members), 0);
    m_data = m_dir.filePath("data");
}

void TestFitScans::realModelsStayOnTheirSamples_data() {
    // asserted where the fit gets them right today; -1: not yet
    QTest::addColumn<QString>("model");
    QTest::addColumn<int>("components");
    QTest::addColumn<int>("genus");
    // the ears are thinner than the samples' neighbourhood: one body needs
    // the far side's samples kept out of each side's surface (before: 3-4
    // components, the ears torn into flying shreds)
    QTest::newRow("bunny (closed, genus 0, thin ears)") << "bunny00" << 1 << -1;
    QTest::newRow("double torus (genus 2)") << "double-torus-example" << 1 << 2;
    // the tube is a few spacings across (before: a boundary loop)
    QTest::newRow("knot (genus 1, a narrow tube)") << "knot1" << 1 << 1;
    QTest::newRow("camel (thin legs)") << "camel" << -1 << -1;
    QTest::newRow("elephant with holes (open)") << "elephant-with-holes" << -1 << -1;
    QTest::newRow("mannequin (open)") << "mannequin-devil" << 1 << -1;
    QTest::newRow("fandisk (sharp edges)") << "fandisk" << 1 << -1;
}

// 2,000 points of each model. Nothing is made farther than 2 r0 from the
// samples, so the surface holds about as many particles as there are samples
// (a fit that extrapolated the moving-least-squares quadric grew a bunny's
// 2,000 points to 14,243 vertices, 19 components and genus 246 in 54 s), and
// it lies near them.
void TestFitScans::realModelsStayOnTheirSamples() {
    QFETCH(QString, model);
    QFETCH(int, components);
    QFETCH(int, genus);
    const Mesh source = io::importMesh(m_data + "/meshes/" + model + ".off");
    const std::vector<Vec3> samples = sampleMesh(source, 2000, 11);
    QElapsedTimer clock;
    clock.start();
    const FitResult r = fit(samples);
    const double seconds = clock.elapsed() / 1000.0;
    const double farthest = farthestFromSamples(r, samples);
    QVERIFY2(farthest <= 2.0 + 1e-9, qPrintable(QString("a particle %1 r0 from the samples").arg(farthest)));
    QCOMPARE(r.stats.farthest, farthest);
    QVERIFY2(r.stats.particles < 1.25 * 2000, qPrintable(QString("%1 particles").arg(r.stats.particles)));
    const MeshDistance d = distanceToMesh(samples, r.mesh);   // the samples' diagonal is 1
    QVERIFY2(d.mean < 5e-3, qPrintable(QString("mean distance %1").arg(d.mean)));
    // what an importer checks: one fan a vertex, one winding, no empty faces
    QCOMPARE(r.topology.nonManifoldEdges, 0);
    QCOMPARE(r.topology.nonManifoldVertices, 0);
    QCOMPARE(r.topology.inconsistentEdges, 0);
    QCOMPARE(r.topology.degenerateFaces, 0);
    QCOMPARE(r.topology.duplicateFaces, 0);
    // every particle is on the surface: none floats free beside it
    QCOMPARE(r.topology.vertices, r.world.particles().size());
    // the README's table: the source's topology against the fit's
    const TopologyReport truth = analyze(source);
    const TopologyReport& t = r.topology;
    qInfo("| %s | %d, %d, %d | %d, %d, %d | %d | %.1f s | %.2f%% | %.2f |", qPrintable(model), truth.components,
          truth.boundaryLoops, truth.genus, t.components, t.boundaryLoops, t.genus, r.stats.particles, seconds, 100 * d.mean, farthest);
    qInfo("%s: %d of %d faces wound against their particles' normals (hole fills across a fold)", qPrintable(model), t.flippedFaces, t.faces);
    if (components >= 0) QCOMPARE(t.components, components);
    if (genus >= 0) {
        QCOMPARE(t.boundaryLoops, 0);
        QCOMPARE(t.genus, genus);
    }
}

// kitten.xyz is a scan with its own normals: they are read (six columns of
// unit vectors are normals, not colours) and the fit faces the way they do.
void TestFitScans::aScansOwnNormalsAreUsed() {
    const Mesh scan = io::importPoints(m_data + "/points_3/kitten.xyz");
    QCOMPARE(io::pointColumns(scan), QString("x y z nx ny nz"));
    QCOMPARE(scan.normals.size(), scan.vertices.size());
    std::vector<Vec3> pts(scan.vertices.begin(), scan.vertices.end());
    // turned inwards, so that an estimate (which the fit orients outwards as often as not) could not pass
    FitOptions given;
    for (const Vec3& n : scan.normals) given.normals.push_back(-n);
    const FitResult r = fit(pts, given);
    const SpatialIndex index(pts);
    int agree = 0;
    const ParticleSet& s = r.world.particles();
    for (int i = 0; i < s.size(); ++i) agree += s.normal(i).dot(given.normals[std::size_t(index.nearest(s.p[i]))]) > 0;
    QVERIFY2(agree > 0.95 * s.size(), qPrintable(QString("%1 of %2 particles face the scan's way").arg(agree).arg(s.size())));
    QVERIFY(r.stats.farthest <= 2.0 + 1e-9);
}

void TestFitScans::accuracyIsNoWorseThanPoisson_data() {
    QTest::addColumn<double>("noise");
    QTest::newRow("clean") << 0.0;
    QTest::newRow("noise 1% of the diagonal") << 0.01;
}

// The median chamfer distance to the source mesh over four models, against
// CGAL 5.5's Poisson reconstruction of the same points: the same samples
// (tests/model/mesh_samples.h, seed 1000 + n) as bench_fit's, whose run
// printed these Poisson figures (CGAL is a benchmark-only dependency).
void TestFitScans::accuracyIsNoWorseThanPoisson() {
    QFETCH(double, noise);
    struct Model {
        const char* name;
        double poisson[2];   // chamfer, clean and 1% noise
    };
    const Model models[] = {{"bunny00", {7.07e-3, 6.00e-3}},
                            {"camel", {7.68e-3, 2.17e-2}},
                            {"fandisk", {6.90e-2, 9.56e-2}},
                            {"knot1", {3.55e-3, 4.12e-3}}};
    std::vector<double> ours, theirs;
    for (const Model& m : models) {
        using namespace surfel::testing;
        const Mesh source = normalised(io::importMesh(m_data + "/meshes/" + m.name + ".off"));
        const std::vector<Vec3> points = sampleSurface(source, 2000, 1000u + 2000u, noise).points;
        const FitResult r = fit(points);
        const double chamfer = compareSurfaces(r.mesh, source).chamfer;
        qInfo("%s: chamfer %.2e (Poisson %.2e); %d strays removed", m.name, chamfer, m.poisson[noise > 0], r.stats.strays);
        // noise leaves particles off the surface (or turned against it) that
        // no face has; none stays to float free beside it
        QCOMPARE(r.topology.vertices, r.world.particles().size());
        ours.push_back(chamfer);
        theirs.push_back(m.poisson[noise > 0]);
    }
    const auto median = [](std::vector<double> v) {
        std::sort(v.begin(), v.end());
        return 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
    };
    QVERIFY2(median(ours) <= median(theirs),
             qPrintable(QString("median chamfer %1 against Poisson's %2").arg(median(ours)).arg(median(theirs))));
}

// CGAL ships point sets as OFF files of vertices alone (kitten.off, the
// points of kitten.xyz), as .pwn text with normals (oni.pwn) and as binary
// PLY of doubles (oni.ply, the same points); each reads as the point set it is.
void TestFitScans::pointSetsReadInTheirOwnFormats() {
    const Mesh off = io::importPoints(m_data + "/points_3/kitten.off");
    const Mesh xyz = io::importPoints(m_data + "/points_3/kitten.xyz");
    QCOMPARE(off.vertices.size(), xyz.vertices.size());
    double farthest = 0;
    for (std::size_t i = 0; i < off.vertices.size(); ++i) farthest = std::max(farthest, (off.vertices[i] - xyz.vertices[i]).norm());
    QVERIFY2(farthest < 1e-5, qPrintable(QString("kitten.off lies %1 from kitten.xyz").arg(farthest)));
    const Mesh oni = io::importPoints(m_data + "/points_3/oni.pwn");
    QCOMPARE(int(oni.vertices.size()), 1435);
    QCOMPARE(io::pointColumns(oni), QString("x y z nx ny nz"));
    for (const Vec3& n : oni.normals) QVERIFY(std::abs(n.norm() - 1) < 1e-3);
    const Mesh oniPly = io::importPoints(m_data + "/points_3/oni.ply");
    QCOMPARE(io::pointColumns(oniPly), QString("x y z nx ny nz"));
    QCOMPARE(oniPly.vertices.size(), oni.vertices.size());
    for (std::size_t i = 0; i < oni.vertices.size(); ++i) QVERIFY((oniPly.vertices[i] - oni.vertices[i]).norm() < 1e-6);
}

// CGAL's cube.pwn (a block with a groove and a boss, 50,000 points) gives
// its normals as directions: a face and the face opposite have the same
// one. Used as given, the fit came out in 4 pieces with 11 loops and genus
// 8; turned to agree with their neighbours, it is one closed piece.
void TestFitScans::aScanWithUnsignedNormalsFitsWhole() {
    const Mesh scan = io::importPoints(m_data + "/points_3/cube.pwn");
    FitOptions o;
    o.normals.assign(scan.normals.begin(), scan.normals.end());
    const FitResult r = fit(std::vector<Vec3>(scan.vertices.begin(), scan.vertices.end()), o);
    const TopologyReport& t = r.topology;
    qInfo("cube.pwn: %d of %zu normals turned; %d components, %d loops, genus %d, %d flipped faces", r.stats.normalsTurned,
          scan.vertices.size(), t.components, t.boundaryLoops, t.genus, t.flippedFaces);
    QVERIFY(r.stats.normalsTurned > 0);
    QCOMPARE(t.components, 1);
    QCOMPARE(t.boundaryLoops, 0);
    QCOMPARE(t.genus, 0);
}

// CGAL's sphere_20k.xyz: 21,000 points of a sphere, no normals, noise half
// their spacing. Normals from the planes of 12 neighbours flipped in
// patches there, and the fit came out in 15 pieces with 31 loops; from a
// neighbourhood that grows with the noise they are one closed sphere.
void TestFitScans::aNoisyScanWithoutNormalsFitsWhole() {
    const Mesh scan = io::importPoints(m_data + "/points_3/sphere_20k.xyz");
    QVERIFY(scan.normals.empty());
    const std::vector<Vec3> points(scan.vertices.begin(), scan.vertices.end());
    const FitResult r = fit(points);
    const TopologyReport& t = r.topology;
    qInfo("sphere_20k.xyz: noise %.3g, spacing %.3g; %d components, %d loops, genus %d, %d flipped faces", r.stats.noise,
          r.stats.r0, t.components, t.boundaryLoops, t.genus, t.flippedFaces);
    QVERIFY(r.stats.closed);
    QCOMPARE(t.components, 1);
    QCOMPARE(t.boundaryLoops, 0);
    QCOMPARE(t.genus, 0);
    // every particle faces out of the sphere
    Vec3 centre = Vec3::Zero();
    for (const Vec3& x : points) centre += x;
    centre /= double(points.size());
    const ParticleSet& s = r.world.particles();
    int out = 0;
    for (int i = 0; i < s.size(); ++i) out += s.normal(i).dot(s.p[i] - centre) > 0;
    QCOMPARE(out, s.size());
    // at the spacing it was fitted at, as many particles as the area holds
    // (seeds thinned in 3-D but not on the surface crowded to 0.75 r0 with
    // 51% more, and let go the sphere burst into 530 pieces in 830 steps)
    const double spacing = spacingStats(nearestDistances(s.p)).mean / r.stats.r0;
    const double lattice = t.area / (std::sqrt(3.0) / 2 * r.stats.r0 * r.stats.r0);
    qInfo("mean nearest spacing %.3f r0; %d particles, %.0f in a lattice of the area", spacing, s.size(), lattice);
    QVERIFY(spacing > 0.9);
    QVERIFY(s.size() < 1.05 * lattice);
    // and it holds together as the user's surface: 1,000 free steps on
    World w = r.world;
    for (int k = 0; k < 1000; ++k) w.step();
    QCOMPARE(connectedComponents(w.particles().p, 1.5 * r.stats.r0), 1);
}

// 10,000 points of the knot (genus 1) with noise of 1% of the diagonal, as
// bench_fit samples them. Particles the noise leaves standing about a
// spacing off the surface triangulated as islands beside it: the fit came
// out in 4 pieces with 3 loops. Their particles go, the holes under them
// are filled, and the knot is one closed piece of genus 1, at any scale.
void TestFitScans::noiseLeavesNoIslands() {
    using namespace surfel::testing;
    const Mesh source = normalised(io::importMesh(m_data + "/meshes/knot1.off"));
    const std::vector<Vec3> points = sampleSurface(source, 10000, 1000u + 10000u, 0.01).points;
    for (const double scale : {1.0, 1e-3, 1e3}) {
        std::vector<Vec3> scaled(points);
        for (Vec3& x : scaled) x *= scale;
        const FitResult r = fit(scaled);
        const TopologyReport& t = r.topology;
        qInfo("knot1 x%g, 1%% noise: %d particles of islands removed; %d components, %d loops, genus %d", scale,
              r.stats.islands, t.components, t.boundaryLoops, t.genus);
        QCOMPARE(t.components, 1);
        QCOMPARE(t.boundaryLoops, 0);
        QCOMPARE(t.genus, 1);
        QVERIFY(r.stats.islands > 0);
        QCOMPARE(t.vertices, r.world.particles().size());
        QVERIFY(r.stats.farthest <= 2.0 + 1e-9);
    }
}

// 10,000 points of the bunny with noise of 1% of the diagonal, as bench_fit
// samples them. Two holes that met at its particles were filled each on its
// own, both along one diagonal: the fit's mesh had 2 edges on three faces, a
// vertex of two fans, an edge run the same way by both its faces and 2
// faces on one line. No fill now uses an edge the mesh or another fill has.
void TestFitScans::aNoisyFitsHoleFillsShareNoEdge() {
    using namespace surfel::testing;
    const Mesh source = normalised(io::importMesh(m_data + "/meshes/bunny00.off"));
    const FitResult r = fit(sampleSurface(source, 10000, 1000u + 10000u, 0.01).points);
    const TopologyReport& t = r.topology;
    qInfo("bunny00, 10,000 points, 1%% noise: %d components, %d loops, genus %d, %d faces against their normals",
          t.components, t.boundaryLoops, t.genus, t.flippedFaces);
    surfel::test::verifyManifoldMesh(t);
}

void TestFitScans::sampledModelsHoldTheirTopologyWhenRelaxed_data() {
    QTest::addColumn<QString>("model");
    QTest::addColumn<double>("noise");
    QTest::addColumn<double>("scale");
    // with the build before the fit kept its particles apart, 10,000 free
    // steps left the camel in 3 pieces with 5 sets of particles, the knot's
    // fit (genus 2 then) in 2 sets and closed one of blobby's loops
    QTest::newRow("camel, noise 1%") << "camel" << 0.01 << 1.0;
    QTest::newRow("knot, noise 1%") << "knot1" << 0.01 << 1.0;
    QTest::newRow("blobby_3cc, noise 1%") << "blobby_3cc" << 0.01 << 1.0;
    // at any scale: the knot's fit is the same scaled (the camel's and
    // blobby's are not yet: rounding in the growth changes them, and scaled
    // they lose a loop or a handle let go)
    QTest::newRow("knot, noise 1%, x0.001") << "knot1" << 0.01 << 1e-3;
    QTest::newRow("knot, noise 1%, x1000") << "knot1" << 0.01 << 1e3;
}

// 2,000 points of a model, as bench_fit samples them: the fit hands over no
// two particles closer than 0.75 r0 (held to the samples, they piled up
// where the surface folds, and let go they flew off it), and let go the
// surface keeps its components, boundary loops and genus through 10,000
// steps, its particles one connected set.
void TestFitScans::sampledModelsHoldTheirTopologyWhenRelaxed() {
    using namespace surfel::testing;
    QFETCH(QString, model);
    QFETCH(double, noise);
    QFETCH(double, scale);
    const Mesh source = normalised(io::importMesh(m_data + "/meshes/" + model + ".off"));
    std::vector<Vec3> points = sampleSurface(source, 2000, 1000u + 2000u, noise).points;
    for (Vec3& x : points) x *= scale;
    FitResult r = fit(points);
    const double r0 = r.stats.r0;
    const std::vector<double> nearest = nearestDistances(r.world.particles().p);
    QVERIFY(*std::min_element(nearest.begin(), nearest.end()) >= 0.75 * r0);
    const TopologyReport before = r.topology;
    QCOMPARE(connectedComponents(r.world.particles().p, 1.5 * r0), 1);
    const RunReport run = runGuarded(r.world, 10'000);
    QVERIFY2(!run.failed, run.error.c_str());
    const TopologyReport after = analyze(triangulate(r.world));
    qInfo("%s: %d particles (%d crowded removed); components, loops, genus %d, %d, %d fitted and %d, %d, %d after 10,000 steps",
          qPrintable(model), r.world.particles().size(), r.stats.crowded, before.components, before.boundaryLoops,
          before.genus, after.components, after.boundaryLoops, after.genus);
    QCOMPARE(connectedComponents(r.world.particles().p, 1.5 * r0), 1);
    QCOMPARE(after.components, before.components);
    QCOMPARE(after.boundaryLoops, before.boundaryLoops);
    QCOMPARE(after.genus, before.genus);
}

void TestFitScans::fittedScansHoldTheirTopologyWhenRelaxed_data() {
    QTest::addColumn<QString>("scan");
    QTest::newRow("kitten (closed, with normals)") << "kitten.xyz";
    QTest::newRow("fin (open, with normals)") << "fin90_with_PCA_normals.xyz";
    QTest::newRow("half (open)") << "half.xyz";
    QTest::newRow("torus-3k (the shipped sample)") << QString(SURFEL_SAMPLES "/torus-3k.xyz");
}

// Three real scans as they are: the fitted surface is editable, so 10,000
// steps of relaxation keep its components, boundary loops and genus, both
// in the guarded run the command line uses and on the editor's solver
// thread, running free as it does in the editor (its guard estimates the
// limit every 250 steps). The editor by hand makes 8,500 to 290,000 steps of
// these fits in 60 s (README).
void TestFitScans::fittedScansHoldTheirTopologyWhenRelaxed() {
    QFETCH(QString, scan);
    const Mesh points = io::importPoints(QFileInfo(scan).isAbsolute() ? scan : m_data + "/points_3/" + scan);
    FitOptions o;
    o.normals.assign(points.normals.begin(), points.normals.end());
    FitResult r = fit(std::vector<Vec3>(points.vertices.begin(), points.vertices.end()), o);
    const TopologyReport before = r.topology;
    World live = r.world;
    const RunReport run = runGuarded(r.world, 10'000);
    QVERIFY2(!run.failed, run.error.c_str());
    const TopologyReport after = analyze(triangulate(r.world));
    qInfo("%s: %d particles; components, loops, genus %d, %d, %d fitted and %d, %d, %d after 10,000 steps", qPrintable(scan),
          r.world.particles().size(), before.components, before.boundaryLoops, before.genus, after.components,
          after.boundaryLoops, after.genus);
    QCOMPARE(after.components, before.components);
    QCOMPARE(after.boundaryLoops, before.boundaryLoops);
    QCOMPARE(after.genus, before.genus);

    SolverHost host(std::move(live));
    host.start();
    host.setRunning(true);
    QVERIFY2(QTest::qWaitFor([&] { return host.steps() >= 10'000; }, 900'000), "the solver thread stopped");
    host.setRunning(false);
    QVERIFY2(host.lastError().empty(), host.lastError().c_str());
    World stepped;
    QVERIFY(host.post([&](World& w) { stepped = w; }));
    host.sync();
    const TopologyReport onThread = analyze(triangulate(stepped));
    qInfo("%s: %d, %d, %d after %llu steps on the solver thread", qPrintable(scan), onThread.components,
          onThread.boundaryLoops, onThread.genus, static_cast<unsigned long long>(stepped.stepCount()));
    QCOMPARE(onThread.components, before.components);
    QCOMPARE(onThread.boundaryLoops, before.boundaryLoops);
    QCOMPARE(onThread.genus, before.genus);
}

QTEST_GUILESS_MAIN(TestFitScans)
#include "test_fit_scans.moc"
