// SPDX-License-Identifier: GPL-3.0-or-later
// Sleeping: settled particles are skipped until something near them moves.
// A settled result must match the run without sleeping to a stated
// tolerance; edits, solids and removals must wake what they reach and only
// that; and a sheet slowly leaving an unstable balance (a compressed sheet
// that buckles) must not be frozen on it, the known failure of sleeping.
#include "model/scenes/generators.h"
#include "model/sculpt.h"
#include "model/stability.h"

#include <QtTest>
#include <cmath>
#include <map>

using namespace surfel::model;

namespace {

// a settled sheet with sleeping lies within 1.6e-3 r0 RMS of the run
// without, with the energy within 7e-8 of it: twice the measured 7.9e-4 and
// 3.3e-8 (7.4e-4 and 2.6e-8 on the 400-particle sheet of the quick builds)
constexpr double kRmsTolerance = 1.6e-3;
constexpr double kEnergyTolerance = 7e-8;

/// Set in the sanitizer jobs of CI, where a step costs about 20 times more:
/// the sheets of the tests that hold at any size are smaller there.
bool quick() { return qEnvironmentVariableIsSet("SURFEL_QUICK_TESTS"); }
int sheetSize(int n) { return quick() ? n * 4 / 9 : n; }

/// A perturbed hexagonal sheet; `pinnedRim`: the particles within 1.2 r0
/// of its edge are fixed (and flat), so a local edit stays local.
World perturbedSheet(bool sleeping, int count = 900, bool pinnedRim = false) {
    Params p;
    p.threads = 1;
    p.sleeping = sleeping;
    World w = scenes::perturbedSheet(count, p);
    if (!pinnedRim) return w;
    ParticleSet& ps = w.particles();
    Eigen::AlignedBox3d box;
    for (const Vec3& x : ps.p) box.extend(x);
    for (int i = 0; i < ps.size(); ++i) {
        const Vec3 x = ps.p[i];
        const double edge = std::min({x.x() - box.min().x(), box.max().x() - x.x(), x.y() - box.min().y(), box.max().y() - x.y()});
        if (edge >= 1.2) continue;
        ps.flags[i] |= ParticleFlag::Fixed;
        ps.p[i].z() = 0;
    }
    w.touch();
    return w;
}

/// Steps until every particle sleeps (sleeping) or for `steps`.
StepResult run(World& w, int steps) {
    StepResult r;
    for (int i = 0; i < steps; ++i) r = w.step();
    return r;
}

double rmsBetween(const World& a, const World& b) {
    std::map<ParticleId, Vec3> at;
    for (int i = 0; i < b.particles().size(); ++i) at[b.particles().id[i]] = b.particles().p[i];
    double sum = 0;
    for (int i = 0; i < a.particles().size(); ++i) sum += (a.particles().p[i] - at.at(a.particles().id[i])).squaredNorm();
    return std::sqrt(sum / a.particles().size());
}

int asleep(const World& w) {
    int n = 0;
    for (std::uint8_t f : w.particles().flags) n += (f & ParticleFlag::Asleep) != 0;
    return n;
}

/// Sleeping particles that are free to move (pinned ones always sleep).
int asleepFree(const World& w) {
    int n = 0;
    for (std::uint8_t f : w.particles().flags) n += (f & ParticleFlag::Asleep) && !(f & ParticleFlag::Fixed);
    return n;
}

/// Index of the particle nearest the sheet's centre.
int central(const World& w) {
    Vec3 c = Vec3::Zero();
    for (const Vec3& x : w.particles().p) c += x;
    c /= w.particles().size();
    int best = 0;
    for (int i = 1; i < w.particles().size(); ++i)
        if ((w.particles().p[i] - c).squaredNorm() < (w.particles().p[best] - c).squaredNorm()) best = i;
    return best;
}

}  // namespace

class TestSleep : public QObject {
    Q_OBJECT
private slots:
    void settledResultMatchesTheRunWithout();
    void anEditWakesItsNeighbourhoodOnly_data();
    void anEditWakesItsNeighbourhoodOnly();
    void aSolidWakesWhatItReaches();
    void removalAndParametersWake();
    void aSheetLeavingAnUnstableBalanceIsNotFrozen();
    void aTetheredParticleStaysAwake();
    void aSprungParticleSleepsAndWakesWhenMoved();
};

