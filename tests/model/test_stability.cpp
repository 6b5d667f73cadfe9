// SPDX-License-Identifier: GPL-3.0-or-later
// Stability exactly where the methods fail. For each integrator the largest
// time step at which a perturbed sheet still settles (to its analytic
// equilibrium, the flat hexagonal lattice) is found by bisection; just below it the scene settles, above it the run diverges
// (with the displacement clamp it melts rather than giving NaN), and the
// divergence guard catches that, rolls back, halves the step and settles to
// the same equilibrium; with its stability cap (the default) it never gets
// there: the step is held inside the estimated limit from the first step.
// Then the hard cases: coincident particles, a tool pulling with a huge
// force, extreme weights.
#include "test_util.h"

#include "model/scenes/generators.h"
#include "model/sculpt.h"
#include "model/stability.h"
#include "model/step_guard.h"

#include <QtTest>
#include <cmath>

using namespace surfel::model;
using namespace surfel::test;

namespace {

const char* name(IntegratorKind k) { return toString(k); }

World perturbedSheet(IntegratorKind k, double dt) {
    Params p;
    p.integrator = k;
    p.dt = dt;
    p.threads = 1;
    return scenes::perturbedSheet(400, p);
}

using SceneMaker = World (*)(IntegratorKind, double);

struct Outcome {
    bool settled = false;
    bool finite = true;
    double potential = 0, kinetic = 0, maxForce = 0;
    int rollbacks = 0;
};

/// The guard without its stability cap: what catches a divergence that
/// happens anyway (a user's stiff edit between two estimates).
GuardSettings rollbackOnly() {
    GuardSettings g;
    g.capAtLimit = false;
    return g;
}

/// Runs 30 time units, at least 20 steps (of the world's own dt, or
/// guarded); settled: nearly at rest, nearly in balance, and no step
/// clamped in the second half.
Outcome run(World w, bool guarded, double time = 30, GuardSettings settings = rollbackOnly()) {
    time = std::max(time, 20 * w.params().dt);
    GuardedStepper guard(settings);
    Outcome o;
    const int steps = int(std::ceil(time / w.params().dt));
    int lateClamps = 0;
    StepResult r;
    double t = 0;
    for (int i = 0; t < time && i < 40 * steps; ++i) {
        r = guarded ? guard.step(w) : w.step();
        t += guarded ? w.effectiveDt() : w.params().dt;
        if (!r.ok) {
            o.finite = false;
            break;
        }
        if (t > time / 2 && r.clamped > 0) ++lateClamps;
    }
    for (const Vec3& x : w.particles().p) o.finite = o.finite && x.allFinite();
    o.potential = r.potential;
    o.kinetic = r.kinetic;
    o.maxForce = r.maxForce;
    o.rollbacks = guard.rollbacks();
    o.settled = o.finite && lateClamps == 0 && r.kinetic < 1e-3 * w.particles().size() * 1e-3 && r.maxForce < 1e-2;
    return o;
}

bool quick() { return qEnvironmentVariableIsSet("SURFEL_QUICK_TESTS"); }

/// The largest angle (degrees) between a particle's normal and the mean normal.
double normalSpread(const World& w) {
    const ParticleSet& s = w.particles();
    Vec3 mean = Vec3::Zero();
    for (int i = 0; i < s.size(); ++i) mean += s.normal(i);
    mean.normalize();
    double worst = 0;
    for (int i = 0; i < s.size(); ++i)
        worst = std::max(worst, std::acos(std::clamp(s.normal(i).dot(mean), -1.0, 1.0)) * 180 / std::numbers::pi);
    return worst;
}

/// The potential at the sheet's equilibrium, independently of the methods
/// under test: symplectic Euler at dt 0.05 (inside its limit of about 0.09)
/// run until the largest force is 1e-6, a hundred times closer to balance
/// than the runs compared with it. Those stop at a largest force of 1e-4
/// and lie 1.0e-5 to 1.5e-5 above it (measured): they must be within 3e-5.
constexpr double kPotentialTolerance = 3e-5;
double equilibriumPotential() {
    static const double potential = [] {
        World w = perturbedSheet(IntegratorKind::SymplecticEuler, 0.05);
        StepResult r;
        for (int steps = 0; steps < 20000 && !(steps > 0 && r.maxForce < 1e-6); ++steps) r = w.step();
        return r.maxForce < 1e-6 ? r.potential : std::nan("");
    }();
    return potential;
}

/// The largest dt at which the scene settles, to 3%, bisecting in log dt.
double stabilityLimit(SceneMaker make, IntegratorKind k) {
    double lo = k == IntegratorKind::ExplicitEuler ? 1e-4 : 1e-2, hi = k == IntegratorKind::ImplicitEuler ? 20.0 : 1.0;
    while (hi / lo > 1.03) {
        const double mid = std::sqrt(lo * hi);
        (run(make(k, mid), false).settled ? lo : hi) = mid;
    }
    return lo;
}

}  // namespace

