// SPDX-License-Identifier: GPL-3.0-or-later
// Fitting surfaces to scattered points (paper section 7): topology, accuracy
// against the true surface, open against closed, and holes against --max-gap.

#include "model/fit.h"
#include "samplers.h"

#include <QTest>
#include <cmath>

Q_DECLARE_METATYPE(std::vector<Eigen::Vector3d>)

using namespace surfel::model;
using namespace surfel::testing;

namespace {

struct Outcome {
    FitResult fit;
    double meanToTruth = 0, maxToTruth = 0;   ///< mesh vertices to the true surface, over the diagonal
};

/// Set in the sanitizer jobs of CI.
bool quick() { return qEnvironmentVariableIsSet("SURFEL_QUICK_TESTS"); }
/// Point counts: halved there (the sanitizers run the fit about 3x slower).
int points(int n) { return quick() ? n / 2 : n; }

Outcome fitShape(const Shape& shape, const SampleOptions& so, const FitOptions& fo = {}, bool paper = false) {
    const std::vector<Vec3> pts = sample(shape, so);
    Outcome out{paper ? fitPaper(pts, fo) : fit(pts, fo)};
    const Mesh& m = out.fit.mesh;
    double sum = 0;
    for (const Vec3& v : m.vertices) {
        const double d = shape.distance(v) / shape.diagonal();
        sum += d;
        out.maxToTruth = std::max(out.maxToTruth, d);
    }
    out.meanToTruth = m.vertices.empty() ? 1 : sum / double(m.vertices.size());
    const TopologyReport& t = out.fit.topology;
    const FitStats& st = out.fit.stats;
    qInfo("%s %s noise %.1f%%: %d points -> %d particles (%d seeds, %d grown, %d rounds, %s, %d boundary samples in %d runs); "
          "V %d F %d components %d loops %d genus %d non-manifold %d flipped %d; to truth mean %.3f%% max %.3f%%",
          shape.name.c_str(), so.uniform ? "uniform" : "ramp", so.noise * 100, st.samples, st.particles, st.seeds, st.grown,
          st.rounds, st.closed ? "closed" : "open", st.boundarySamples, st.boundaryChains, t.vertices, t.faces, t.components,
          t.boundaryLoops, t.genus, t.nonManifoldEdges, t.flippedFaces, 100 * out.meanToTruth, 100 * out.maxToTruth);
    return out;
}

}  // namespace

class TestFit : public QObject {
    Q_OBJECT
private slots:
    void closedShapes_data();
    void closedShapes();
    void openHemisphere();
    void holeAgainstMaxGap_data();
    void holeAgainstMaxGap();
    void spacingIsScaleInvariant();
    void noiseSetsTheFinestSpacing();
    void distanceToMeshIsExact();
    void pointSetsWithNoSurface_data();
    void pointSetsWithNoSurface();
    void cancels();
    void normalsWithoutConsistentSignsAreTurned();
    void paperMethod_data();
    void paperMethod();
};

void TestFit::closedShapes_data() {
    QTest::addColumn<int>("shape");
    QTest::addColumn<bool>("uniform");
    QTest::addColumn<double>("noise");
    const char* names[] = {"sphere", "ellipsoid", "torus", "two-holed"};
    // the sanitizer builds run a few times slower: one closed and one noisy case there
    if (quick()) {
        QTest::addRow("torus uniform clean") << 2 << true << 0.0;
        QTest::addRow("sphere ramp noisy") << 0 << false << 0.01;
        return;
    }
    for (int s = 0; s < 4; ++s)
        for (bool uniform : {true, false})
            for (double noise : {0.0, 0.01})
                QTest::addRow("%s %s %s", names[s], uniform ? "uniform" : "ramp", noise > 0 ? "noisy" : "clean")
                    << s << uniform << noise;
}

void TestFit::closedShapes() {
    QFETCH(int, shape);
    QFETCH(bool, uniform);
    QFETCH(double, noise);
    const Shape shapes[] = {sphereShape(), ellipsoidShape(), torusShape(), twoHoledShape()};
    const Shape& s = shapes[shape];
    SampleOptions so;
    so.count = points(shape >= 2 ? 3000 : 2000);
    so.uniform = uniform;
    so.noise = noise;
    const Outcome o = fitShape(s, so);
    const TopologyReport& t = o.fit.topology;
    QCOMPARE(o.fit.stats.closed, true);
    QCOMPARE(t.components, 1);
    QCOMPARE(t.boundaryLoops, 0);
    QCOMPARE(t.genus, s.genus);
    QCOMPARE(t.nonManifoldEdges, 0);
    QCOMPARE(t.nonManifoldVertices, 0);
    QCOMPARE(t.inconsistentEdges, 0);
    QCOMPARE(t.flippedFaces, 0);
    QVERIFY2(o.meanToTruth < (noise > 0 ? 0.015 : 0.005), qPrintable(QString::number(o.meanToTruth)));
}