void TestSleep::settledResultMatchesTheRunWithout() {
    World awake = perturbedSheet(false, sheetSize(900)), sleepy = perturbedSheet(true, sheetSize(900));
    run(awake, 3000);
    int allAsleepAt = -1;
    for (int i = 0; i < 3000; ++i) {
        const StepResult r = sleepy.step();
        if (allAsleepAt < 0 && r.asleep == sleepy.particles().size()) allAsleepAt = i;
    }
    const double rms = rmsBetween(sleepy, awake);
    const double ea = awake.potentialEnergy(), es = sleepy.potentialEnergy();
    qInfo("all asleep after %d of 3000 steps; RMS %.2e r0 from the run without, energy %.9f vs %.9f", allAsleepAt, rms, es,
          ea);
    // no particle can sleep before it has been calm for sleepSteps steps
    QVERIFY(allAsleepAt >= sleepy.params().sleepSteps);
    QVERIFY2(rms < kRmsTolerance, qPrintable(QString("RMS %1").arg(rms)));
    QVERIFY2(std::abs(es - ea) < kEnergyTolerance * std::abs(ea),
             qPrintable(QString("energy %1 of |E|").arg(std::abs(es - ea) / std::abs(ea))));
    // once all sleep a step evaluates no pair: its potential is empty
    QCOMPARE(sleepy.step().potential, 0.0);
    // and the stability limit is the configuration's, asleep or not
    const double asleepLimit = estimateStability(sleepy, 20).stepLimit;
    sleepy.wakeAll();
    const double awakeLimit = estimateStability(sleepy, 20).stepLimit;
    QVERIFY(std::isfinite(asleepLimit));
    QCOMPARE(asleepLimit, awakeLimit);
}

void TestSleep::anEditWakesItsNeighbourhoodOnly_data() {
    QTest::addColumn<double>("wakeSpeed");
    QTest::addColumn<double>("tolerance");
    QTest::addColumn<double>("minWoken");
    QTest::addColumn<double>("maxWoken");
    // the default wakes the whole sheet: at 2e-4 r0 per time unit the lift is
    // felt at the rim (all 1,600 woken: that is the check); a coarser
    // threshold keeps the far side asleep for a few thousandths of r0 (631
    // woken, 39%: the bounds are half and 1.5x that). The RMS bounds are
    // twice the measured 2.3e-4 and 2.3e-3.
    QTest::newRow("default 2e-4") << 2e-4 << 4.5e-4 << 1.0 << 1.0;
    QTest::newRow("coarse 3e-3") << 3e-3 << 4.5e-3 << 0.2 << 0.6;
}

void TestSleep::anEditWakesItsNeighbourhoodOnly() {
    // a tool lifts one particle of a settled, sleeping 40x40 sheet pinned at
    // its rim: what the lift moves faster than the wake speed wakes, the
    // sheet settles again close to the same edit made without sleeping
    // 29 million particle-steps a row: too slow for the sanitizer builds (six
    // minutes under ASan); the ball and the removal exercise waking there
    if (quick()) QSKIP("Release builds only");
    QFETCH(double, wakeSpeed);
    QFETCH(double, tolerance);
    QFETCH(double, minWoken);
    QFETCH(double, maxWoken);
    World awake = perturbedSheet(false, 1600, true), sleepy = perturbedSheet(true, 1600, true);
    Params p = sleepy.params();
    p.wakeSpeed = wakeSpeed;
    QVERIFY(sleepy.setParams(p).empty());
    run(awake, 3000);
    run(sleepy, 3000);
    QCOMPARE(asleep(sleepy), sleepy.particles().size());
    const ParticleId lifted = sleepy.particles().id[central(sleepy)];
    for (World* w : {&awake, &sleepy}) {
        const int i = w->particles().indexOf(lifted);
        w->particles().p[i].z() += 0.2;
        w->particles().flags[i] |= ParticleFlag::Fixed;
        w->touch();
    }
    std::map<ParticleId, int> everWoke;
    for (int s = 0; s < 3000; ++s) {
        sleepy.step();
        const ParticleSet& ps = sleepy.particles();
        for (int i = 0; i < ps.size(); ++i)
            if (!(ps.flags[i] & ParticleFlag::Asleep)) everWoke[ps.id[i]] = 1;
    }
    run(awake, 3000);
    const double rms = rmsBetween(sleepy, awake);
    const int count = sleepy.particles().size();
    const double share = double(everWoke.size()) / count;
    qInfo("lifted one particle, wake speed %.0e: %zu of %d particles woke (%.3f); RMS %.2e r0 from the run without "
          "sleeping", wakeSpeed, everWoke.size(), count, share, rms);
    QVERIFY2(share >= minWoken && share <= maxWoken, qPrintable(QString("woken share %1").arg(share)));
    QVERIFY2(rms < tolerance, qPrintable(QString("RMS %1").arg(rms)));
}

