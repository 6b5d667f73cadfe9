// SPDX-License-Identifier: GPL-3.0-or-later
#include "step_guard.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace surfel::model {

void GuardedStepper::checkpoint(const World& w, double energy) {
    m_saved = w.particles();
    m_savedEnergy = energy;
    m_savedKinetic = m_kinetic;
    m_haveCheckpoint = true;
    m_sinceCheckpoint = 0;
}

// Re-estimates the stability limit when due. In adaptive mode the step
// starts (and restarts after each edit) at the safe limit the estimate
// gives, then probes upwards by a quarter at each calm checkpoint: the
// linear limit is a bound for the worst mode, and the run may hold more.
// The first divergence returns to the last step that held and ends the
// probing until the next edit.
void GuardedStepper::adapt(World& w) {
    const double estimateWork = m_set.estimateIterations + 1.0;
    const bool editDue = m_editedSinceEstimate && m_sinceEstimate >= 10 &&
                         (m_workSinceEstimate >= m_set.editEstimateWork * estimateWork ||
                          m_sinceEstimate >= m_set.editEstimateWithin);
    const bool restart = m_sinceEstimate == (1 << 30) || editDue;
    const bool capping = m_set.capAtLimit && !m_set.adaptive;
    const bool periodic = (m_set.estimateEvery > 0 && m_sinceEstimate >= m_set.estimateEvery) ||
                          (capping && m_sinceEstimate >= m_set.capEvery);
    if (!(periodic || (restart && (m_set.adaptive || m_set.estimateEvery > 0 || capping)))) return;
    m_editedSinceEstimate = false;
    m_stability = estimateStability(w, m_set.estimateIterations);
    ++m_estimates;
    m_sinceEstimate = 0;
    m_workSinceEstimate = 0;
    if (capping) applyCap(w);
    if (!m_set.adaptive || !restart) return;
    const Params& pr = w.params();
    const double gamma = dampingRate(pr);
    const double safeLimit = stepLimit(pr.integrator, m_stability.omegaMax / m_set.safety, gamma);
    // No linear limit (implicit Euler): start where backward Euler is close
    // to a Newton step on the energy (omega dt = 80) and double after every
    // calm step until the energy rises. On bench_integrators' sheet that
    // settles in 430 force evaluations against 481 at the fastest fixed step;
    // a start at omega dt = 20 with doublings every 3 steps took 749. Where
    // the scene holds much less (the perturbed sphere: dt 0.115), each
    // doubling too many costs one rollback of about 25 evaluations.
    // The explicit methods stay at the estimate: probing past it was tried
    // and lost (a step just past the limit diverges slowly, after the probe
    // has passed; RK4 rolled back three times and took 1.5x the time of the
    // best fixed step).
    const bool implicit = !std::isfinite(safeLimit);
    const double start = implicit ? m_set.implicitStart * m_set.safety / std::max(m_stability.omegaMax, 1e-9) : safeLimit;
    w.setDtScale(std::min(m_set.maxScale, start / pr.dt));
    m_halvings = 0;
    m_probing = implicit;
    m_heldScale = 0;
    m_sinceProbe = 0;
}

// The scale the step runs at is the cap over 2^halvings: halvings after a
// divergence and the doublings back never pass the cap.
void GuardedStepper::applyCap(World& w) {
    const Params& pr = w.params();
    const double safe = stepLimit(pr.integrator, m_stability.omegaMax / m_set.safety, dampingRate(pr));
    m_cap = std::isfinite(safe) ? std::min(1.0, safe / pr.dt) : 1.0;
    w.setDtScale(m_cap / double(1 << m_halvings));
}

void GuardedStepper::setAdaptive(World& w, bool on) {
    if (on == m_set.adaptive) return;
    m_set.adaptive = on;
    m_probing = false;
    m_halvings = 0;
    m_cap = 1;
    w.setDtScale(1);
    m_sinceEstimate = 1 << 30;   // estimate at the next step (on: to adapt; off: to cap)
}

