// SPDX-License-Identifier: GPL-3.0-or-later
// The surface a fit holds its particles to: both projections land on the
// true surface, the fast one agrees with the exact one and leaves a point on
// the surface where it is (else held particles drift), thin parts keep their
// sides, and the open-surface region stops at a hole. The fallback where the
// blended fields disagree is caught by test_fit's noisy two-holed fits: a
// single hold from near the surface does not reach the blend's own zeros,
// which particles found while relaxing (without the fallback the uniform
// noisy fit has a loop and genus 3).
#include "model/fit.h"
#include "model/sample_surface.h"
#include "samplers.h"

#include <QtTest>

using namespace surfel::model;
using namespace surfel::testing;

namespace {

struct Samples {
    std::vector<Vec3> p, n;
    double r0 = 0;
};

Samples onShape(const Shape& s, const SampleOptions& o) {
    Samples out;
    out.p = sample(s, o);
    for (const Vec3& x : out.p) out.n.push_back(s.gradient(x).normalized());
    out.r0 = estimateSpacing(out.p);
    return out;
}

/// Points up to `offset` r0 off the samples, in random directions.
std::vector<Vec3> nearSamples(const Samples& s, double offset, int every, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> g;
    std::vector<Vec3> out;
    for (std::size_t i = 0; i < s.p.size(); i += every)
        out.push_back(s.p[i] + offset * s.r0 * Vec3(g(rng), g(rng), g(rng)).normalized());
    return out;
}

}  // namespace

class TestSampleSurface : public QObject {
    Q_OBJECT
private slots:
    void bothProjectionsLandOnTheSurface_data();
    void bothProjectionsLandOnTheSurface();
    void holdLeavesASurfacePointWhereItIs();
    void thinPartKeepsItsSides();
    void regionStopsAtAHole();
    void holdStartingFromAnySampleIsTheSame_data();
    void holdStartingFromAnySampleIsTheSame();
};

void TestSampleSurface::bothProjectionsLandOnTheSurface_data() {
    QTest::addColumn<int>("shape");
    QTest::addColumn<double>("bound");     // (r0) from the true surface, and apart
    QTest::addColumn<double>("degrees");   // normal from the true normal
    QTest::addRow("sphere") << 0 << 0.01 << 1.0;
    QTest::addRow("torus") << 1 << 0.05 << 5.0;
    // the junction of the two tori is a concave crease the 40 samples span
    QTest::addRow("two-holed") << 2 << 0.2 << 20.0;
}

void TestSampleSurface::bothProjectionsLandOnTheSurface() {
    QFETCH(int, shape);
    QFETCH(double, bound);
    QFETCH(double, degrees);
    const Shape shapes[] = {sphereShape(), torusShape(), twoHoledShape()};
    const Shape& sh = shapes[shape];
    const Samples s = onShape(sh, {2000, true, 0.0, 5});
    const SampleSurface surface(s.p, s.n, 40, 1);
    double worstHold = 0, worstProject = 0, apart = 0, turned = 0;
    for (const Vec3& start : nearSamples(s, 0.5, 3, 7)) {
        const Vec3 facing = sh.gradient(start).normalized();
        Vec3 held = start, projected = start;
        const Vec3 nh = surface.hold(held, facing);
        surface.project(projected, &facing);
        worstHold = std::max(worstHold, std::abs(sh.distance(held)) / s.r0);
        worstProject = std::max(worstProject, std::abs(sh.distance(projected)) / s.r0);
        apart = std::max(apart, (held - projected).norm() / s.r0);
        turned = std::max(turned, std::acos(std::clamp(nh.dot(sh.gradient(held).normalized()), -1.0, 1.0)));
    }
    qInfo("%s: r0 %.4f; farthest from the true surface: held %.4f r0, projected %.4f r0; apart %.4f r0; normal %.2f deg",
          sh.name.c_str(), s.r0, worstHold, worstProject, apart, turned * 180 / std::numbers::pi);
    QVERIFY2(worstHold < bound, qPrintable(QString::number(worstHold)));
    QVERIFY2(worstProject < bound, qPrintable(QString::number(worstProject)));
    QVERIFY2(apart < bound, qPrintable(QString::number(apart)));
    QVERIFY2(turned * 180 / std::numbers::pi < degrees, qPrintable(QString::number(turned)));
}