void TestSleep::aSolidWakesWhatItReaches() {
    World w = perturbedSheet(true, 1600, true);
    run(w, 3000);
    QCOMPARE(asleep(w), w.particles().size());
    const Vec3 c = w.particles().p[central(w)];
    Solid ball;
    ball.shape = SolidShape::Sphere;
    ball.role = SolidRole::Shaper;
    ball.size = Vec3::Constant(2);
    ball.position = c + Vec3(0, 0, -2.5);
    const std::uint32_t id = w.addSolid(ball);
    const ParticleId top = w.particles().id[central(w)];
    for (int s = 0; s < 200; ++s) {
        w.placeSolid(id, c + Vec3(0, 0, -2.5 + 0.005 * s), Quat::Identity());
        w.step();
    }
    const int i = w.particles().indexOf(top);
    // what the moving ball reaches (within the neighbour list's radius of
    // its surface) is awake
    const Solid& placed = *w.solid(id);
    int asleepInReach = 0;
    for (int k = 0; k < w.particles().size(); ++k)
        asleepInReach += w.particles().has(k, ParticleFlag::Asleep) && !w.particles().has(k, ParticleFlag::Fixed) &&
                         placed.signedDistance(w.particles().p[k]) <= w.params().listRadius();
    qInfo("a ball rose 1 r0 under the sleeping sheet: the particle above it is at %.3f, %d free particles asleep, "
          "%d of them within reach of the ball", w.particles().p[i].z() - c.z(), asleepFree(w), asleepInReach);
    QCOMPARE(asleepInReach, 0);
    // pushed up with the ball, which rose 1 r0, not frozen (measured 0.995)
    QVERIFY(w.particles().p[i].z() - c.z() > 0.5);
    // the far side slept on: measured 119 free particles, at least half that
    QVERIFY(asleepFree(w) > 60);
}

void TestSleep::removalAndParametersWake() {
    World w = perturbedSheet(true, sheetSize(900));
    run(w, 3000);
    QCOMPARE(asleep(w), w.particles().size());
    // a removal wakes the particles within the neighbour list's radius of
    // the hole, which lost a bond to it; those that then move wake their own
    // list partners in the same step, so after one step the awake lie within
    // twice that radius, and the rest of the sheet sleeps on
    const Vec3 hole = w.particles().p[central(w)];
    const double reach = w.params().listRadius();
    w.remove(w.particles().id[central(w)]);
    const StepResult r = w.step();
    int nearAsleep = 0, farAwake = 0, withinReach = 0;
    for (int i = 0; i < w.particles().size(); ++i) {
        const double d = (w.particles().p[i] - hole).norm();
        const bool awake = !w.particles().has(i, ParticleFlag::Asleep);
        withinReach += d <= reach;
        nearAsleep += d <= reach && !awake;
        farAwake += d > 2 * reach && awake;
    }
    qInfo("removal woke %d of %d particles; %d lie within %.1f r0 of the hole, %d of them asleep, %d awake beyond %.1f r0",
          r.woke, w.particles().size(), withinReach, reach, nearAsleep, farAwake, 2 * reach);
    QVERIFY(withinReach >= 6);   // at least the ring around the hole
    QCOMPARE(nearAsleep, 0);
    QCOMPARE(farAwake, 0);
    QVERIFY(r.woke >= withinReach);
    run(w, 3000);
    Params p = w.params();
    p.alphaP = 2;
    QVERIFY(w.setParams(p).empty());
    QCOMPARE(asleep(w), 0);
}