class TestStability : public QObject {
    Q_OBJECT
private slots:
    void limitsAndTheGuard_data();
    void limitsAndTheGuard();
    void estimateOfASpringIsExact();
    void implicitEulerDissipatesFarPastTheExplicitLimits();
    void adaptiveStepFollowsTheLimit();
    void coincidentParticles();
    void hugeToolForce();
    void extremeWeights();
    void editsSurviveARollback();
    void aStrokesEditsAreEstimatedWithinABudget();
};

void TestStability::limitsAndTheGuard_data() {
    QTest::addColumn<int>("integrator");
    for (IntegratorKind k : kIntegrators) {
        // the sanitizer builds run ten times slower: one integrator there
        if (quick() && k != IntegratorKind::SymplecticEuler) continue;
        QTest::newRow(name(k)) << int(k);
    }
}

void TestStability::limitsAndTheGuard() {
    QFETCH(int, integrator);
    const IntegratorKind k = IntegratorKind(integrator);
    const SceneMaker make = perturbedSheet;
    const double limit = stabilityLimit(make, k);
    const Outcome below = run(make(k, 0.9 * limit), false), above = run(make(k, 1.5 * limit), false);
    const Outcome guarded = run(make(k, 2.5 * limit), true);
    const Outcome capped = run(make(k, 2.5 * limit), true, 30, GuardSettings());
    // the limit predicted from the fastest frequency of the settled sheet
    // (stiffer than the perturbed start: it is the state the run must hold)
    World settled = make(IntegratorKind::SymplecticEuler, 0.05);
    for (int i = 0; i < 600; ++i) settled.step();
    Params withK = settled.params();
    withK.integrator = k;
    settled.setParams(withK);
    const StabilityEstimate predicted = estimateStability(settled, 40);
    qInfo("%s: predicted limit %.4f (omega_max %.3f, %d evaluations), bisected %.4f", name(k), predicted.stepLimit,
          predicted.omegaMax, predicted.evaluations, limit);
    if (k == IntegratorKind::ImplicitEuler) QVERIFY(std::isinf(predicted.stepLimit));
    else QVERIFY(limit > 0.85 * predicted.stepLimit && limit < 1.15 * predicted.stepLimit);
    qInfo("%s on the sheet: settles up to dt = %.4f; at 2.5x the guarded run rolled back %d times, potential %.4f (%.4f at 0.9x) max force %.3g",
          name(k), limit, guarded.rollbacks, guarded.potential, below.potential, below.maxForce);
    QVERIFY(below.settled);
    QVERIFY(!above.settled);
    QVERIFY(above.finite);   // the clamp keeps a diverging run finite: it melts instead
    // guarded, far past the limit: caught, rolled back, carried on, and no NaN anywhere
    QVERIFY(guarded.finite);
    QVERIFY(guarded.rollbacks >= 1);
    // with the cap the step is inside the limit from the start: no rollback,
    // settled, the same equilibrium (explicit Euler too)
    // (implicit Euler has no linear limit: nothing to cap, its guard probes)
    if (k != IntegratorKind::ImplicitEuler) QCOMPARE(capped.rollbacks, 0);
    QVERIFY(capped.settled);
    QVERIFY(std::abs(capped.potential - below.potential) <= 1e-6 * std::abs(below.potential));
    if (k != IntegratorKind::ExplicitEuler) {
        // the same equilibrium as the stable run
        QVERIFY(guarded.settled);
        QVERIFY(std::abs(guarded.potential - below.potential) <= 1e-6 * std::abs(below.potential));
    } else {
        // explicit Euler creeps up in energy well before it runs away; it is caught,
        // and ends much nearer the equilibrium than unguarded
        QVERIFY(guarded.potential < above.potential);
    }
}