void TestSampleSurface::holdLeavesASurfacePointWhereItIs() {
    // A hold that moved a point already on the surface sideways would move
    // every particle of a fit a little at every hold, always the same way.
    // Along the normal a second hold may still converge (or switch between
    // the blend and moving least squares, which lie a few hundredths of r0
    // apart where the fields disagree).
    const Shape sh = torusShape();
    const Samples s = onShape(sh, {2000, true, 0.0, 3});
    const SampleSurface surface(s.p, s.n, 40, 1);
    double along = 0, sideways = 0;
    for (Vec3 x : nearSamples(s, 0.3, 2, 11)) {
        Vec3 facing = sh.gradient(x).normalized();
        facing = surface.hold(x, facing);
        const Vec3 once = x;
        surface.hold(x, facing);
        const Vec3 d = x - once, g = sh.gradient(x).normalized();
        along = std::max(along, std::abs(d.dot(g)) / s.r0);
        sideways = std::max(sideways, (d - d.dot(g) * g).norm() / s.r0);
    }
    qInfo("a second hold moved a point by at most %.2e r0 along the normal and %.2e r0 sideways", along, sideways);
    QVERIFY2(sideways < 2e-3, qPrintable(QString::number(sideways)));
    QVERIFY2(along < 0.05, qPrintable(QString::number(along)));
}

void TestSampleSurface::thinPartKeepsItsSides() {
    // two sheets 0.6 r0 apart facing away from each other (a fin), as
    // dense as each other: about half of any point's 40 nearest samples are
    // the far side's. A particle on either side, a little off it, goes back
    // to its own side, all over the fin.
    std::vector<Vec3> p, n;
    const double r0 = 0.1, gap = 0.6 * r0;
    for (int i = -15; i <= 15; ++i)
        for (int j = -15; j <= 15; ++j)
            for (int side : {-1, 1}) {
                p.emplace_back(i * r0 + 0.3 * r0 * (side > 0), j * r0, side * gap / 2);
                n.emplace_back(0, 0, side);
            }
    const SampleSurface surface(p, n, 40, 1);
    int wrongHeld = 0, wrongProjected = 0, count = 0;
    for (int i = -5; i <= 5; ++i)
        for (int j = -5; j <= 5; ++j)
            for (int side : {-1, 1}) {
                const Vec3 facing(0, 0, side);
                Vec3 held(0.37 * i * r0, 0.41 * j * r0, side * (gap / 2 + 0.1 * r0 * ((i + j) % 2))), projected = held;
                surface.hold(held, facing);
                surface.project(projected, &facing);
                wrongHeld += std::abs(held.z() - side * gap / 2) > 0.02 * r0;
                wrongProjected += std::abs(projected.z() - side * gap / 2) > 0.02 * r0;
                ++count;
            }
    qInfo("of %d points, %d held and %d projected onto the wrong side", count, wrongHeld, wrongProjected);
    QCOMPARE(wrongHeld, 0);
    // Moving least squares takes the facing share over all 40 samples, and
    // across a fin that is about a half: below it all 40 shape the surface
    // and the particle goes wherever their majority faces (30 of these 242).
    // Deciding the side by the nearest 8 fixes this fin but, tried on the
    // fits, split a noisy two-holed surface and CGAL's bunny at 2,000 points.
    QEXPECT_FAIL("", "moving least squares decides a thin part's side over all 40 samples", Continue);
    QCOMPARE(wrongProjected, 0);
}