void TestSleep::aSheetLeavingAnUnstableBalanceIsNotFrozen() {
    // A sheet pinned at its rim and squeezed 2% in its plane is an unstable
    // balance when flat: from 1e-7 of noise it buckles, slowly, its motion
    // below the sleep speed for the first few hundred steps. Without the
    // growth check the whole sheet fell asleep at step 64 and stayed flat
    // (height 1.5e-5 r0 after 8,000 steps; measured while writing this).
    double heights[2];
    for (bool sleeping : {false, true}) {
        Params p;
        p.threads = 1;
        p.sleeping = sleeping;
        World w = scenes::hexSheet(400, p);
        ParticleSet& s = w.particles();
        Vec3 c = Vec3::Zero();
        for (const Vec3& x : s.p) c += x;
        c /= s.size();
        double rim = 0;
        for (const Vec3& x : s.p) rim = std::max(rim, (x - c).head<2>().norm());
        std::uint32_t seed = 3;
        for (int i = 0; i < s.size(); ++i) {
            Vec3& x = s.p[i];
            x.head<2>() = c.head<2>() + 0.98 * (x - c).head<2>();
            seed = seed * 1103515245u + 12345u;
            x.z() += 1e-7 * (double((seed >> 16) % 1000) / 1000 - 0.5);
            if ((x - c).head<2>().norm() > 0.98 * rim - 1.2) s.flags[i] |= ParticleFlag::Fixed;
        }
        w.touch();
        run(w, 5000);
        double h = 0;
        for (const Vec3& x : w.particles().p) h = std::max(h, std::abs(x.z() - c.z()));
        heights[sleeping] = h;
    }
    qInfo("buckled height after 5,000 steps: %.3f r0 without sleeping, %.3f with", heights[0], heights[1]);
    QVERIFY(heights[0] > 0.15);
    QVERIFY(std::abs(heights[1] - heights[0]) < 0.1 * heights[0]);
}

// A tool's tether fades: a particle asleep on one would stay where the tool
// left it, so it keeps its particle awake while the rest of a settled sheet
// sleeps.
void TestSleep::aTetheredParticleStaysAwake() {
    World w = perturbedSheet(true, sheetSize(100));
    const ParticleId id = w.particles().id[0];
    w.tethers().push_back({id, w.particles().p[0], 200});
    w.touch();
    run(w, 3000);
    const int i = w.particles().indexOf(id);
    qInfo("%d of %d asleep; the tethered one %s", asleep(w), w.particles().size(),
          w.particles().has(i, ParticleFlag::Asleep) ? "asleep" : "awake");
    QVERIFY(asleep(w) > w.particles().size() / 2);
    QVERIFY(!w.particles().has(i, ParticleFlag::Asleep));
}

// A spring of the world holds its particle where its anchor is: balanced
// there, the particle sleeps with the rest; moved by a tool (which carries
// the anchor along) it wakes, and the spring holds it where it was put.
void TestSleep::aSprungParticleSleepsAndWakesWhenMoved() {
    World w = perturbedSheet(true, sheetSize(100));
    run(w, 3000);
    const int k = w.particles().size() / 2;
    const ParticleId id = w.particles().id[k];
    w.springs().push_back({id, w.particles().p[k], 200});
    run(w, 3000);
    int i = w.particles().indexOf(id);
    qInfo("%d of %d asleep; the sprung one %s", asleep(w), w.particles().size(),
          w.particles().has(i, ParticleFlag::Asleep) ? "asleep" : "awake");
    QVERIFY(w.particles().has(i, ParticleFlag::Asleep));
    const Vec3 to = w.particles().p[i] + Vec3(0, 0, 0.3);
    translate(w, {id}, Vec3(0, 0, 0.3));
    QVERIFY(w.step().ok);
    i = w.particles().indexOf(id);
    QVERIFY(!w.particles().has(i, ParticleFlag::Asleep));
    run(w, 3000);
    i = w.particles().indexOf(id);
    const double off = (w.particles().p[i] - to).norm();
    qInfo("moved 0.3 r0 out of the sheet: 3,000 steps on %.3f r0 from where it was put", off);
    QVERIFY(off < 0.1);
}

QTEST_GUILESS_MAIN(TestSleep)
#include "test_sleep.moc"