void TestStability::estimateOfASpringIsExact() {
    // one particle on a spring k = 400, mass 4: omega = 10 per unit of time
    // exactly, 20 per tau (tau = r0 sqrt(mass / epsilon) = 2), and each
    // method's limit is its formula at that frequency
    Params p;
    p.mass = 4;
    World w(p);
    ParticleInit init;
    init.mass = 4;
    const ParticleId id = w.add(init);
    w.springs().push_back({id, Vec3(0.3, 0, 0), 400});
    for (IntegratorKind k : kIntegrators) {
        Params withK = w.params();
        withK.integrator = k;
        QVERIFY(w.setParams(withK).empty());
        const StabilityEstimate e = estimateStability(w, 20);
        QVERIFY2(std::abs(e.omegaMax - 20) < 1e-5, qPrintable(QString::number(e.omegaMax, 'g', 12)));
        QCOMPARE(e.stepLimit, stepLimit(k, e.omegaMax, dampingRate(w.params())));
    }
    QCOMPARE(stepLimit(IntegratorKind::SymplecticEuler, 10, 0.5), 0.2);
    QCOMPARE(stepLimit(IntegratorKind::ExplicitEuler, 10, 0.5), 0.005);
    QVERIFY(std::isinf(stepLimit(IntegratorKind::ImplicitEuler, 10, 0.5)));
}

void TestStability::implicitEulerDissipatesFarPastTheExplicitLimits() {
    // at 10 and 50 times the symplectic limit the total energy never rises
    // and the sheet reaches the same equilibrium as the explicit methods
    for (double dt : {1.0, 5.0}) {
        World w = perturbedSheet(IntegratorKind::ImplicitEuler, dt);
        double last = w.totalEnergy(), worstRise = 0;
        StepResult r;
        int steps = 0;
        for (; steps < 200 && !(steps > 0 && r.maxForce < 1e-4); ++steps) {
            r = w.step();
            QVERIFY(r.ok);
            const double e = w.totalEnergy();
            worstRise = std::max(worstRise, e - last);
            last = e;
        }
        const double height = planeRms(w.particles().p), tilt = normalSpread(w);
        qInfo("implicit Euler, dt = %.1f: balanced to 1e-4 after %d steps, potential %.6f, worst energy rise %.2g; "
              "plane RMS %.2e r0, normals within %.2e deg", dt, steps, r.potential, worstRise, height, tilt);
        QVERIFY(worstRise <= 1e-9 * std::abs(last));
        QVERIFY(r.maxForce < 1e-4);
        // the analytic equilibrium is the flat lattice, all normals along the
        // plane's; stopped at a force of 1e-4 a gentle bow is left (measured
        // 2.0e-3 r0 and 0.047 degrees at most: twice that)
        QVERIFY2(height < 4.1e-3, qPrintable(QString("plane RMS %1").arg(height)));
        QVERIFY2(tilt < 0.094, qPrintable(QString("normals %1 deg apart").arg(tilt)));
        qInfo("  %.2e from the equilibrium potential %.6f", r.potential - equilibriumPotential(), equilibriumPotential());
        QVERIFY(std::abs(r.potential - equilibriumPotential()) < kPotentialTolerance);
    }
}

