// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Time integrators behind one interface (paper 4.1, note 4.1).
///
/// All advance positions, velocities, frames (by the exponential map,
/// q <- exp(dt omega) (x) q with world-frame omega, then renormalised) and
/// angular velocities; pinned particles keep their state and zero velocity.

#include "force_field.h"
#include "params.h"
#include "particles.h"

#include <functional>
#include <memory>

namespace surfel::model {

/// Internal plus external forces at a configuration; out.energy is the
/// potential energy of that configuration.
using ForceSource = std::function<void(const ConfigView&, ForceResult&)>;

struct StepSettings {
    double dt = 0.01;
    double dampingV = 0, dampingW = 0;
    double maxStep = 0.1;   ///< largest displacement per step (absolute)
};

class Integrator {
public:
    virtual ~Integrator() = default;
    /// Advances `s` by one step. `start` receives the forces at the state the
    /// step started from (for reporting). Returns the number of particles
    /// whose displacement was clamped to maxStep.
    virtual int advance(ParticleSet& s, const ForceSource& forces, const StepSettings& st,
                        ForceResult& start) = 0;
    /// Drops cached forces (after edits or reordering).
    virtual void reset() {}
};

std::unique_ptr<Integrator> makeIntegrator(IntegratorKind kind);

/// q rotated by the world-frame rotation vector w: exp(w) (x) q, renormalised.
Quat rotateBy(const Quat& q, const Vec3& w);

}  // namespace surfel::model
