// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Helpers shared by the model tests: random configurations, finite
// differences of the energy, plane fits.

#include "model/force_field.h"
#include "model/integrators.h"
#include "model/world.h"

#include <Eigen/Eigenvalues>
#include <random>

namespace surfel::test {

using namespace surfel::model;

inline Quat randomRotation(std::mt19937_64& rng) {
    std::normal_distribution<double> g;
    Quat q(g(rng), g(rng), g(rng), g(rng));
    return q.normalized();
}

/// 2..8 particles in a ball of radius 1.6 r0, pairwise at least 0.75 r0
/// apart, random frames (the note's verification setup).
inline ParticleSet randomCluster(std::mt19937_64& rng, double r0, double unorientedShare = 0, double hotShare = 0) {
    std::uniform_int_distribution<int> count(2, 8);
    std::uniform_real_distribution<double> u(-1, 1), unit(0, 1);
    const int n = count(rng);
    ParticleSet s;
    for (int tries = 0; s.size() < n && tries < 10000; ++tries) {
        Vec3 p(u(rng), u(rng), u(rng));
        if (p.norm() > 1) continue;
        p *= 1.6 * r0;
        bool ok = true;
        for (const Vec3& o : s.p) ok = ok && (o - p).norm() >= 0.75 * r0;
        if (!ok) continue;
        ParticleInit init;
        init.p = p;
        init.q = randomRotation(rng);
        if (unit(rng) < unorientedShare) init.flags = ParticleFlag::Unoriented;
        if (unit(rng) < hotShare) init.heat = 0.9 + 0.7 * unit(rng);   // across the melting range
        s.add(init);
    }
    return s;
}

inline double energyOf(const ForceField& ff, const ParticleSet& s) {
    ForceResult r;
    ff.evaluateBruteForce({s.p, s.q, s.flags, &s.heat}, r);
    return r.energy;
}

/// Central differences of the energy, Richardson-extrapolated from h and
/// h/2: forces -dE/dp and torques -dE/dw (rotations q <- exp(w) q).
inline void finiteDifferences(const ForceField& ff, ParticleSet s, double h, std::vector<Vec3>& f,
                              std::vector<Vec3>& t) {
    const int n = s.size();
    f.assign(n, Vec3::Zero());
    t.assign(n, Vec3::Zero());
    auto central = [&](auto&& apply, auto&& undo, double step) {
        apply(step);
        const double ep = energyOf(ff, s);
        undo();
        apply(-step);
        const double em = energyOf(ff, s);
        undo();
        return (ep - em) / (2 * step);
    };
    for (int i = 0; i < n; ++i)
        for (int d = 0; d < 3; ++d) {
            const Vec3 p0 = s.p[i];
            const Quat q0 = s.q[i];
            auto movePos = [&](double x) { s.p[i][d] += x; };
            auto restorePos = [&] { s.p[i] = p0; };
            auto turn = [&](double x) { s.q[i] = rotateBy(q0, x * Vec3::Unit(d)); };
            auto restoreRot = [&] { s.q[i] = q0; };
            const double gp = (4 * central(movePos, restorePos, h / 2) - central(movePos, restorePos, h)) / 3;
            const double gw = (4 * central(turn, restoreRot, h / 2) - central(turn, restoreRot, h)) / 3;
            f[i][d] = -gp;
            t[i][d] = -gw;
        }
}

/// max_i |a_i - b_i| / max_i |b_i| (normwise relative error).
inline double normwiseError(const std::vector<Vec3>& a, const std::vector<Vec3>& b, double floor = 1e-12) {
    double num = 0, den = floor;
    for (std::size_t i = 0; i < a.size(); ++i) {
        num = std::max(num, (a[i] - b[i]).norm());
        den = std::max(den, b[i].norm());
    }
    return num / den;
}

/// RMS distance of points to their least-squares plane.
inline double planeRms(const std::vector<Vec3>& p) {
    Vec3 c = Vec3::Zero();
    for (const Vec3& x : p) c += x;
    c /= double(p.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const Vec3& x : p) cov += (x - c) * (x - c).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    return std::sqrt(std::max(0.0, es.eigenvalues()[0]) / double(p.size()));
}

/// Mean distance to the nearest other particle (O(N^2); small scenes only).
inline double meanNearest(const std::vector<Vec3>& p) {
    double sum = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        double best = 1e300;
        for (std::size_t j = 0; j < p.size(); ++j)
            if (i != j) best = std::min(best, (p[i] - p[j]).norm());
        sum += best;
    }
    return sum / double(p.size());
}

}  // namespace surfel::test
