// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Point samplers of analytic surfaces for the fitting tests and benchmark:
/// an implicit function, the region kept, and the topology it should give.

#include "model/spatial_index.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

namespace surfel::testing {

using Vec3 = Eigen::Vector3d;

struct Shape {
    std::string name;
    std::function<double(const Vec3&)> f;           ///< zero on the surface, about a distance near it
    std::function<bool(const Vec3&)> keep;          ///< the part of the zero set sampled (open patches)
    Eigen::AlignedBox3d box;                        ///< holds the sampled part
    int genus = 0, boundaryLoops = 0;

    Vec3 gradient(const Vec3& p) const {
        const double h = 1e-6;
        Vec3 g;
        for (int a = 0; a < 3; ++a) {
            Vec3 e = Vec3::Zero();
            e[a] = h;
            g[a] = (f(p + e) - f(p - e)) / (2 * h);
        }
        return g;
    }
    /// First-order distance to the surface, exact to O(d^2).
    double distance(const Vec3& p) const {
        const Vec3 g = gradient(p);
        return std::abs(f(p)) / std::max(g.norm(), 1e-12);
    }
    double diagonal() const { return box.diagonal().norm(); }
};

inline double torusF(const Vec3& p, double R, double r) {
    const double q = std::hypot(p.x(), p.y()) - R;
    return std::hypot(q, p.z()) - r;
}

inline Shape sphereShape() {
    return {"sphere", [](const Vec3& p) { return p.norm() - 1; }, {}, {Vec3(-1, -1, -1), Vec3(1, 1, 1)}, 0, 0};
}
inline Shape ellipsoidShape() {
    const Vec3 a(1.5, 1.0, 0.7);
    return {"ellipsoid", [a](const Vec3& p) { return (p.cwiseQuotient(a).norm() - 1) * a.minCoeff(); }, {},
            {-a, a}, 0, 0};
}
inline Shape torusShape() {
    return {"torus", [](const Vec3& p) { return torusF(p, 1.0, 0.4); }, {}, {Vec3(-1.4, -1.4, -0.4), Vec3(1.4, 1.4, 0.4)}, 1, 0};
}
/// Two tori joined by a smooth union: genus 2.
inline Shape twoHoledShape() {
    const auto f = [](const Vec3& p) {
        const double a = torusF(p - Vec3(1.05, 0, 0), 1.0, 0.4), b = torusF(p + Vec3(1.05, 0, 0), 1.0, 0.4);
        const double k = 0.2, h = std::clamp(0.5 + 0.5 * (b - a) / k, 0.0, 1.0);   // polynomial smooth minimum
        return b + (a - b) * h - k * h * (1 - h);
    };
    return {"two-holed", f, {}, {Vec3(-2.5, -1.45, -0.45), Vec3(2.5, 1.45, 0.45)}, 2, 0};
}
inline Shape hemisphereShape() {
    return {"hemisphere", [](const Vec3& p) { return p.norm() - 1; }, [](const Vec3& p) { return p.z() >= 0; },
            {Vec3(-1, -1, 0), Vec3(1, 1, 1)}, 0, 1};
}
/// The saddle z = (x^2 - y^2) / 2 over [-1, 1]^2 with a round hole of the
/// given radius at its centre.
inline Shape saddleShape(double hole) {
    return {"saddle", [](const Vec3& p) { return p.z() - 0.5 * (p.x() * p.x() - p.y() * p.y()); },
            [hole](const Vec3& p) {
                return std::abs(p.x()) <= 1 && std::abs(p.y()) <= 1 && p.x() * p.x() + p.y() * p.y() >= hole * hole;
            },
            {Vec3(-1, -1, -0.5), Vec3(1, 1, 0.5)}, 0, hole > 0 ? 2 : 1};
}

struct SampleOptions {
    int count = 2000;
    bool uniform = true;     ///< false: density rises 4:1 along x
    double noise = 0;        ///< Gaussian, standard deviation as a fraction of the box diagonal
    unsigned seed = 1;
};

/// Points on the surface: random points projected by Newton steps.
inline std::vector<Vec3> project(const Shape& s, int count, std::mt19937& rng) {
    std::uniform_real_distribution<double> u01(0, 1);
    const Eigen::AlignedBox3d grown(s.box.min() - 0.2 * s.box.sizes(), s.box.max() + 0.2 * s.box.sizes());
    const double diag = s.diagonal();
    std::vector<Vec3> out;
    for (int tries = 0; int(out.size()) < count && tries < 50 * count; ++tries) {
        Vec3 p = grown.min() + grown.sizes().cwiseProduct(Vec3(u01(rng), u01(rng), u01(rng)));
        bool ok = false;
        for (int it = 0; it < 30 && !ok; ++it) {
            const Vec3 g = s.gradient(p);
            if (g.squaredNorm() < 1e-20) break;
            p -= s.f(p) * g / g.squaredNorm();
            ok = std::abs(s.f(p)) < 1e-10 * diag;
        }
        if (ok && s.box.exteriorDistance(p) < 1e-9 * diag && (!s.keep || s.keep(p))) out.push_back(p);
    }
    return out;
}

/// Keeps points unless a kept one lies within `radius`: blue noise.
inline std::vector<Vec3> thinned(const std::vector<Vec3>& p, double radius) {
    model::PointGrid grid(radius);
    std::vector<Vec3> out;
    for (const Vec3& x : p)
        if (!grid.anyWithin(x, radius)) {
            grid.add(x);
            out.push_back(x);
        }
    return out;
}

/// Random points on the shape: an even cover (projected points thinned to
/// blue noise about 4 times as dense as asked), from which `count` are drawn
/// at random, uniformly by area (white noise, with its clumps and gaps) or
/// with a density that rises 4:1 along x.
inline std::vector<Vec3> sample(const Shape& s, const SampleOptions& o) {
    std::mt19937 rng(o.seed);
    std::uniform_real_distribution<double> u01(0, 1);
    const std::vector<Vec3> raw = project(s, 25 * o.count, rng);
    double lo = 0, hi = s.diagonal();   // thinning radius giving about 4 count
    std::vector<Vec3> cover;
    for (int it = 0; it < 30; ++it) {
        const double mid = 0.5 * (lo + hi);
        cover = thinned(raw, mid);
        (int(cover.size()) > 4 * o.count ? lo : hi) = mid;
    }
    cover = thinned(raw, lo);
    std::shuffle(cover.begin(), cover.end(), rng);
    std::vector<Vec3> out;
    const double x0 = s.box.min().x(), wx = s.box.sizes().x();
    for (const Vec3& p : cover) {
        if (int(out.size()) >= o.count) break;
        if (!o.uniform && u01(rng) > (1 + 3 * (p.x() - x0) / wx) / 4) continue;
        out.push_back(p);
    }
    std::normal_distribution<double> gauss(0, o.noise * s.diagonal());
    if (o.noise > 0)
        for (Vec3& p : out) p += Vec3(gauss(rng), gauss(rng), gauss(rng));
    return out;
}

}  // namespace surfel::testing