StepResult GuardedStepper::step(World& w) {
    m_failed = false;
    const int before = w.particles().size();
    adapt(w);
    ++m_sinceEstimate;
    if (!m_haveCheckpoint) checkpoint(w, std::numeric_limits<double>::infinity());   // energy known after the step
    StepResult r = w.step();
    const int n = w.particles().size();
    m_workSinceEstimate += n > 0 ? double(n - r.asleep) / n : 0.0;
    // the energy at the start of the step: its potential and the kinetic
    // energy the last step left (the kinetic energy after a step belongs to
    // the next configuration, and under a huge force it leads the potential)
    const double energy = r.potential + (m_kineticKnown ? m_kinetic : r.kinetic);
    if (r.ok && !std::isfinite(m_savedEnergy)) m_savedEnergy = energy;
    // sleepers' pairs leave the potential: a change of who sleeps is a new baseline
    const bool sameParticles = w.particles().size() == before && r.created == 0 && r.deleted == 0 &&
                               r.fellAsleep == 0 && r.woke == 0;
    const bool rising = energy > m_savedEnergy + m_set.energyRise * std::abs(m_savedEnergy) + 1e-9;
    // Undriven (no timeline playing, no outside edit since the checkpoint, no
    // melting), a damped world cannot gain energy: a marked rise is divergence even
    // before the clamp fires (explicit Euler creeps up like that).
    // Melting heat makes the potential itself change as it decays: driven too.
    const std::vector<double>& heat = w.particles().heat;
    const bool melting = std::any_of(heat.begin(), heat.end(), [&](double h) { return h >= w.params().meltFrom; });
    const bool undriven = !w.playing() && !melting && sameParticles && m_sinceCheckpoint < m_set.staleSteps;
    // While the adaptive step probes upwards (implicit Euler, which must
    // dissipate every step) any rise above the probe's checkpoint ends the probe:
    // a step just past the Newton limit fails slowly, at 30 CG iterations a step.
    const double allowed = m_probing ? 0.0 : m_set.undrivenRise;
    const bool climbing = energy > m_savedEnergy + allowed * std::abs(m_savedEnergy) + 1e-9;
    // A tool pushing a row of particles hard clamps a few; a diverging run
    // clamps a good part of the world within a few steps.
    const bool runaway = r.clamped > std::max(2, int(m_set.clampFraction * w.particles().size()));
    const bool diverging = !r.ok || (runaway && rising && sameParticles) || (undriven && climbing);
    if (diverging && m_halvings >= m_set.maxHalvings) {
        // at the smallest step: carry on (the clamp keeps the world finite), or
        // stop where World::step refused a non-finite state
        r.error = "the simulation diverges even at dt/" + std::to_string(1 << m_halvings) +
                  " (check for overlapping particles, extreme weights or forces)";
        m_failed = true;
        if (r.ok) {
            m_kinetic = r.kinetic;
            m_kineticKnown = true;
        }
        return r;
    }
    if (diverging) {
        w.particles() = m_saved;
        m_kinetic = m_savedKinetic;
        w.touch();
        ++m_rollbacks;
        m_calm = 0;
        r.ok = true;
        if (m_probing && m_heldScale > 0 && m_heldScale < w.dtScale()) {
            // the probe went too far: back to the step that held, and stay
            w.setDtScale(m_heldScale);
            m_probing = false;
            r.error = "diverging: rolled back to the last checkpoint and returned to the last step that held";
            return r;
        }
        m_probing = false;
        w.setDtScale(w.dtScale() / 2);
        ++m_halvings;
        if (m_sinceGrowth < m_growWait) m_growWait *= 2;   // the larger step failed again: wait longer next time
        m_calm = 0;
        r.ok = true;
        r.error = "diverging: rolled back to the last checkpoint and halved the time step";
        return r;
    }
    m_kinetic = r.kinetic;
    m_kineticKnown = true;
    if (r.clamped > 0) m_calm = 0;
    else ++m_calm;
    // A checkpoint moves on in calm steps whose energy has not risen: a
    // diverging explicit run creeps up in energy for a while before the
    // clamp fires, and its checkpoint must stay below the creep. Work done
    // by tools raises the energy too, so a checkpoint older than
    // staleSteps moves on anyway while calm; creation and deletion change
    // the energy by themselves, so they start afresh.
    ++m_sinceCheckpoint;
    const bool due = m_calm > 0 && m_sinceCheckpoint >= m_set.checkpointEvery && (!rising || m_sinceCheckpoint >= m_set.staleSteps);
    ++m_sinceProbe;
    const bool probe = m_probing && m_calm > 0 && !rising && m_sinceProbe >= m_set.probeEvery;
    // after a change of particles or sleepers this step's energy is of the old
    // set: the next step's energy becomes the checkpoint's
    if (!sameParticles) checkpoint(w, std::numeric_limits<double>::infinity());
    else if (due || probe) checkpoint(w, energy);
    if (probe) {
        m_heldScale = w.dtScale();
        w.setDtScale(std::min(m_set.maxScale, 2 * w.dtScale()));
        m_sinceProbe = 0;
    }
    ++m_sinceGrowth;
    if (m_halvings > 0 && m_calm >= m_growWait) {
        w.setDtScale(w.dtScale() * 2);
        --m_halvings;
        m_calm = 0;
        m_sinceGrowth = 0;
    }
    return r;
}

}  // namespace surfel::model
