// SPDX-License-Identifier: GPL-3.0-or-later
// The paper's figure scenes (note section 9) played to their end, with the
// outcome each figure shows asserted: a weld makes one surface, a cut two,
// a crease keeps its fold sharp, a stretched sheet grows without tearing.
#include "test_util.h"

#include "model/analysis.h"
#include "model/creation.h"
#include "model/scenes/figures.h"
#include "model/spatial_index.h"
#include "model/triangulate.h"

#include <QtTest>

using namespace surfel::model;
using namespace surfel::test;

namespace {

/// Plays a scene's timeline to its end; every step must succeed.
void play(World& w) {
    QVERIFY(w.playing());
    while (w.playing()) {
        const StepResult r = w.step();
        QVERIFY2(r.ok, r.error.c_str());
    }
}

/// The angle (degrees) between the mean normals of two sets of particles.
double angleBetween(const World& w, auto&& inFirst, auto&& inSecond) {
    Vec3 a = Vec3::Zero(), b = Vec3::Zero();
    const ParticleSet& s = w.particles();
    for (int i = 0; i < s.size(); ++i) {
        if (inFirst(i)) a += s.normal(i);
        if (inSecond(i)) b += s.normal(i);
    }
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180 / std::numbers::pi;
}

/// The widest angular opening (degrees) around any free particle among its
/// neighbours within 2 r0: above ~150 degrees the particle borders a hole
/// more than 2 r0 across. By creation's neighbourGaps, over all particles.
double widestOpeningByGaps(const World& w) {
    double worst = 0;
    for (int i = 0; i < w.particles().size(); ++i) {
        if (w.particles().has(i, ParticleFlag::Fixed)) continue;
        const std::vector<double> gaps = neighbourGaps(w, i, 2.0);
        worst = std::max(worst, gaps.empty() ? 360.0 : *std::max_element(gaps.begin(), gaps.end()));
    }
    return worst;
}

/// The same measure with the neighbours found through a spatial index, fast
/// enough to be taken at every step.
double widestOpening(const World& w) {
    const ParticleSet& s = w.particles();
    const double reach = 2.0 * w.params().r0;
    const SpatialIndex index(s.p);
    std::vector<int> near;
    std::vector<double> angles;
    double worst = 0;
    for (int i = 0; i < s.size(); ++i) {
        if (s.has(i, ParticleFlag::Fixed)) continue;
        const Vec3 t1 = s.q[i] * Vec3::UnitX(), t2 = s.q[i] * Vec3::UnitY();
        index.within(s.p[i], reach, near);
        angles.clear();
        for (int j : near) {
            const Vec3 r = s.p[j] - s.p[i];
            if (j != i && r.squaredNorm() < reach * reach)
                angles.push_back(std::atan2(r.dot(t2), r.dot(t1)) * 180 / std::numbers::pi);
        }
        if (angles.empty()) return 360;
        std::sort(angles.begin(), angles.end());
        double widest = angles.front() + 360 - angles.back();
        for (std::size_t k = 1; k < angles.size(); ++k) widest = std::max(widest, angles[k] - angles[k - 1]);
        worst = std::max(worst, widest);
    }
    return worst;
}

}  // namespace

class TestFigures : public QObject {
    Q_OBJECT
private slots:
    void weldMakesOneUniformSurface();
    void cutMakesTwoSurfaces();
    void creaseKeepsTheFoldSharp();
    void stretchGrowsWithoutTearing();
    void clothDrapesOverTheBar();
    void sphereBecomesATorus();
    void loopedSheetGrowsAHandle();
    void everyFigureSceneBuilds();
};

void TestFigures::sphereBecomesATorus() {
    World w = scenes::torusScene();
    TopologyReport t = analyze(triangulate(w.particles(), w.params().r0));
    QCOMPARE(t.genus, 0);
    QCOMPARE(t.boundaryLoops, 0);
    const std::vector<ParticleId> sphere = w.particles().id;
    play(w);
    t = analyze(triangulate(w.particles(), w.params().r0));
    int sphereGone = 0;   // old sphere particles trapped between the tools
    for (ParticleId id : sphere) sphereGone += w.particles().indexOf(id) < 0;
    qInfo("sphere -> torus: %d particles (%llu created, %llu deleted, %d of them the sphere's), %d components, genus %d, "
          "%d boundary loops, chi %d",
          w.particles().size(), (unsigned long long)w.createdCount(), (unsigned long long)w.deletedCount(), sphereGone,
          t.components, t.genus, t.boundaryLoops, t.eulerCharacteristic);
    // paper Figure 12: particles are made by stretching as the torus forms, and
    // old sphere particles are deleted when trapped between the two tools
    QVERIFY(w.createdCount() > 0);
    QVERIFY(w.deletedCount() > 0);
    QVERIFY(sphereGone > 0);
    QCOMPARE(t.components, 1);
    QCOMPARE(t.boundaryLoops, 0);   // closed
    QCOMPARE(t.genus, 1);           // with one handle: a torus
    QCOMPARE(t.eulerCharacteristic, 0);
    QCOMPARE(t.nonManifoldEdges, 0);
}