void TestSampleSurface::regionStopsAtAHole() {
    // a flat square with a round hole of radius 4 r0
    std::vector<Vec3> p, n;
    const double r0 = 0.1;
    for (int i = -20; i <= 20; ++i)
        for (int j = -20; j <= 20; ++j)
            if (std::hypot(i, j) > 4) {
                p.emplace_back(i * r0, j * r0, 0);
                n.emplace_back(0, 0, 1);
            }
    const SpatialIndex index(p);
    std::vector<int> scratch;
    QVERIFY(bridged(Vec3(10.3 * r0, 0.4 * r0, 0), p, index, 2 * r0, 0.5 * r0, scratch));   // among the samples
    QVERIFY(!bridged(Vec3(0, 0, 0), p, index, 2 * r0, 0.5 * r0, scratch));   // the hole's middle, gap 2 r0
    QVERIFY(bridged(Vec3(0, 0, 0), p, index, 9 * r0, 0.5 * r0, scratch));    // a gap wider than the hole
    QVERIFY(!bridged(Vec3(25 * r0, 0, 0), p, index, 9 * r0, 0.5 * r0, scratch));   // beyond the rim

    SampleSurface surface(p, n, 40, 1);
    surface.setRegion(2 * r0, 0.5 * r0);
    Vec3 x(0, 0, 0.2 * r0);
    surface.hold(x, Vec3(0, 0, 1));
    QVERIFY2(x.head<2>().norm() > 3 * r0, qPrintable(QString::number(x.head<2>().norm() / r0)));   // pulled towards the rim
    QVERIFY2(std::abs(x.z()) < 1e-9, qPrintable(QString::number(x.z())));
}

void TestSampleSurface::holdStartingFromAnySampleIsTheSame_data() {
    QTest::addColumn<int>("count");
    QTest::addColumn<double>("offset");   // (r0) how far the points start from a sample
    QTest::addRow("near the samples") << 2000 << 0.3;
    QTest::addRow("far from them") << 2000 << 3.0;
    QTest::addRow("fewer samples than a ring") << 12 << 0.5;
}

void TestSampleSurface::holdStartingFromAnySampleIsTheSame() {
    // A held particle's samples are looked for among the neighbours of the
    // sample nearest it at its last hold, and the k-d tree is asked only
    // when those may not be the nearest. Whatever sample the search starts
    // from (the right one, a stale one, one across the shape, none, one out
    // of range) the hold must land exactly where the k-d tree's would: the
    // fit's results did not change by a digit when it came in.
    QFETCH(int, count);
    QFETCH(double, offset);
    const Shape sh = torusShape();
    // four times as dense at one end as at the other: rings of every reach
    const Samples s = onShape(sh, {count, false, 0.0, 5});
    const SampleSurface surface(s.p, s.n, std::min<int>(40, int(s.p.size())), 1);
    std::mt19937 rng(17);
    std::uniform_int_distribution<int> anySample(0, int(s.p.size()) - 1);
    int points = 0, differ = 0, hintsWrong = 0;
    for (const Vec3& start : nearSamples(s, offset, count > 100 ? 5 : 1, 23)) {
        const Vec3 facing = sh.gradient(start).normalized();
        Vec3 plain = start;
        const Vec3 plainNormal = surface.hold(plain, facing);
        const int own = surface.index().nearest(start);
        for (const int from : {own, anySample(rng), -1, int(s.p.size()) + 5}) {
            Vec3 held = start;
            int last = from;
            const Vec3 n = surface.hold(held, facing, &last);
            differ += held != plain || n != plainNormal;
            hintsWrong += (s.p[last] - start).norm() != (s.p[own] - start).norm();   // the nearest, or as near
        }
        ++points;
    }
    qInfo("%d points held from four starting samples each: %d differ from the k-d tree's, %d left a wrong nearest",
          points, differ, hintsWrong);
    QVERIFY(points > 0);
    QCOMPARE(differ, 0);
    QCOMPARE(hintsWrong, 0);
}

QTEST_APPLESS_MAIN(TestSampleSurface)
#include "test_sample_surface.moc"
