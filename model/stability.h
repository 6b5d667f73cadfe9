// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// How close a time step is to its integrator's stability limit.
///
/// Near a configuration the world is a set of damped oscillators whose
/// frequencies are the square roots of the eigenvalues of M^-1 (-K), K the
/// force Jacobian. An explicit integrator is stable while its step resolves
/// the fastest of them, so the limit follows from omega_max alone (linear
/// stability of each method on x'' + gamma x' + omega^2 x = 0). omega_max is
/// found by power iteration on the mass-normalised Jacobian, each product a
/// directional difference of the forces, so nothing is assembled and every
/// force the world applies counts.

#include "world.h"

#include <algorithm>
#include <limits>

namespace surfel::model {

/// In the scene's units: frequencies per tau, steps in tau (Params::units),
/// so a limit compares directly with Params::dt at any scale.
struct StabilityEstimate {
    double omegaMax = 0;   ///< fastest angular frequency of the free degrees of freedom
    double stepLimit = std::numeric_limits<double>::infinity();   ///< largest stable dt of the world's integrator
    int evaluations = 0;   ///< force evaluations spent
    /// dt limit / dt taken: above 1 stable, the larger the safer.
    double margin(double dt) const { return stepLimit / dt; }
};

/// Estimates omega_max at the world's current configuration with this many
/// power iterations (the estimate approaches omega_max from below: 20
/// iterations come within a few percent on sheets).
StabilityEstimate estimateStability(World& w, int iterations = 20);

/// Linear stability limit of an integrator for the frequency omega and the
/// damping rate gamma (= beta / m): explicit Euler h < gamma / omega^2,
/// symplectic Euler and velocity Verlet h < 2 / omega, RK4 h < 2.83 / omega,
/// backward Euler unbounded.
double stepLimit(IntegratorKind k, double omega, double gamma);

/// The damping rate that bounds explicit Euler, per tau: the smaller of the
/// linear and angular rates beta / m (the limit of a mode goes with its own
/// rate). The damping is stated per unit mass (Params::mass) and inertia.
inline double dampingRate(const Params& p) { return std::min(p.dampingV, p.dampingW / p.inertia); }

}  // namespace surfel::model