void TestFit::openHemisphere() {
    // auto-detected as open: the rim is kept, not closed over
    const Outcome o = fitShape(hemisphereShape(), {points(2000), true, 0.0, 3});
    const TopologyReport& t = o.fit.topology;
    QCOMPARE(o.fit.stats.closed, false);
    QVERIFY(o.fit.stats.boundaryChains >= 1);
    QCOMPARE(t.components, 1);
    QCOMPARE(t.boundaryLoops, 1);
    QCOMPARE(t.genus, 0);
    QCOMPARE(t.flippedFaces, 0);
    QVERIFY(o.meanToTruth < 0.005);
    // nothing grew below the rim (the data stop at z = 0)
    double lowest = 1;
    for (const Vec3& v : o.fit.mesh.vertices) lowest = std::min(lowest, v.z());
    QVERIFY2(lowest > -1.5 * o.fit.stats.r0, qPrintable(QString::number(lowest / o.fit.stats.r0)));
}

void TestFit::holeAgainstMaxGap_data() {
    QTest::addColumn<double>("gapOverHole");
    QTest::addColumn<int>("loops");
    QTest::addRow("gap narrower than the hole: it stays") << 0.6 << 2;
    QTest::addRow("gap wider than the hole: it closes") << 1.4 << 1;
}

void TestFit::holeAgainstMaxGap() {
    QFETCH(double, gapOverHole);
    QFETCH(int, loops);
    const double radius = 0.2;
    FitOptions fo;
    fo.maxGap = gapOverHole * 2 * radius;
    for (bool noisy : {false, true}) {
        if (noisy && quick()) break;
        const Outcome o = fitShape(saddleShape(radius), {points(2500), true, noisy ? 0.005 : 0.0, 4}, fo);
        const TopologyReport& t = o.fit.topology;
        QCOMPARE(o.fit.stats.closed, false);
        QCOMPARE(t.components, 1);
        QCOMPARE(t.boundaryLoops, loops);
        QCOMPARE(t.genus, 0);
        QCOMPARE(t.flippedFaces, 0);
        QVERIFY(o.meanToTruth < (noisy ? 0.015 : 0.005));
    }
}

void TestFit::spacingIsScaleInvariant() {
    // the same samples scaled by 1000 give a spacing 1000 times larger, and
    // a white-noise and a blue-noise sampling of one density agree within 15%
    const std::vector<Vec3> pts = sample(sphereShape(), {1500, true, 0.0, 5});
    std::vector<Vec3> big;
    for (const Vec3& p : pts) big.push_back(1000 * p);
    const double s = estimateSpacing(pts), sBig = estimateSpacing(big);
    QVERIFY(std::abs(sBig / s - 1000) < 1e-6 * 1000);
    const double hexSpacing = std::sqrt(4 * M_PI / (1500 * std::sqrt(3.0) / 2));
    QVERIFY2(std::abs(s / hexSpacing - 1) < 0.15, qPrintable(QString::number(s / hexSpacing)));
    std::mt19937 rng(7);
    const std::vector<Vec3> blue = thinned(project(sphereShape(), 40000, rng), 0.9 * hexSpacing);
    const double hexBlue = std::sqrt(4 * M_PI / (blue.size() * std::sqrt(3.0) / 2));
    QVERIFY2(std::abs(estimateSpacing(blue) / hexBlue - 1) < 0.15, qPrintable(QString::number(estimateSpacing(blue) / hexBlue)));
}

