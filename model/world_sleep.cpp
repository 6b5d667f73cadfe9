// SPDX-License-Identifier: GPL-3.0-or-later
// World: sleeping (world.h). The rest of World is in world.cpp.
#include "world.h"

#include "parallel.h"

#include <algorithm>
#include <cmath>

namespace surfel::model {

// --- sleeping ------------------------------------------------------------------
//
// A particle falls asleep after sleepSteps steps slower than sleepSpeed
// with a net force and torque below sleepForce, provided its speed has not
// grown over any 16-step window of that stretch: near an unstable balance
// the motion grows from tiny to large, and a sleeper there would freeze the
// world on the balance point (tested on a compressed sheet that must
// buckle). A sleeper is held like a pinned particle and pairs of two
// sleepers are not evaluated. It wakes when a neighbour moves faster than
// wakeSpeed, when something outside the step moved it or changed its flags
// or heat, when a neighbour is removed or added, near an active solid, and
// when the parameters change.

bool World::wake(int i) {
    ParticleSet& s = m_particles;
    s.calm[i] = 0;
    if (!(s.flags[i] & ParticleFlag::Asleep)) return false;
    s.flags[i] &= ~(ParticleFlag::Asleep | ParticleFlag::Frozen);
    return true;
}

void World::wakeAll() {
    for (int i = 0; i < m_particles.size(); ++i) wake(i);
}

void World::noticeOutsideChanges(StepResult& res) {
    ParticleSet& s = m_particles;
    const int n = s.size();
    std::vector<Vec3> removed;
    removed.swap(m_removedAt);
    if (!m_params.sleeping) return;   // setParams woke every sleeper when it was turned off
    m_mover.assign(n, 0);
    constexpr std::uint8_t kKept = ParticleFlag::Fixed | ParticleFlag::Unoriented;
    const double hot = m_params.coldBelow;
    for (int i = 0; i < n; ++i) {
        const bool asleep = s.flags[i] & ParticleFlag::Asleep;
        const bool moved = s.p[i] != s.restP[i] || s.calmSpeed[i] < 0;
        const bool disturbed = asleep && (!s.v[i].isZero() || !s.omega[i].isZero() ||
                                          (s.flags[i] & kKept) != s.restFlags[i] || s.heat[i] >= hot);
        if (moved) m_mover[i] = 1;
        if ((moved || disturbed) && wake(i)) ++res.woke;
    }
    // removed from outside: their neighbours lose a bond (few: scan; many: all)
    if (removed.size() > 32) {
        for (int i = 0; i < n; ++i) res.woke += wake(i);
    } else {
        const double r2 = m_params.listRadius() * m_params.listRadius();
        for (const Vec3& at : removed)
            for (int i = 0; i < n; ++i)
                if ((s.p[i] - at).squaredNorm() <= r2 && wake(i)) ++res.woke;
    }
}

// Particles within reach of an active solid that acts stay awake: a moving
// shaper or mover, an attractor, an eraser, a heater. A still shaper lets
// what rests on it sleep (it projects what it pushes, and a projected
// sleeper wakes as moved).
void World::wakeNearSolids(StepResult& res) {
    const double reach = m_params.listRadius();
    for (const Solid& so : m_solids) {
        const bool still = (so.role == SolidRole::Shaper || so.role == SolidRole::Mover) && !so.moved();
        if (!so.active || (still && so.heat <= 0)) continue;
        const double within = std::max({so.margin, so.reach, so.heatReach}) * m_params.r0 + reach;
        for (int i : particlesInside(m_particles, so, within)) res.woke += wake(i);
    }
}

// A sleeper beside a particle that moves (fast, or from outside, or that is
// new) wakes. The pairs are those of the neighbour list, owner and partner.
void World::wakeByMotion(StepResult& res) {
    ParticleSet& s = m_particles;
    const NeighbourList& list = m_field.list();
    if (!list.valid() || list.order().size() != std::size_t(s.size())) return;
    const double fast2 = std::pow(m_params.wakeSpeed * m_params.units().speed(), 2);
    auto moving = [&](int i) { return m_mover[i] || s.v[i].squaredNorm() > fast2; };
    const auto& order = list.order();
    const auto& offset = list.offset();
    const auto& partner = list.partner();
    const auto& begin = list.blockBegin();
    const int blocks = list.blockCount();
    // only blocks with an awake particle can hold a pair that wakes (pairs
    // reach from a block into the next one only)
    std::vector<std::uint8_t> awake(blocks + 1, 0);
    for (int b = 0; b < blocks; ++b)
        for (int k = begin[b]; k < begin[b + 1] && !awake[b]; ++k) awake[b] = !(s.flags[order[k]] & ParticleFlag::Asleep);
    std::vector<int> woken;
    for (int b = 0; b < blocks; ++b) {
        if (!awake[b] && !awake[b + 1]) continue;
        for (int k = begin[b]; k < begin[b + 1]; ++k) {
            const int i = order[k];
            const bool iAsleep = s.flags[i] & ParticleFlag::Asleep;
            const bool iMoving = !iAsleep && moving(i);
            for (int e = offset[k]; e < offset[k + 1]; ++e) {
                const int j = partner[e];
                const bool jAsleep = s.flags[j] & ParticleFlag::Asleep;
                if (iAsleep == jAsleep) continue;
                if (iAsleep && moving(j)) woken.push_back(i);
                else if (jAsleep && iMoving) woken.push_back(j);
            }
        }
    }
    for (int i : woken) res.woke += wake(i);
}

void World::updateSleep(StepResult& res) {
    if (!m_params.sleeping) return;
    ParticleSet& s = m_particles;
    const int n = s.size();
    {
        const Params& p = m_params;
        const SceneUnits u = p.units();
        const double slow = p.sleepSpeed * u.speed(), still = p.sleepForce * u.energy / u.length;
        // A tool's tethers keep their particles awake: they fade, and a
        // particle asleep on one would stay where the tool left it. A spring
        // of the world does not: its anchor moves only with its particle (a
        // tool that moves one carries the other), which wakes it, so balanced
        // on its spring a particle may sleep. (Kept awake, a tent Stretch
        // left held by springs kept 211 of 412 particles of the default
        // scene stepping for as long as the editor was open.)
        std::vector<std::uint8_t> sprung(n, 0);
        for (const Spring& sp : m_tethers)
            if (const int i = s.indexOf(sp.id); i >= 0) sprung[i] = 1;
        const bool haveForces = m_start.f.size() == std::size_t(n);
        constexpr std::uint8_t kKept = ParticleFlag::Fixed | ParticleFlag::Unoriented;
        for (int i = 0; i < n; ++i) {
            if (s.flags[i] & ParticleFlag::Asleep) {
                ++res.asleep;
                continue;
            }
            const float speed = float(s.v[i].norm() + s.omega[i].norm() * p.r0);
            // a pinned particle sleeps whatever holds it: it cannot move anyway
            const bool balanced = (s.flags[i] & ParticleFlag::Fixed) ||
                                  (haveForces && m_start.f[i].norm() < still && m_start.t[i].norm() < still * u.length);
            const bool calm = balanced && speed < slow && s.heat[i] < p.coldBelow && !sprung[i] && !m_mover[i];
            if (!calm) {
                s.calm[i] = 0;
                s.calmSpeed[i] = speed;
                continue;
            }
            ++s.calm[i];
            if (s.calm[i] % 16 == 0) {
                // growing: maybe leaving a balance point (below 1e-6 of the
                // sleep speed the speed is round-off and only fluctuates)
                if (speed > s.calmSpeed[i] && speed > 1e-6 * slow) s.calm[i] = 0;
                s.calmSpeed[i] = speed;
            }
            if (s.calm[i] >= p.sleepSteps) {
                s.flags[i] |= ParticleFlag::Asleep;
                s.restFlags[i] = s.flags[i] & kKept;
                s.v[i].setZero();
                s.omega[i].setZero();
                ++res.fellAsleep;
                ++res.asleep;
            }
        }
    }
    for (int i = 0; i < n; ++i) {
        s.restP[i] = s.p[i];
        if (s.calmSpeed[i] < 0) s.calmSpeed[i] = 0;
    }
}

}  // namespace surfel::model
