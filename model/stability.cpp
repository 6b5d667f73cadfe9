// SPDX-License-Identifier: GPL-3.0-or-later
#include "stability.h"

#include <algorithm>
#include <cmath>

namespace surfel::model {

double stepLimit(IntegratorKind k, double omega, double gamma) {
    if (!(omega > 0)) return std::numeric_limits<double>::infinity();
    switch (k) {
    case IntegratorKind::ExplicitEuler: return gamma / (omega * omega);
    case IntegratorKind::SymplecticEuler:
    case IntegratorKind::VelocityVerlet: return 2 / omega;
    case IntegratorKind::RK4: return 2 * std::sqrt(2.0) / omega;
    case IntegratorKind::ImplicitEuler: break;
    }
    return std::numeric_limits<double>::infinity();
}

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;

double dot(const std::vector<Vec6>& a, const std::vector<Vec6>& b) {
    double sum = 0;
    for (std::size_t i = 0; i < a.size(); ++i) sum += a[i].dot(b[i]);
    return sum;
}

// Sleepers count as free: the limit belongs to the configuration, and they
// wake at the first disturbance.
bool free(const ParticleSet& s, int i) {
    const std::uint8_t f = s.flags[i];
    return !(f & ParticleFlag::Fixed) && (!(f & ParticleFlag::Frozen) || (f & ParticleFlag::Asleep));
}

}  // namespace

StabilityEstimate estimateStability(World& w, int iterations) {
    StabilityEstimate out;
    const ParticleSet& s = w.particles();
    const int n = s.size();
    if (n == 0) return out;
    // every pair, sleepers' too (a step skips pairs of two sleepers)
    std::vector<std::uint8_t> flags = s.flags;
    for (auto& fl : flags) fl &= ~ParticleFlag::Asleep;
    ForceResult f0, f;
    w.forcesAt(ConfigView{s.p, s.q, flags}, f0);
    out.evaluations = 1;
    // y lives in mass-normalised coordinates: displacement u = M^-1/2 y
    std::vector<Vec6> y(n, Vec6::Zero()), ay(n);
    std::vector<Vec6> scale(n);
    std::uint32_t seed = 12345;
    const SceneUnits units = w.params().units();
    for (int i = 0; i < n; ++i) {
        scale[i] << Vec3::Constant(1 / std::sqrt(s.mass[i])),
            Vec3::Constant(1 / std::sqrt(units.inertia() * s.inertia[i]));
        if (!free(s, i)) continue;
        for (int c = 0; c < 6; ++c) {
            seed = seed * 1664525u + 1013904223u;   // a fixed start: the same estimate every time
            y[i][c] = double(seed >> 8) / double(1u << 24) - 0.5;
        }
    }
    std::vector<Vec3> p(n);
    std::vector<Quat> q(n);
    const double probe = 1e-6 * w.params().r0;
    double lambda = 0;
    for (int it = 0; it < iterations; ++it) {
        const double norm = std::sqrt(dot(y, y));
        if (!(norm > 0)) break;
        // the largest displacement, a turn counted as the arc it sweeps at r0
        double uMax = 0;
        for (int i = 0; i < n; ++i) {
            y[i] /= norm;
            const Vec6 u = y[i].cwiseProduct(scale[i]);
            uMax = std::max({uMax, u.head<3>().cwiseAbs().maxCoeff(), units.length * u.tail<3>().cwiseAbs().maxCoeff()});
        }
        const double eps = probe / uMax;
        for (int i = 0; i < n; ++i) {
            const Vec6 u = eps * y[i].cwiseProduct(scale[i]);
            p[i] = s.p[i] + u.head<3>();
            q[i] = free(s, i) ? rotateBy(s.q[i], u.tail<3>()) : s.q[i];
        }
        w.forcesAt(ConfigView{p, q, flags}, f);
        ++out.evaluations;
        for (int i = 0; i < n; ++i) {
            if (!free(s, i)) {
                ay[i].setZero();
                continue;
            }
            Vec6 df;
            df << f.f[i] - f0.f[i], f.t[i] - f0.t[i];
            ay[i] = -df.cwiseProduct(scale[i]) / eps;   // M^-1/2 (-K) M^-1/2 y
        }
        lambda = dot(y, ay);   // Rayleigh quotient of the unit y
        y.swap(ay);
    }
    const Params& pr = w.params();
    out.omegaMax = std::sqrt(std::max(lambda, 0.0)) * units.time;   // per tau
    const double gamma = dampingRate(pr);
    out.stepLimit = stepLimit(pr.integrator, out.omegaMax, gamma);
    return out;
}

}  // namespace surfel::model