// The samples' noise is measured across the surface (scale invariant, a
// small fraction of the spacing on clean samples, near the noise where it
// is below the spacing), and a fit is no finer than 2.5 times it: 10,000
// points of a sphere with noise of 1% of the diagonal (0.9 of their
// spacing) fit at a coarser spacing, closed and of genus 0, where the clean
// points fit at their own.
void TestFit::noiseSetsTheFinestSpacing() {
    const Shape sphere = sphereShape();
    const std::vector<Vec3> clean = sample(sphere, {10000, true, 0.0, 21});
    const double spacing = estimateSpacing(clean), cleanNoise = estimateNoise(clean);
    std::vector<Vec3> big;
    for (const Vec3& p : clean) big.push_back(1000 * p);
    QVERIFY(std::abs(estimateNoise(big) / cleanNoise - 1000) < 1e-6 * 1000);
    double last = cleanNoise;
    for (double sigma : {0.1, 0.25, 0.5}) {   // of the spacing
        const std::vector<Vec3> noisy = sample(sphere, {10000, true, sigma * spacing / sphere.diagonal(), 21});
        const double found = estimateNoise(noisy);
        qInfo("noise %.2f of the spacing: measured %.3f (clean %.3f)", sigma, found / spacing, cleanNoise / spacing);
        QVERIFY(found > last);
        QVERIFY2(std::abs(found / (sigma * spacing) - 1) < 0.25, qPrintable(QString::number(found / (sigma * spacing))));
        last = found;
    }
    QVERIFY(cleanNoise < 0.05 * spacing);

    const FitResult fine = fit(clean);
    QCOMPARE(fine.stats.r0, spacing);
    const std::vector<Vec3> noisy = sample(sphere, {10000, true, 0.01, 21});
    const FitResult coarse = fit(noisy);
    qInfo("1%% noise: spacing %.4f (the samples' %.4f, the noise %.4f), %d particles; %d component(s), %d loop(s), "
          "genus %d", coarse.stats.r0, estimateSpacing(noisy), coarse.stats.noise, coarse.stats.particles,
          coarse.topology.components, coarse.topology.boundaryLoops, coarse.topology.genus);
    QVERIFY(std::abs(coarse.stats.r0 - 2.5 * coarse.stats.noise) < 1e-12 * coarse.stats.r0);
    QVERIFY(coarse.stats.r0 > 1.1 * estimateSpacing(noisy));
    QCOMPARE(coarse.topology.components, 1);
    QCOMPARE(coarse.topology.boundaryLoops, 0);
    QCOMPARE(coarse.topology.genus, 0);
}

void TestFit::distanceToMeshIsExact() {
    // a unit square of two triangles: points above, beside and at a corner
    Mesh m;
    m.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};
    m.faces = {Face{0, 1, 2}, Face{0, 2, 3}};
    const MeshDistance d = distanceToMesh({Vec3(0.5, 0.25, 0.3), Vec3(1.5, 0.5, 0), Vec3(-0.3, -0.4, 0)}, m);
    QVERIFY(std::abs(d.max - 0.5) < 1e-12);
    QVERIFY(std::abs(d.mean - (0.3 + 0.5 + 0.5) / 3) < 1e-12);
}

void TestFit::pointSetsWithNoSurface_data() {
    QTest::addColumn<std::vector<Vec3>>("points");
    QTest::addColumn<QString>("reason");
    QTest::addRow("three") << std::vector<Vec3>{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)} << "at least 4";
    QTest::addRow("identical") << std::vector<Vec3>(50, Vec3(1, 2, 3)) << "identical";
    std::vector<Vec3> line, nan;
    for (int i = 0; i < 50; ++i) line.push_back(Vec3(i, 2 * i, -i));
    QTest::addRow("collinear") << line << "collinear";
    nan = sample(sphereShape(), {200, true, 0.0, 1});
    nan[17].y() = std::nan("");
    QTest::addRow("nan") << nan << "point 18";
    std::vector<Vec3> inf = sample(sphereShape(), {200, true, 0.0, 1});
    inf[3].x() = HUGE_VAL;
    QTest::addRow("inf") << inf << "point 4";
}

void TestFit::pointSetsWithNoSurface() {
    QFETCH(std::vector<Vec3>, points);
    QFETCH(QString, reason);
    try {
        fit(points);
        QFAIL("no error");
    } catch (const FitError& e) {
        QVERIFY2(QString(e.what()).contains(reason), e.what());
    }
    // a spacing far too small for the points is refused, not attempted
    FitOptions tiny;
    tiny.spacing = 1e-5;
    QVERIFY_THROWS_EXCEPTION(FitError, fit(sample(sphereShape(), {500, true, 0.0, 2}), tiny));
}

