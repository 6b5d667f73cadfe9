// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// A divergence guard around World::step.
///
/// Past its stability limit an explicit integrator does not produce NaN
/// here: the displacement clamp (Params::maxStep) holds every step to a
/// tenth of r0, so a diverging run melts instead. Its energy climbs and the
/// clamp fires over and over, which a stable run never does once settled
/// (measured on a perturbed 400-particle sheet for all four integrators).
/// So a step in which a tenth of the particles hit the clamp while the
/// total energy has risen above that of the last checkpoint counts as
/// diverging, as does a rise of energy when nothing drives the world, and a
/// non-finite step. The guard then restores the checkpoint, halves the time step and
/// carries on; after a calm stretch it doubles the step back towards the
/// scene's own. Checkpoints are retaken after every outside edit, so a
/// rollback never undoes the user's work.

#include "stability.h"
#include "world.h"

namespace surfel::model {

struct GuardSettings {
    double energyRise = 0.01;      ///< relative rise of E above the checkpoint's that, with clamping, is divergence
    double clampFraction = 0.1;    ///< clamping: more than this fraction of the particles hit the displacement clamp
    double undrivenRise = 0.002;   ///< relative rise that is divergence by itself when nothing drives the world
    int checkpointEvery = 25;      ///< calm steps between checkpoints
    int staleSteps = 400;          ///< a checkpoint this old moves on even while the energy rises
    int calmStepsToGrow = 400;     ///< calm steps before the step doubles back
    int maxHalvings = 10;          ///< the step never goes below dt / 2^maxHalvings

    // Adaptive step (off: the scene's dt, lowered only on divergence).
    bool adaptive = false;         ///< the step follows the estimated stability limit (implicit: probes upwards)
    /// The limit is taken at omega_max / safety (explicit Euler's limit goes
    /// with 1/omega^2: 0.72 of it). omega_max grows by 11% as the test sheet
    /// settles, and Verlet holds 3.5% less than symplectic Euler: at 0.9
    /// Verlet rolled back twice and explicit Euler never settled.
    double safety = 0.85;
    double maxScale = 1000;        ///< at most this many times the scene's dt (the implicit method has no linear limit)
    int probeEvery = 1;            ///< adaptive, implicit: calm steps at one step size before doubling it
    double implicitStart = 80;     ///< adaptive, implicit: the first step, as omega_max dt (times safety); see adapt()
    int estimateEvery = 0;         ///< steps between stability estimates for display (0: never; adaptive estimates after edits)
    int estimateIterations = 12;   ///< power iterations per estimate

    /// Safe by default: without the adaptive step, the step taken never
    /// exceeds the estimated stability limit (times safety); the scene's dt is
    /// kept where it is inside. Estimated at the first step, after edits and
    /// every capEvery steps (12 force evaluations each: 2.4% at 500).
    bool capAtLimit = true;
    int capEvery = 500;
    /// After an edit the limit is estimated again once the steps since the
    /// last estimate have done this many times an estimate's work, and no
    /// sooner than 10 steps after it. A step's work is the awake share of one
    /// evaluation of every pair, an estimate's estimateIterations + 1 whole
    /// evaluations. A stroke edits the world at every pointer event: estimated
    /// 10 steps after each, a 100,000-particle sheet edited every third step
    /// stepped 23 times a second against 89 unedited (40 with this budget); at
    /// 4 the estimates take at most a fifth of the work.
    double editEstimateWork = 4;
    /// ... and no later than this many steps after the last estimate, where
    /// few particles are awake and steps do little work.
    int editEstimateWithin = 250;
};

class GuardedStepper {
public:
    explicit GuardedStepper(GuardSettings s = {}) : m_set(s), m_growWait(s.calmStepsToGrow) {}

    /// One guarded step. At the smallest step a diverging run carries on
    /// with error set; ok is false only when World::step refused a
    /// non-finite state there (the world is as it was before the step).
    StepResult step(World& w);
    /// The world was changed from outside: the next step starts from a new checkpoint.
    void edited() {
        m_haveCheckpoint = false;
        m_editedSinceEstimate = true;   // an edit can change the stiffness: estimate again soon
    }

    int rollbacks() const { return m_rollbacks; }
    bool adaptive() const { return m_set.adaptive; }
    /// Turns the adaptive step on (from the next step) or off (back to the scene's dt).
    void setAdaptive(World& w, bool on);
    /// The most recent stability estimate (stepLimit infinite before the first).
    const StabilityEstimate& stability() const { return m_stability; }
    int estimates() const { return m_estimates; }
    /// Calm steps since the last clamp or rollback (a stability margin: 0 right after trouble).
    int calmSteps() const { return m_calm; }
    /// The latest step diverged at the smallest step the guard allows (or
    /// was refused as non-finite there): the run cannot go on safely.
    bool failed() const { return m_failed; }
    /// The share of the scene's dt the stability cap allows (1: not capped).
    double cap() const { return m_cap; }

private:
    void checkpoint(const World& w, double energy);
    void adapt(World& w);
    void applyCap(World& w);
    GuardSettings m_set;
    ParticleSet m_saved;
    bool m_haveCheckpoint = false;
    double m_savedEnergy = 0, m_savedKinetic = 0;
    double m_kinetic = 0;       ///< kinetic energy after the last accepted step
    bool m_kineticKnown = false;
    int m_sinceCheckpoint = 0, m_calm = 0, m_halvings = 0, m_rollbacks = 0;
    int m_growWait, m_sinceGrowth = 1 << 30;   ///< calm steps before growing back; steps since the last growth
    StabilityEstimate m_stability;
    int m_sinceEstimate = 1 << 30, m_estimates = 0;
    double m_workSinceEstimate = 0;   ///< steps' work since the last estimate, in evaluations of every pair
    bool m_editedSinceEstimate = false;
    bool m_probing = false;     ///< adaptive: the step grows at calm checkpoints
    double m_heldScale = 0;     ///< adaptive: the largest scale that reached a calm checkpoint
    int m_sinceProbe = 0;
    double m_cap = 1;           ///< capAtLimit: the largest dt scale the estimate allows
    bool m_failed = false;
};

}  // namespace surfel::model
