// SPDX-License-Identifier: GPL-3.0-or-later
// Particle creation (paper section 7): the stretching and growing rules on
// sheets whose answers are known, and removal of crowded particles.
#include "test_util.h"

#include "model/creation.h"
#include "model/sculpt.h"
#include "model/scenes/generators.h"
#include "model/spatial_index.h"

#include <QtTest>

using namespace surfel::model;
using namespace surfel::test;

namespace {

/// Index of the particle nearest to a point.
int nearestTo(const World& w, const Vec3& at) {
    return SpatialIndex(w.particles().p).nearest(at);
}

double closestPair(const World& w) {
    const auto& p = w.particles().p;
    const SpatialIndex index(p);
    double best = 1e300;
    std::vector<int> near;
    for (std::size_t i = 0; i < p.size(); ++i) {
        index.within(p[i], 2 * w.params().r0, near);
        for (int j : near)
            if (j != int(i)) best = std::min(best, (p[i] - p[j]).norm());
    }
    return best;
}

}  // namespace

class TestCreation : public QObject {
    Q_OBJECT
private slots:
    void aStepAtMostDoublesTheWorld();
    void sheetAtRestHasTheGapsOfThePaper();
    void restingSheetDoesNotGrowWithNarrowGaps();
    void edgesGrowOutward();
    void holeIsFilled();
    void stretchIsIdleOnARestingSheet();
    void stretchFillsAnOpenedSheet();
    void stretchInARegionIsTheFilteredPass();
    void localStretchFillsOnlyNearItsParticleAndEnds();
    void crowdedParticlesAreRemoved();
    void localStretchRunsOnWhileItsRegionMoves();
    void tethersHoldAndFade();
    void keptTethersAreSpringsThatToolsCarry();
    void knifeStrokeClearsItsEarlierBlades();
    void aPullKeepsTheNeighbourListHonest();
};

void TestCreation::sheetAtRestHasTheGapsOfThePaper() {
    const World w = scenes::hexSheet(400);
    const std::vector<double> inner = neighbourGaps(w, nearestTo(w, Vec3::Zero()));
    QCOMPARE(int(inner.size()), 6);
    for (double g : inner) QVERIFY(std::abs(g - 60) < 1e-6);
    // the middle of the bottom row: four neighbours, one gap of 180 degrees
    const World& sheet = w;
    double minY = 1e300;
    for (const Vec3& p : sheet.particles().p) minY = std::min(minY, p.y());
    const std::vector<double> edge = neighbourGaps(w, nearestTo(w, Vec3(0, minY, 0)));
    QCOMPARE(int(edge.size()), 4);
    QVERIFY(std::abs(*std::max_element(edge.begin(), edge.end()) - 180) < 1e-6);
}

// With theta_max < 180 the rule fills notches and holes but stops at straight
// edges: on a resting sheet only the notches of the zig-zag sides fill.
void TestCreation::restingSheetDoesNotGrowWithNarrowGaps() {
    World w = scenes::hexSheet(400);
    Vec3 lo = w.particles().p[0], hi = lo;
    for (const Vec3& p : w.particles().p) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    GrowRule rule;
    rule.thetaMax = 170;
    // a side across the rows is a zig-zag: filling its notches makes new ones,
    // so it advances a column per pass; the rows' own edges never grow
    for (int pass = 0; pass < 3; ++pass) {
        const auto created = grow(w, rule);
        QVERIFY(!created.empty());
        for (ParticleId id : created) {
            const Vec3 p = w.particles().p[w.particles().indexOf(id)];
            QVERIFY2(p.x() < lo.x() + 1e-6 || p.x() > hi.x() - 1e-6, "grew inside the sheet");
            QVERIFY2(p.y() > lo.y() + 0.1 && p.y() < hi.y() - 0.1, "grew off a straight edge");
        }
    }
}

void TestCreation::edgesGrowOutward() {
    World w = scenes::hexSheet(400);
    Vec3 lo = w.particles().p[0], hi = lo;
    for (const Vec3& p : w.particles().p) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    const auto created = grow(w, GrowRule{});
    QVERIFY(created.size() > 40);
    for (ParticleId id : created) {
        const Vec3 p = w.particles().p[w.particles().indexOf(id)];
        const bool outside = p.x() < lo.x() - 0.1 || p.x() > hi.x() + 0.1 || p.y() < lo.y() - 0.1 || p.y() > hi.y() + 0.1;
        QVERIFY2(outside, "a particle grew inside the sheet");
    }
    QVERIFY(closestPair(w) >= 0.8 - 1e-9);
}