// Normals given as directions whose signs follow the axes, not the surface
// (as CGAL's cube.pwn gives a box's opposite faces the same normal): their
// directions are used with signs that agree with their neighbours', and the
// fit is one closed surface facing out. Consistent normals, outwards or
// inwards, are used as they are.
void TestFit::normalsWithoutConsistentSignsAreTurned() {
    const Shape shape = ellipsoidShape();
    SampleOptions so;
    so.count = points(2000);
    const std::vector<Vec3> pts = sample(shape, so);
    FitOptions byAxes, outwards, inwards;
    for (const Vec3& p : pts) {
        const Vec3 n = shape.gradient(p).normalized();
        int axis = 0;
        n.cwiseAbs().maxCoeff(&axis);
        byAxes.normals.push_back(n[axis] < 0 ? -n : n);   // towards +x, +y or +z
        outwards.normals.push_back(n);
        inwards.normals.push_back(-n);
    }
    const auto facingOut = [](const FitResult& r) {
        const ParticleSet& s = r.world.particles();
        int out = 0;
        for (int i = 0; i < s.size(); ++i) out += s.normal(i).dot(s.p[i]) > 0;
        return double(out) / s.size();
    };
    const FitResult turned = fit(pts, byAxes);
    qInfo("normals by the axes: %d of %zu turned; %d components, %d loops, genus %d; %.1f%% of the particles face out",
          turned.stats.normalsTurned, pts.size(), turned.topology.components, turned.topology.boundaryLoops,
          turned.topology.genus, 100 * facingOut(turned));
    QVERIFY(turned.stats.normalsTurned > int(pts.size()) / 4);
    QCOMPARE(turned.topology.components, 1);
    QCOMPARE(turned.topology.boundaryLoops, 0);
    QCOMPARE(turned.topology.genus, 0);
    QVERIFY(facingOut(turned) > 0.99);
    const FitResult out = fit(pts, outwards), in = fit(pts, inwards);
    QCOMPARE(out.stats.normalsTurned, 0);
    QCOMPARE(in.stats.normalsTurned, 0);
    QVERIFY(facingOut(out) > 0.99);
    QVERIFY(facingOut(in) < 0.01);
}

void TestFit::cancels() {
    FitOptions fo;
    int calls = 0;
    fo.progress = [&](const std::string&, double) { return ++calls < 5; };
    const FitResult r = fit(sample(sphereShape(), {800, true, 0.0, 6}), fo);
    QVERIFY(r.cancelled);
    QCOMPARE(calls, 5);
}

void TestFit::paperMethod_data() {
    QTest::addColumn<int>("shape");
    QTest::addRow("sphere") << 0;
    QTest::addRow("hemisphere") << 1;
}

// The paper's method (fit --paper): a fixed particle at every sample, the
// growing rule on closed data and the stretching rule on open data, then the
// samples released. It leaves holes that Surfel's fit closes (1,000 points
// of the sphere: none; 2,000: 8 boundary loops; the hemisphere: 46), so
// what is asserted is the method, one piece and the accuracy.
void TestFit::paperMethod() {
    QFETCH(int, shape);
    const Shape s = shape == 0 ? sphereShape() : hemisphereShape();
    const Outcome o = fitShape(s, {points(1000), true, 0.0, 5}, {}, /*paper=*/true);
    const FitStats& st = o.fit.stats;
    const TopologyReport& t = o.fit.topology;
    QCOMPARE(st.closed, shape == 0);
    QCOMPARE(st.seeds, st.distinctSamples);   // a particle at every sample, none thinned
    QVERIFY(st.grown > st.seeds);             // the samples' nearest distance as r0: gaps to grow into
    QCOMPARE(st.particles, o.fit.world.particles().size());
    for (std::uint8_t f : o.fit.world.particles().flags) QVERIFY(!(f & ParticleFlag::Fixed));   // free to edit
    QCOMPARE(t.components, 1);
    if (shape == 0) QCOMPARE(t.genus, 0);   // (the hemisphere's holes leave genus 6 among 46 loops)
    if (shape == 1) QVERIFY(t.boundaryLoops >= 1);   // the rim stays open
    QCOMPARE(t.nonManifoldEdges, 0);
    QVERIFY2(o.meanToTruth < 0.005, qPrintable(QString::number(o.meanToTruth)));
}

QTEST_GUILESS_MAIN(TestFit)
#include "test_fit.moc"
