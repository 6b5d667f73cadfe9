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

StepResult GuardedStepper::step(World& w) {
    const int before = w.particles().size();
    if (!m_haveCheckpoint) checkpoint(w, std::numeric_limits<double>::infinity());   // energy known after the step
    StepResult r = w.step();
    // the energy at the start of the step: its potential and the kinetic
    // energy the last step left (the kinetic energy after a step belongs to
    // the next configuration, and under a huge force it leads the potential)
    const double energy = r.potential + (m_kineticKnown ? m_kinetic : r.kinetic);
    if (r.ok && !std::isfinite(m_savedEnergy)) m_savedEnergy = energy;
    const bool sameParticles = w.particles().size() == before && r.created == 0 && r.deleted == 0;
    const bool rising = energy > m_savedEnergy + m_set.energyRise * std::abs(m_savedEnergy) + 1e-9;
    // Undriven (no timeline playing, no outside edit since the checkpoint, no
    // melting), a damped world cannot gain energy: a marked rise is divergence even
    // before the clamp fires (explicit Euler creeps up like that).
    // Melting heat makes the potential itself change as it decays: driven too.
    const std::vector<double>& heat = w.particles().heat;
    const bool melting = std::any_of(heat.begin(), heat.end(), [&](double h) { return h >= w.params().meltFrom; });
    const bool undriven = !w.playing() && !melting && sameParticles && m_sinceCheckpoint < m_set.staleSteps;
    const bool climbing = energy > m_savedEnergy + m_set.undrivenRise * std::abs(m_savedEnergy) + 1e-9;
    // A tool pushing a row of particles hard clamps a few; a diverging run
    // clamps a good part of the world within a few steps.
    const bool runaway = r.clamped > std::max(2, int(m_set.clampFraction * w.particles().size()));
    const bool diverging = !r.ok || (runaway && rising && sameParticles) || (undriven && climbing);
    if (diverging && m_halvings >= m_set.maxHalvings) {
        // at the smallest step: carry on (the clamp keeps the world finite), or
        // stop where World::step refused a non-finite state
        r.error = "the simulation diverges even at dt/" + std::to_string(1 << m_halvings) +
                  " (check for overlapping particles, extreme weights or forces)";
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
        w.setDtScale(w.dtScale() / 2);
        ++m_halvings;
        ++m_rollbacks;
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
    if (!sameParticles || due) checkpoint(w, energy);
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