void TestStability::adaptiveStepFollowsTheLimit() {
    // from the default dt, the adaptive step goes to the estimated limit
    // (explicit methods: 0.85 of it, below the bisected one) or, implicit,
    // probes up to where the Newton step still holds; both settle to the
    // equilibrium in far fewer steps than the fixed default
    for (IntegratorKind k : {IntegratorKind::SymplecticEuler, IntegratorKind::ImplicitEuler}) {
        World w = perturbedSheet(k, 0.01);
        GuardSettings g;
        g.adaptive = true;
        GuardedStepper guard(g);
        StepResult r;
        int steps = 0;
        for (; steps < 3000 && !(steps > 0 && r.maxForce < 1e-4); ++steps) r = guard.step(w);
        // the fixed default: the same integrator at dt 0.01; in the sanitizer
        // builds symplectic Euler's, which takes the same 4,451 steps at one
        // force evaluation each, where implicit Euler's each solve by conjugate gradients
        World fixed = perturbedSheet(quick() ? IntegratorKind::SymplecticEuler : k, 0.01);
        int fixedSteps = 0;
        for (StepResult f; fixedSteps < 20000 && !(fixedSteps > 0 && f.maxForce < 1e-4); ++fixedSteps) f = fixed.step();
        qInfo("%s adaptive: dt %.4f (margin %.2f), %d steps (%d at dt 0.01), %d rollbacks, potential %.6f", name(k),
              w.effectiveDt(), guard.stability().margin(w.effectiveDt()), steps, fixedSteps, guard.rollbacks(), r.potential);
        QVERIFY(steps < fixedSteps / 4);
        QVERIFY(r.maxForce < 1e-4);
        qInfo("  %.2e from the equilibrium potential %.6f", r.potential - equilibriumPotential(), equilibriumPotential());
        QVERIFY(std::abs(r.potential - equilibriumPotential()) < kPotentialTolerance);
        // the explicit step sits below its limit; the implicit probe ends
        // with the one rollback that finds where the Newton step stops holding
        QVERIFY(guard.rollbacks() <= (k == IntegratorKind::ImplicitEuler ? 1 : 0));
        if (k == IntegratorKind::SymplecticEuler) {
            const double limit = estimateStability(w, 40).stepLimit;
            qInfo("  limit of the settled sheet %.4f: the step is %.3f of it", limit, w.effectiveDt() / limit);
            // near, and below, the limit: the guard steps at 0.85 of its own
            // estimate, which power iteration makes no lower than the true
            // limit (its omega_max grows towards the largest from below);
            // measured 0.952
            QVERIFY(w.effectiveDt() > 0.85 * limit && w.effectiveDt() < limit);
            QVERIFY(guard.stability().margin(w.effectiveDt()) > 1);
        } else {
            QVERIFY(w.effectiveDt() > 1);
        }
    }
}

void TestStability::coincidentParticles() {
    // two particles on the same spot: the capped Lennard-Jones wall pushes them
    // apart with a finite force, guarded steps stay finite and the sheet settles
    World w = perturbedSheet(IntegratorKind::SymplecticEuler, 0.01);
    ParticleInit twin = w.particles().get(200);
    w.add(twin);
    twin.p += Vec3(1e-12, 0, 0);
    w.add(twin);
    const Outcome o = run(w, true, 60);
    QVERIFY(o.finite);
    QVERIFY(o.kinetic < 1);
}

/// Steps a guarded world; returns the steps whose non-finite state was refused.
int stepGuarded(World& w, GuardedStepper& guard, int steps) {
    int failures = 0;
    for (int i = 0; i < steps; ++i) failures += !guard.step(w).ok;
    for (const Vec3& x : w.particles().p) failures += !x.allFinite();
    return failures;
}

void TestStability::hugeToolForce() {
    // a tool's spring a million times stiffer than the bonds pulls one
    // particle away (omega dt = 10). The cap sees it at the first step and
    // steps inside the limit; without the cap the guard halves the step as
    // often as it must. Nothing becomes non-finite either way.
    World w = perturbedSheet(IntegratorKind::SymplecticEuler, 0.01);
    w.springs().push_back({w.particles().id[200], w.particles().p[200] + Vec3(0, 0, 3), 1e6});
    w.touch();
    World uncapped = w;
    GuardedStepper guard, rollbacks(rollbackOnly());
    QCOMPARE(stepGuarded(w, guard, 2000), 0);
    qInfo("spring stiffness 1e6, capped: %d rollbacks, step scale %.4g (cap %.4g)", guard.rollbacks(), w.dtScale(),
          guard.cap());
    // omega = 1000 per tau: the limit 2 / omega at 0.85 of it is 0.17 of dt.
    // The energy test still rolls back (symplectic Euler's energy swings by
    // more than the 0.2% an undriven world may rise while the particle whips
    // round the anchor), so only the cap is asserted.
    QVERIFY(std::abs(guard.cap() - 0.17) < 0.01);
    stepGuarded(uncapped, rollbacks, 2000);
    for (const Vec3& x : uncapped.particles().p) QVERIFY(x.allFinite());
    qInfo("uncapped: %d rollbacks, step scale %.4g", rollbacks.rollbacks(), uncapped.dtScale());
    QVERIFY(rollbacks.rollbacks() >= 1);
}