void TestFigures::loopedSheetGrowsAHandle() {
    World w = scenes::handleScene();
    const double r0 = w.params().r0;
    TopologyReport t = analyze(triangulate(w.particles(), r0));
    QCOMPARE(t.genus, 0);   // a disc, bent
    QCOMPARE(t.boundaryLoops, 1);
    const Vec3 axis = w.solids().front().position;   // where the presses meet
    play(w);
    t = analyze(triangulate(w.particles(), r0));
    // the tunnel is open: nothing is left near the presses' axis between the layers
    double nearestToAxis = 1e9;
    for (const Vec3& p : w.particles().p) nearestToAxis = std::min(nearestToAxis, (p - axis).head<2>().norm());
    qInfo("handle: %d particles, %d components, genus %d, %d boundary loops, chi %d, nearest to the axis %.2f r0",
          w.particles().size(), t.components, t.genus, t.boundaryLoops, t.eulerCharacteristic, nearestToAxis);
    QCOMPARE(connectedComponents(w.particles().p, 1.5 * r0), 1);
    QCOMPARE(t.components, 1);
    QCOMPARE(t.genus, 1);           // the loop is now a handle
    QCOMPARE(t.boundaryLoops, 1);   // the strip's rim, and no hole left open
    QCOMPARE(t.nonManifoldEdges, 0);
    QVERIFY(nearestToAxis > 1.53 * r0);   // measured 3.06 r0: at least half
}

void TestFigures::clothDrapesOverTheBar() {
    World w = scenes::drapeScene();
    const Solid bar = w.solids().front();
    play(w);
    double lowest = 1e9, closest = 1e9;
    for (const Vec3& p : w.particles().p) {
        lowest = std::min(lowest, p.z());
        closest = std::min(closest, bar.signedDistance(p));
    }
    const TopologyReport t = analyze(triangulate(w.particles(), w.params().r0));
    qInfo("drape: lowest point %.2f (bar axis at %.2f), closest to the bar %.3f, genus %d, %d loops", lowest,
          bar.position.z(), closest, t.genus, t.boundaryLoops);
    QVERIFY(lowest < bar.position.z() - bar.size.x());   // hangs below the bar on both sides
    QVERIFY(closest >= bar.margin - 1e-9);                // and never through it
    QCOMPARE(t.components, 1);                           // one cloth, not torn ...
    QCOMPARE(t.genus, 0);                                // ... nor crumpled
    QCOMPARE(t.boundaryLoops, 1);
}

void TestFigures::weldMakesOneUniformSurface() {
    World w = scenes::weldScene();
    const double r0 = w.params().r0;
    QCOMPARE(connectedComponents(w.particles().p, 1.5 * r0), 2);
    play(w);
    QCOMPARE(connectedComponents(w.particles().p, 1.5 * r0), 1);
    const SpacingStats st = spacingStats(nearestDistances(w.particles().p));
    qInfo("welded: %d particles, nearest-neighbour spacing %.4f +- %.4f r0, widest %.4f", w.particles().size(),
          st.mean, st.stddev, st.max);
    // uniform: the widest nearest-neighbour gap 0.0038 r0 above the mean and
    // the spread 0.0009 r0 (measured; a seam left open would show as a
    // wider gap): twice each
    QVERIFY2(st.max < st.mean + 0.008 * r0, qPrintable(QString("widest %1").arg(st.max)));
    QVERIFY2(st.stddev < 0.002 * r0, qPrintable(QString("spread %1").arg(st.stddev)));
    const TopologyReport t = analyze(triangulate(w.particles(), r0));
    QCOMPARE(t.components, 1);
    QCOMPARE(t.boundaryLoops, 1);   // one rim, no seam left open
    QCOMPARE(t.flippedFaces, 0);
}

void TestFigures::cutMakesTwoSurfaces() {
    World w = scenes::cutScene();
    const double r0 = w.params().r0, xCut = w.solids().front().position.x();
    QCOMPARE(connectedComponents(w.particles().p, 1.5 * r0), 1);
    const int before = w.particles().size();
    play(w);
    std::vector<int> label;
    QCOMPARE(connectedComponents(w.particles().p, 1.5 * r0, &label), 2);
    // each piece lies wholly on one side of the knife's path, and nothing straddles it
    int side[2] = {0, 0};
    double closest = 1e9;
    for (int i = 0; i < w.particles().size(); ++i) {
        const double x = w.particles().p[i].x() - xCut;
        closest = std::min(closest, std::abs(x));
        side[label[i]] |= x < 0 ? 1 : 2;
    }
    qInfo("cut: %d of %d particles kept, nearest to the path %.3f r0", w.particles().size(), before, closest);
    QVERIFY(side[0] == 1 || side[0] == 2);
    QVERIFY(side[1] == 1 || side[1] == 2);
    QVERIFY(side[0] != side[1]);
    QVERIFY(closest > 0.57 * r0);   // measured 1.14 r0: at least half
    // and the pieces stay apart: beyond the interaction range after settling
    for (int k = 0; k < 500; ++k) w.step();
    QCOMPARE(connectedComponents(w.particles().p, w.params().cutoffAbs()), 2);
}