void TestCreation::holeIsFilled() {
    World w = scenes::hexSheet(400);
    const int centre = nearestTo(w, Vec3::Zero());
    const Vec3 hole = w.particles().p[centre];
    w.remove(w.particles().id[centre]);
    GrowRule rule;
    rule.thetaMax = 170;   // the hole's 120-degree gaps, not the edges' 180
    int inside = 0;
    for (ParticleId id : grow(w, rule)) {
        const Vec3 p = w.particles().p[w.particles().indexOf(id)];
        if (p.norm() > 5) continue;   // a notch of the zig-zag sides, far from the hole
        ++inside;
        QVERIFY((p - hole).norm() < 0.05);
    }
    QCOMPARE(inside, 1);   // one particle, where the missing one was
}

void TestCreation::stretchIsIdleOnARestingSheet() {
    World w = scenes::hexSheet(400);
    for (int s = 0; s < 200; ++s) w.step();
    QCOMPARE(int(stretch(w).size()), 0);
}

void TestCreation::stretchFillsAnOpenedSheet() {
    World w = scenes::hexSheet(100);
    for (Vec3& p : w.particles().p) p *= 2.1;   // every bond opened to 2.1 r0
    w.touch();
    const int before = w.particles().size();
    const auto created = stretch(w);
    qInfo("%d particles opened to 2.1 r0: %d created at bond midpoints", before, int(created.size()));
    QVERIFY(int(created.size()) > 2 * before);   // about three bonds per particle
    // the rule's fixed point: applied again it finds nothing, nothing is crowded
    QCOMPARE(int(stretch(w).size()), 0);
    QVERIFY(closestPair(w) >= 1.0 - 1e-9);
    // new particles face like their parents
    for (ParticleId id : created) QVERIFY(w.particles().normal(w.particles().indexOf(id)).z() > 0.999);
}

// A pass confined to a ball makes exactly the particles of a pass over the
// world whose filter turns down every midpoint outside the ball, in the same
// order, however little of the world the ball holds.
void TestCreation::stretchInARegionIsTheFilteredPass() {
    World opened = scenes::hexSheet(900);
    for (Vec3& p : opened.particles().p) p *= 2.1;   // every bond opened to 2.1 r0
    opened.touch();
    const Vec3 centre = opened.particles().p[450];
    for (double radius : {0.0, 3.0, 9.5, 200.0}) {
        const Ball ball{centre, radius};
        World filtered = opened, confined = opened;
        const PlacementFilter inside = [&](Vec3& at, Vec3&) { return (at - centre).norm() <= radius; };
        const auto a = stretch(filtered, {}, -1, inside);
        const auto b = stretch(confined, {}, -1, {}, kUnlimited, &ball);
        qInfo("a ball of %.1f r0: %d and %d created", radius, int(a.size()), int(b.size()));
        QCOMPARE(b.size(), a.size());
        QCOMPARE(filtered.particles().p, confined.particles().p);
        if (radius >= 9.5) QVERIFY(b.size() > 20);
        if (radius == 0) QVERIFY(b.empty());
    }
}

