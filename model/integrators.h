// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Time integrators behind one interface (paper 4.1, note 4.1).
///
/// An integrator reads the current state and writes the next one into a
/// separate Motion, so the world can reject a diverged step without having
/// copied anything. Frames advance by the exponential map,
/// q <- exp(dt omega) (x) q with world-frame omega, renormalised; pinned
/// particles keep position and frame with zero velocity.

#include "force_field.h"
#include "params.h"
#include "particles.h"

#include <functional>
#include <memory>

namespace surfel::model {

/// Internal plus external forces at a configuration; out.energy is the
/// potential energy of that configuration.
using ForceSource = std::function<void(const ConfigView&, ForceResult&)>;

/// One step's settings, in absolute units (World::step converts the scene's).
struct StepSettings {
    double dt = 0.01;
    double dampingV = 0, dampingW = 0;
    double maxStep = 0.1;   ///< largest displacement per step (absolute)
    int threads = 1;        ///< threads for the per-particle loops
    /// Particle inertias are stated in units of this (mass r0^2), so that a
    /// scaled scene turns as the original does.
    double inertiaUnit = 1;
    /// A length that makes a rotation comparable with a displacement (r0):
    /// the implicit solve measures its residual with it, the same at any scale.
    double length = 1;
};

/// The time-dependent part of the state.
struct Motion {
    std::vector<Vec3> p, v, omega;
    std::vector<Quat> q;
    void resize(int n) {
        p.resize(n);
        v.resize(n);
        omega.resize(n);
        q.resize(n);
    }
};

class Integrator {
public:
    virtual ~Integrator() = default;
    /// Computes the state one step after `s` into `next`. `start` receives
    /// the forces at `s`. Returns the number of particles whose displacement
    /// was clamped to maxStep.
    virtual int advance(const ParticleSet& s, Motion& next, const ForceSource& forces,
                        const StepSettings& st, ForceResult& start) = 0;
    /// Drops cached forces (after edits, reordering or a rejected step).
    virtual void reset() {}
};

std::unique_ptr<Integrator> makeIntegrator(IntegratorKind kind);

/// q rotated by the world-frame rotation vector w: exp(w) (x) q, renormalised.
Quat rotateBy(const Quat& q, const Vec3& w);

}  // namespace surfel::model