void TestStability::extremeWeights() {
    // bending weights 1000 times the default: stiff beyond any explicit step;
    // the guard keeps the world finite and either settles it or says so
    Params p;
    p.alphaP = p.alphaN = 1000;
    p.threads = 1;
    World w = scenes::hexSheet(200, p);
    for (int i = 0; i < w.particles().size(); i += 7) w.particles().p[i].z() += 0.05;
    w.touch();
    World uncapped = w;
    GuardedStepper guard, rollbacks(rollbackOnly());
    QCOMPARE(stepGuarded(w, guard, 3000), 0);
    qInfo("weights x1000, capped: %d rollbacks, step scale %.4g, kinetic %.3g", guard.rollbacks(), w.dtScale(),
          w.kineticEnergy());
    QVERIFY(guard.cap() < 1);   // caught before the first step: the step was lowered
    QCOMPARE(stepGuarded(uncapped, rollbacks, 3000), 0);   // and never refused a non-finite state
    qInfo("uncapped: %d rollbacks, step scale %.4g", rollbacks.rollbacks(), uncapped.dtScale());
    QVERIFY(rollbacks.rollbacks() >= 1);
}

void TestStability::editsSurviveARollback() {
    // an edit made while the guard is recovering is never rolled back
    World w = perturbedSheet(IntegratorKind::SymplecticEuler, 0.3);   // far past the limit
    GuardedStepper guard(rollbackOnly());
    guard.step(w);
    ParticleInit added;
    added.p = Vec3(-5, -5, 0);
    const ParticleId id = w.add(added);
    guard.edited();
    const int before = guard.rollbacks();
    for (int i = 0; i < 2000; ++i) guard.step(w);
    QVERIFY(guard.rollbacks() > before);
    QVERIFY(w.particles().indexOf(id) >= 0);
}

void TestStability::aStrokesEditsAreEstimatedWithinABudget() {
    // A stroke edits the world before every step. The limit is estimated
    // again only when the steps since the last estimate have done 4 times an
    // estimate's work (13 evaluations): 10 steps after every edit, the
    // estimates cost more than the steps. A stiff spring the stroke adds is
    // still capped within that budget, and nothing turns non-finite.
    World w = perturbedSheet(IntegratorKind::SymplecticEuler, 0.01);
    GuardedStepper guard;
    QCOMPARE(stepGuarded(w, guard, 20), 0);
    const int before = guard.estimates();
    const ParticleId held = w.particles().id[200];
    for (int k = 0; k < 300; ++k) {
        pull(w, held, Vec3(0, 0, 0.002), 2.5, nullptr);
        guard.edited();
        QCOMPARE(stepGuarded(w, guard, 1), 0);
    }
    const int estimates = guard.estimates() - before;
    qInfo("300 edited steps: %d estimates (one each 10 steps would be 30)", estimates);
    QVERIFY(estimates >= 4 && estimates <= 300 / (4 * 13) + 1);
    QCOMPARE(guard.cap(), 1.0);

    w.springs().push_back({held, w.particles().p[w.particles().indexOf(held)] + Vec3(0, 0, 3), 1e6});
    int capped = -1;
    for (int k = 0; k < 200 && capped < 0; ++k) {
        pull(w, held, Vec3(0, 0, 0.002), 2.5, nullptr);
        guard.edited();
        QCOMPARE(stepGuarded(w, guard, 1), 0);
        if (guard.cap() < 0.2) capped = k;
    }
    qInfo("a spring of stiffness 1e6 added mid-stroke: capped at %.3f after %d steps", guard.cap(), capped);
    QVERIFY(capped >= 0 && capped <= 4 * 13 + 1);
    QVERIFY(std::abs(guard.cap() - 0.17) < 0.01);

    // Asleep, steps do little work, and the work budget alone would wait
    // thousands of steps: an edited world is still estimated every 250 steps
    // (the periodic cap's own estimate comes every 500).
    Params p;
    p.integrator = IntegratorKind::SymplecticEuler;
    p.dt = 0.01;
    p.threads = 1;
    p.sleeping = true;
    World calm = scenes::perturbedSheet(2000, p);
    GuardedStepper slow;
    int asleep = 0;
    for (int k = 0; k < 4000 && asleep < calm.particles().size(); ++k) asleep = slow.step(calm).asleep;
    QCOMPARE(asleep, calm.particles().size());
    const int settled = slow.estimates();
    for (int k = 0; k < 1000; ++k) {
        slow.edited();   // an edit that moves nothing: everything stays asleep
        QCOMPARE(stepGuarded(calm, slow, 1), 0);
    }
    qInfo("asleep and edited for 1000 steps: %d estimates", slow.estimates() - settled);
    QVERIFY(slow.estimates() - settled >= 4 && slow.estimates() - settled <= 5);
}

QTEST_GUILESS_MAIN(TestStability)
#include "test_stability.moc"
