// SPDX-License-Identifier: GPL-3.0-or-later
#include "params.h"

#include <cmath>

namespace surfel::model {

const char* toString(SpacingKind k) {
    return k == SpacingKind::Morse ? "morse" : "lennard_jones";
}

const char* toString(IntegratorKind k) {
    switch (k) {
    case IntegratorKind::ExplicitEuler: return "explicit_euler";
    case IntegratorKind::SymplecticEuler: return "symplectic_euler";
    case IntegratorKind::VelocityVerlet: return "velocity_verlet";
    case IntegratorKind::RK4: return "rk4";
    case IntegratorKind::ImplicitEuler: return "implicit_euler";
    }
    return "?";
}

bool parseSpacingKind(const std::string& s, SpacingKind& out) {
    for (auto k : {SpacingKind::LennardJones, SpacingKind::Morse})
        if (s == toString(k)) { out = k; return true; }
    return false;
}

bool parseIntegratorKind(const std::string& s, IntegratorKind& out) {
    for (auto k : kIntegrators)
        if (s == toString(k)) { out = k; return true; }
    return false;
}

std::vector<std::string> Params::problems() const {
    std::vector<std::string> out;
    auto need = [&](bool ok, const char* why) { if (!ok) out.emplace_back(why); };
    auto finite = [](double x) { return std::isfinite(x); };
    need(finite(r0) && r0 > 0, "r0 must be a positive number");
    need(finite(epsilon) && epsilon > 0, "epsilon must be positive");
    need(ljM > 0 && ljN > ljM && ljN <= 32, "LJ exponents need 0 < m < n <= 32");
    need(finite(morseAlpha) && morseAlpha > 0, "morse_alpha must be positive");
    need(finite(ljCap) && ljCap > 0 && ljCap < 1, "lj_cap must lie in (0, 1) r0");
    for (double w : {alphaLJ, alphaP, alphaN, alphaC})
        need(finite(w) && w >= 0, "potential weights must be finite and non-negative");
    need(finite(psiK) && psiK >= 0, "psi_k must be non-negative");
    need(finite(psiA) && psiA > 0, "psi_a must be positive");
    need(finite(psiB) && psiB > 0, "psi_b must be positive");
    need(!anisotropic || psiB < psiA, "anisotropic psi needs b < a");
    need(finite(cutoff) && cutoff > 1 && cutoff <= 6, "cutoff must lie in (1, 6] r0");
    need(finite(cutoffStart) && cutoffStart > 0 && cutoffStart <= cutoff,
         "cutoff_start must lie in (0, cutoff]");
    need(finite(orientCutoff) && orientCutoff >= 0, "orient_cutoff must be non-negative");
    need(finite(skin) && skin >= 0 && skin <= 2, "skin must lie in [0, 2] r0");
    need(finite(dt) && dt > 0, "dt must be positive");
    need(finite(dampingV) && dampingV >= 0, "damping_v must be non-negative");
    need(finite(dampingW) && dampingW >= 0, "damping_w must be non-negative");
    need(finite(mass) && mass > 0, "mass must be positive");
    need(finite(inertia) && inertia > 0, "inertia must be positive");
    need(gravity.allFinite(), "gravity must be finite");
    need(finite(maxStep) && maxStep > 0, "max_step must be positive");
    need(threads >= 0 && threads <= 256, "threads must lie in [0, 256]");
    // its Jacobian products difference the forces over a 1e-5 step: float rounding
    // (1e-7 of a pair force) swamps them, and it did not settle (bench_integrators)
    need(!(floatKernel && integrator == IntegratorKind::ImplicitEuler),
         "float_kernel does not work with implicit_euler (its Jacobian products difference the forces)");
    need(stretchEvery >= 0 && growEvery >= 0 && crowdEvery >= 0, "creation intervals must be >= 0 steps");
    need(finite(crowdFraction) && crowdFraction >= 0 && crowdFraction < 1, "crowd_fraction must lie in [0, 1)");
    // A child closer than half a spacing to another particle sits inside the
    // repulsive wall, and a rule that may place one there fills space without
    // limit (r_empty 0.001 made thousands of particles a step from 100).
    need(finite(stretchRule.dMin) && stretchRule.dMin > 0 && stretchRule.dMax >= stretchRule.dMin &&
             stretchRule.dMax <= cutoff + skin && finite(stretchRule.rEmpty) && stretchRule.rEmpty >= 0.5 &&
             stretchRule.rEmpty <= stretchRule.dMax,
         "the stretch rule needs 0 < d_min <= d_max <= cutoff + skin and 0.5 <= r_empty <= d_max (r0)");
    need(finite(stretchRule.minNormalCos) && std::abs(stretchRule.minNormalCos) <= 1 &&
             finite(stretchRule.maxChordCos) && std::abs(stretchRule.maxChordCos) <= 1,
         "the stretch rule's cosines (min_normal_cos, max_chord_cos) must lie in [-1, 1]");
    need(growRule.nMin >= 0 && growRule.nMax > growRule.nMin && growRule.nMax <= 64 && finite(growRule.thetaMin) &&
             growRule.thetaMax >= growRule.thetaMin && finite(growRule.immediate) && growRule.immediate > 0 &&
             growRule.immediate <= cutoff + skin && finite(growRule.rEmpty) && growRule.rEmpty >= 0.5,
         "the grow rule needs 0 <= n_min < n_max <= 64, theta_min <= theta_max, 0 < immediate <= cutoff + skin "
         "and r_empty >= 0.5 (r0)");
    need(finite(coldBelow) && coldBelow >= 0, "cold_below must be non-negative");
    need(finite(heatDecay) && heatDecay >= 0, "heat_decay must be non-negative");
    need(finite(meltFrom) && finite(meltFull) && meltFrom > 0 && meltFull > meltFrom,
         "melting needs 0 < melt_from < melt_full");
    need(finite(sleepSpeed) && sleepSpeed > 0 && finite(sleepForce) && sleepForce > 0,
         "sleep_speed and sleep_force must be positive");
    need(finite(wakeSpeed) && wakeSpeed >= sleepSpeed, "wake_speed must be at least sleep_speed");
    const SpacingRule& sr = spacingRule;
    need(finite(sr.minScale) && finite(sr.maxScale) && sr.minScale >= 0.05 && sr.maxScale >= sr.minScale &&
             sr.maxScale <= 20,
         "spacing scales need 0.05 <= min_scale <= max_scale <= 20");
    need(finite(sr.tolerance) && sr.tolerance > 0, "spacing tolerance must be positive");
    need(finite(sr.grading) && sr.grading > 0, "spacing grading must be positive");
    need(finite(sr.rate) && sr.rate > 0 && sr.rate <= 1, "spacing rate must lie in (0, 1]");
    need(sr.every >= 1, "spacing updates need every >= 1 step");
    need(finite(sr.crowd) && sr.crowd >= 0 && sr.crowd < 1, "spacing crowd must lie in [0, 1)");
    need(finite(sr.growGap) && sr.growGap > 0 && sr.growGap <= 360, "spacing grow_gap must lie in (0, 360] degrees");
    need(sleepSteps >= 16 && sleepSteps <= 60000, "sleep_steps must lie in 16..60000");
    return out;
}

}  // namespace surfel::model