void TestFigures::creaseKeepsTheFoldSharp() {
    // rows 6 and 8 flank the creased row 7; the hand holds the far half at 60 degrees
    auto row = [](const World& w, int i) { return int((w.particles().id[i] - 1) / 14); };
    double across[2], folds[2];
    for (int creased = 0; creased < 2; ++creased) {
        World w = scenes::creaseScene(creased);
        play(w);
        across[creased] = angleBetween(
            w, [&](int i) { return row(w, i) == 6; }, [&](int i) { return row(w, i) == 8; });
        const double fold = angleBetween(
            w, [&](int i) { return row(w, i) <= 5; }, [&](int i) { return row(w, i) >= 9; });
        folds[creased] = fold;
        // both are folded by the same hand, which holds the far half at 60
        // degrees (measured 60.0000 both times)
        QVERIFY(std::abs(fold - 60) < 0.01);
    }
    qInfo("bend between the rows flanking the fold: creased %.1f deg, uncreased %.1f deg (folded by %.4f and %.4f deg)",
          across[1], across[0], folds[1], folds[0]);
    QVERIFY(across[1] > 45);   // sharp: almost all of the 60 degrees at the crease
    QVERIFY(across[0] < 30);   // smooth: spread over several rows
}

void TestFigures::stretchGrowsWithoutTearing() {
    World w = scenes::stretchScene();
    QCOMPARE(w.params().stretchRule.dMin, 2.0);   // the paper's threshold, as Figure 8 has it
    const Solid& ball = w.solids().front();
    const int before = w.particles().size();
    // at every step until the ball's lowest point has passed the rim's plane
    // (particles move at every step, so the opening may change at any): the
    // widest opening, and the longest run of steps with a hole of 2 r0 open
    constexpr double kHole = 150;
    double worstWhilePushing = 0, openingAtEnd = 0;
    int worstAt = 0, pushing = 0, holeOpenFor = 0, longestHole = 0, parted = 0;
    while (w.playing()) {
        QVERIFY(w.step().ok);
        // one sheet at every step of the whole timeline, the ball's passing too
        parted += connectedComponents(w.particles().p, 1.5 * w.params().r0) != 1;
        if (ball.position.z() >= ball.size.x()) continue;
        ++pushing;
        const double opening = widestOpening(w);
        if (opening > worstWhilePushing) worstAt = int(w.stepCount());
        worstWhilePushing = std::max(worstWhilePushing, opening);
        holeOpenFor = opening > kHole ? holeOpenFor + 1 : 0;
        longestHole = std::max(longestHole, holeOpenFor);
        openingAtEnd = opening;
    }
    const double spacingMin = spacingStats(nearestDistances(w.particles().p)).min;
    qInfo("stretch: %d -> %d particles (%llu created, %llu removed); while pushing (%d steps) the widest opening "
          "%.1f deg at step %d, above %.0f deg for at most %d steps in a row, %.1f deg at the end; closest pair %.3f r0",
          before, w.particles().size(), (unsigned long long)w.createdCount(), (unsigned long long)w.deletedCount(),
          pushing, worstWhilePushing, worstAt, kHole, longestHole, openingAtEnd, spacingMin / w.params().r0);
    QCOMPARE(widestOpening(w), widestOpeningByGaps(w));   // the fast measure is creation's
    // measured 62 created: at least half
    QVERIFY(w.particles().size() > before + 30);
    // The stretching rule (every 2 steps) fills an opening within a few
    // steps, not at once: sampled at every step, a hole of 2 r0 opened once,
    // for 5 steps (157 degrees at its widest); the bounds are twice that
    // time and 165 degrees. No tear: no hole stays open, none at the end.
    QVERIFY2(longestHole <= 10, qPrintable(QString("a hole open for %1 steps").arg(longestHole)));
    QVERIFY2(worstWhilePushing < 165, qPrintable(QString("widest opening %1").arg(worstWhilePushing)));
    QVERIFY2(openingAtEnd < kHole, qPrintable(QString("opening at the end %1").arg(openingAtEnd)));
    QCOMPARE(connectedComponents(w.particles().p, 1.5 * w.params().r0), 1);
    QCOMPARE(parted, 0);
    // no two particles crowd each other
    QVERIFY(spacingMin > 0.8 * w.params().r0);
}

void TestFigures::everyFigureSceneBuilds() {
    for (const std::string& name : scenes::figureNames()) {
        World w;
        QVERIFY2(scenes::figureByName(name, w), name.c_str());
        QVERIFY(w.particles().size() > 0);
        QVERIFY(!w.timeline().empty());
        QVERIFY(w.playing());
        for (const Solid& s : w.solids()) QVERIFY2(s.problems().empty(), name.c_str());
    }
    World w;
    QVERIFY(!scenes::figureByName("no such figure", w));
}

QTEST_GUILESS_MAIN(TestFigures)
#include "test_figures.moc"