// A local rule (what Stretch leaves running after its release) fills the
// openings within its reach of the segment from `from` to its particle,
// every `every` steps, and nothing elsewhere; it ends at `until`.
void TestCreation::localStretchFillsOnlyNearItsParticleAndEnds() {
    World w = scenes::hexSheet(400);
    for (Vec3& p : w.particles().p) p *= 2.1;   // every bond opened: the world's rule would fill all of them
    w.touch();
    Params prm = w.params();
    prm.alphaLJ = prm.alphaP = prm.alphaN = 0;   // nothing moves: only the rule acts
    w.setParams(prm);
    int around = 0;
    for (int i = 1; i < w.particles().size(); ++i)
        if (w.particles().p[i].norm() < w.particles().p[around].norm()) around = i;
    const ParticleId id = w.particles().id[around];
    const Vec3 from = w.particles().p[around] - Vec3(4, 0, 0);
    const double reach = 3;
    const int before = w.particles().size();
    w.setLocalStretch({.around = id, .from = from, .reach = reach, .rule = {}, .until = w.stepCount() + 8, .every = 4});
    for (int k = 0; k < 20; ++k) QVERIFY(w.step().ok);
    const ParticleSet& s = w.particles();
    const Vec3 to = s.p[s.indexOf(id)];
    int made = 0;
    for (int i = 0; i < s.size(); ++i) {
        if (s.id[i] <= ParticleId(before)) continue;
        ++made;
        const Vec3 ab = to - from;
        const double t = std::clamp((s.p[i] - from).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        QVERIFY2((s.p[i] - from - t * ab).norm() <= reach + 1e-9, "a particle made outside the rule's reach");
    }
    qInfo("local rule: %d made within %.0f r0 of its segment", made, reach);
    QVERIFY(made > 10);
    QVERIFY(w.localStretches().empty());   // ended at its step
    const int after = s.size();
    for (int k = 0; k < 8; ++k) QVERIFY(w.step().ok);
    QCOMPARE(w.particles().size(), after);
}

void TestCreation::crowdedParticlesAreRemoved() {
    World w = scenes::hexSheet(100);
    ParticleInit twin = w.particles().get(10);
    twin.p.x() += 0.1;
    const ParticleId younger = w.particles().add(twin);
    const ParticleId older = w.particles().id[10];
    QCOMPARE(removeCrowded(w), 1);
    QCOMPARE(w.particles().indexOf(younger), -1);
    QVERIFY(w.particles().indexOf(older) >= 0);
    QCOMPARE(removeCrowded(w), 0);
}

// A sheet laid at twice its spacing: every neighbour pair is an opening the
// stretching rule fills (about three children a particle in one pass). The
// step makes as many as the world holds and says it was capped; the next
// step may double it again, no more.
void TestCreation::aStepAtMostDoublesTheWorld() {
    Params wide;
    wide.r0 = 2;
    World w = scenes::hexSheet(300, wide);
    Params p = w.params();
    p.r0 = 1;
    p.stretchEvery = 1;
    p.stretchRule.dMin = 1.5;
    p.stretchRule.rEmpty = 0.5;
    QVERIFY(w.setParams(p).empty());
    World uncapped = w;
    const std::size_t wanted = stretch(uncapped, p.stretchRule).size();
    qInfo("one unbounded pass makes %zu from 300", wanted);
    QVERIFY(wanted > 2 * 300);
    const StepResult r = w.step();
    QCOMPARE(r.created, 300);
    QVERIFY(r.creationCapped);
    QCOMPARE(w.cappedSteps(), std::uint64_t(1));
    const StepResult next = w.step();
    QVERIFY(next.created <= 600);
    QCOMPARE(w.particles().size(), 600 + next.created);
}


// A local stretch with `latest` beyond `until` runs on while anything within
// its reach moves faster than its rest speed, and stops once it is still
// (looked at every 16 steps) or at `latest`.
void TestCreation::localStretchRunsOnWhileItsRegionMoves() {
    World w = scenes::hexSheet(100);
    Params prm = w.params();
    prm.alphaLJ = prm.alphaP = prm.alphaN = 0;   // no forces: a moving particle keeps its speed
    prm.dampingV = 0;
    w.setParams(prm);
    const int mover = 0;
    const ParticleId id = w.particles().id[mover];
    const Vec3 at = w.particles().p[mover];
    w.particles().v[mover] = Vec3(0, 0, 1e-3);   // slow: it stays within the reach
    w.touch();
    const std::uint64_t now = w.stepCount();
    w.setLocalStretch({.around = id, .from = at, .reach = 3, .rule = {}, .until = now + 8, .latest = now + 200, .restSpeed = 1e-4});
    for (int k = 0; k < 64; ++k) QVERIFY(w.step().ok);
    QCOMPARE(int(w.localStretches().size()), 1);   // past until, still moving
    w.particles().v[mover].setZero();
    for (int k = 0; k < 20; ++k) QVERIFY(w.step().ok);
    QVERIFY(w.localStretches().empty());   // at rest: ended at the next look
    // moving, it still ends at latest
    w.particles().v[mover] = Vec3(0, 0, 1e-3);
    const std::uint64_t later = w.stepCount();
    w.setLocalStretch({.around = id, .from = at, .reach = 3, .rule = {}, .until = later + 8, .latest = later + 40, .restSpeed = 1e-4});
    for (int k = 0; k < 39; ++k) QVERIFY(w.step().ok);
    QCOMPARE(int(w.localStretches().size()), 1);
    for (int k = 0; k < 2; ++k) QVERIFY(w.step().ok);
    QVERIFY(w.localStretches().empty());
}

// A tether pulls its particle back to its anchor as a spring; fading, its
// stiffness falls linearly to nothing and the tethers are then gone. A copy
// of the world keeps them.
void TestCreation::tethersHoldAndFade() {
    World w = scenes::hexSheet(100);
    Params prm = w.params();
    prm.alphaLJ = prm.alphaP = prm.alphaN = 0;   // only the tether acts
    w.setParams(prm);
    const ParticleId id = w.particles().id[5];
    const Vec3 anchor = w.particles().p[5];
    w.particles().p[5] += Vec3(0, 0, 0.05);
    w.tethers().push_back({id, anchor, 200});
    w.touch();
    // nothing else acts (no neighbours, so no damping either): it swings
    // through its anchor and never farther than it started
    double nearest = 1, farthest = 0;
    for (int k = 0; k < 200; ++k) {
        QVERIFY(w.step().ok);
        const double off = (w.particles().p[w.particles().indexOf(id)] - anchor).norm();
        nearest = std::min(nearest, off);
        farthest = std::max(farthest, off);
    }
    qInfo("tethered 0.05 r0 off its anchor: swings between %.1e and %.4f r0", nearest, farthest);
    QVERIFY(nearest < 0.005 && farthest < 0.0501);
    QCOMPARE(int(World(w).tethers().size()), 1);
    w.fadeTethers(100);
    QCOMPARE(w.tetherStrength(), 1.0);
    for (int k = 0; k < 50; ++k) QVERIFY(w.step().ok);
    QVERIFY(std::abs(w.tetherStrength() - 0.5) < 1e-12);
    for (int k = 0; k < 49; ++k) QVERIFY(w.step().ok);
    QVERIFY(std::abs(w.tetherStrength() - 0.01) < 1e-12);
    QCOMPARE(int(w.tethers().size()), 1);
    QVERIFY(w.step().ok);
    QVERIFY(w.tethers().empty());
    QCOMPARE(w.tetherStrength(), 1.0);   // no fade once they are gone
}

// A tool's ties kept at the release are the world's springs (replacing the
// spring a particle had, at the strength the ties have then), saved with
// the scene; a particle a tool then moves (translate, pull, the knife)
// takes its spring along, so the spring holds it where it was put.
void TestCreation::keptTethersAreSpringsThatToolsCarry() {
    World w = scenes::hexSheet(100);
    const ParticleId a = w.particles().id[5], b = w.particles().id[6], c = w.particles().id[50];
    w.springs().push_back({a, Vec3(9, 9, 9), 3});
    w.tethers().push_back({a, w.particles().p[5], 200});
    w.tethers().push_back({b, w.particles().p[6] + Vec3(0, 0, 1), 200});
    w.fadeTethers(100);
    for (int k = 0; k < 50; ++k) QVERIFY(w.step().ok);
    w.keepTethers();
    QVERIFY(w.tethers().empty());
    QCOMPARE(int(w.springs().size()), 2);
    QCOMPARE(w.springs()[0].id, a);   // replaced, not added
    QVERIFY((w.springs()[0].anchor - Vec3(9, 9, 9)).norm() > 1);
    QVERIFY(std::abs(w.springs()[0].stiffness - 100) < 1e-9);   // half faded
    QCOMPARE(w.springs()[1].id, b);
    const Vec3 anchorB = w.springs()[1].anchor;
    translate(w, {b, c}, Vec3(0.5, 0, 0));
    QVERIFY((w.springs()[1].anchor - anchorB - Vec3(0.5, 0, 0)).norm() < 1e-12);
    const Vec3 anchorA = w.springs()[0].anchor;
    std::vector<std::pair<ParticleId, Vec3>> moved;
    pull(w, a, Vec3(0, 0, 0.3), 2.5, &moved);
    const auto pulled = std::find_if(moved.begin(), moved.end(), [&](const auto& m) { return m.first == a; });
    QVERIFY(pulled != moved.end());
    QVERIFY((w.springs()[0].anchor - anchorA - pulled->second).norm() < 1e-12);
    QVERIFY(pulled->second.norm() > 0.29);
    // held everywhere where it is, the sheet cut across: every spring left
    // still holds its particle where the blade put it
    World held = scenes::hexSheet(400);
    ParticleSet& s = held.particles();
    for (int i = 0; i < s.size(); ++i) held.springs().push_back({s.id[i], s.p[i], 50});
    const std::vector<Vec3> before = s.p;
    const int cut = knifeCut(held, Vec3(0.4, -20, 0), Vec3(0.4, 20, 0), Vec3::UnitZ(), 1.3, 1, 0);
    QVERIFY(cut > 5);
    int carried = 0;
    for (const Spring& sp : held.springs()) {
        const int i = s.indexOf(sp.id);
        if (i < 0) continue;
        QVERIFY((sp.anchor - s.p[i]).norm() < 1e-12);
        carried += (sp.anchor - before[std::size_t(&sp - held.springs().data())]).norm() > 0.1;
    }
    qInfo("knife: %d pushed, %d of them left and held where they were pushed", cut, carried);
    QVERIFY(carried > 5);
}

// A knife stroke's later blades clear its earlier ones again: a particle
// that crept back into the first blade's band (as a slit's tip pulls its
// rims together while a stroke is drawn) is pushed out by the next blade.
// Cut at 40 degrees to the rows, no particle the knife pushed is left on
// fewer than two bonds (the tip of a sliver at the sheet's edge).
void TestCreation::knifeStrokeClearsItsEarlierBlades() {
    World w = scenes::hexSheet(400);
    const double half = 1.4;
    const Vec3 up = Vec3::UnitZ(), along = Vec3(-std::sin(0.7), std::cos(0.7), 0);
    KnifeStroke knife(half, 3, 1);
    const Vec3 a = -12 * along, b = Vec3::Zero(), c = 12 * along;
    QVERIFY(knife.cut(w, a, b, up) > 0);
    auto across = [&](const Vec3& p) { return std::abs((p - a).dot(along.cross(up))); };
    for (const Vec3& p : w.particles().p)
        if ((p - a).dot(along) >= 0 && (p - b).dot(along) <= 0) QVERIFY(across(p) >= half - 1e-9);
    // one creeps back onto the first blade's path
    const int back = 0;
    w.particles().p[back] = -5 * along;
    const ParticleId id = w.particles().id[back];
    knife.cut(w, b, c, up);
    const int k = w.particles().indexOf(id);
    QVERIFY2(k < 0 || across(w.particles().p[k]) >= half - 1e-9, "left in the first blade's band");
    for (const Vec3& p : w.particles().p) QVERIFY(across(p) >= half - 1e-9 || std::abs((p - a).dot(along)) > 24);
    // no hair: every heated (pushed) particle has two bonds
    std::vector<int> near;
    const SpatialIndex index(w.particles().p);
    for (int i = 0; i < w.particles().size(); ++i) {
        if (w.particles().heat[i] <= 0) continue;
        index.within(w.particles().p[i], 1.5, near);
        QVERIFY2(near.size() >= 3, "a pushed particle on fewer than two bonds");   // itself and two
    }
}

// A pull moves particles without rebuilding the neighbour list (a stroke
// pulls at every pointer event); the list must notice by itself when they
// pass its skin. Pulled 3.6 r0 in 20 steps, stepping between, the forces
// are those of a world whose list is built afresh.
void TestCreation::aPullKeepsTheNeighbourListHonest() {
    World w = scenes::hexSheet(400);
    const ParticleId held = w.particles().id[nearestTo(w, Vec3::Zero())];
    double worst = 0;
    for (int k = 0; k < 20; ++k) {
        pull(w, held, Vec3(0.15, 0, 0.1), 0.5, nullptr);   // alone: to particles that were out of reach
        World fresh = w;
        fresh.touch();
        ForceResult a, b;
        const ConfigView c{w.particles().p, w.particles().q, w.particles().flags};
        w.forcesAt(c, a);
        fresh.forcesAt(ConfigView{fresh.particles().p, fresh.particles().q, fresh.particles().flags}, b);
        for (int i = 0; i < w.particles().size(); ++i)
            worst = std::max({worst, (a.f[i] - b.f[i]).norm(), (a.t[i] - b.t[i]).norm()});
        QVERIFY(std::abs(a.energy - b.energy) <= 1e-9 * std::max(1.0, std::abs(b.energy)));
        w.step();
    }
    qInfo("pulled 3.6 r0: largest force or torque difference from a fresh list %.3g", worst);
    QVERIFY(worst < 1e-9);
    const int i = w.particles().indexOf(held);
    QVERIFY(w.particles().p[i].x() > 1.5);   // the pull did move it, far past the skin
}

QTEST_GUILESS_MAIN(TestCreation)
#include "test_creation.moc"
