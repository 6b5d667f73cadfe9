// SPDX-License-Identifier: GPL-3.0-or-later
#include "generators.h"

#include "../integrators.h"
#include "../pair_kernel.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <random>

namespace surfel::model::scenes {

namespace {

constexpr double kPi = std::numbers::pi;
const double kRowHeight = std::sqrt(3.0) / 2;   // hexagonal row spacing / r0

ParticleInit at(const Params& params, const Vec3& p, const Vec3& n) {
    ParticleInit init;
    init.p = p;
    init.q = frameFromNormal(n);
    init.mass = params.mass;
    init.inertia = params.inertia;
    return init;
}

}  // namespace

Params sphereParams() {
    Params p;
    // Co-circularity alone does not resist creases (mirror-symmetric normals
    // across a fold cost nothing), so a spherical hexagonal crystal facets at
    // its 12 five-fold defects; co-normality supplies the bending stiffness
    // that keeps it round. Measured on a 500-particle sphere (radius spread):
    // (alpha_N, alpha_C) = (0.1, 1) 4.9%, (2, 1) 2.9%, (3, 5) 2.2%, (5, 5) 1.3% on
    // some lattices but unstable on others: strong bending terms inflate the
    // shell past the LJ inflection and it tears.
    p.alphaP = 0;
    p.alphaN = 3;
    p.alphaC = 5;
    return p;
}

World hexSheet(int count, const Params& params) {
    World w(params);
    const double r0 = params.r0;
    // a square sheet (cols * r0 ~ rows * 0.866 r0) of exactly `count`
    // particles: an exact rows x cols split near square if there is one,
    // else full rows and a shorter last row
    count = std::max(1, count);
    const double ideal = std::sqrt(count * kRowHeight);
    int cols = std::max(1, int(std::lround(ideal)));
    for (int d = 0; d <= int(0.3 * ideal); ++d) {
        if (count % (cols + d) == 0) { cols += d; break; }
        if (cols - d > 0 && count % (cols - d) == 0) { cols -= d; break; }
    }
    const int rows = (count + cols - 1) / cols;
    const Vec3 centre(0.5 * (cols - 0.5) * r0, 0.5 * (rows - 1) * kRowHeight * r0, 0);
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols && r * cols + c < count; ++c) {
            const Vec3 p((c + 0.5 * (r & 1)) * r0, r * kRowHeight * r0, 0);
            w.particles().add(at(params, p - centre, Vec3::UnitZ()));
        }
    w.touch();
    return w;
}

World perturbedSheet(int count, const Params& params, double amplitude, std::uint32_t seed) {
    World w = hexSheet(count, params);
    for (Vec3& x : w.particles().p) {
        seed = seed * 1103515245u + 12345u;   // the same offsets on every platform
        x.z() += amplitude * (double((seed >> 16) % 1000) / 1000 - 0.5);
    }
    w.touch();
    return w;
}

double sphereRadius(int count, double spacing) {
    // area per particle of a hexagonal lattice: (sqrt 3 / 2) spacing^2
    return spacing * std::sqrt(count * kRowHeight / (4 * kPi));
}

double restSpacing(const Params& params) {
    // energy per particle of the infinite flat lattice at spacing a: half
    // the pairs of one particle with every lattice site within the cutoff
    Params flat = params;
    flat.alphaP = flat.alphaN = flat.alphaC = 0;
    const KernelConstants k = KernelConstants::from(flat);
    const Vec3 n = Vec3::UnitZ();
    auto energy = [&](double a) {
        double e = 0;
        const int reach = int(std::ceil(params.cutoff / kRowHeight)) + 1;
        PairResult r;
        for (int row = -reach; row <= reach; ++row)
            for (int col = -reach - 1; col <= reach + 1; ++col) {
                const Vec3 site((col + 0.5 * (row & 1)) * a * params.r0, row * kRowHeight * a * params.r0, 0);
                if ((row || col) && evaluatePair(k, site, n, n, true, r)) e += 0.5 * r.e;
            }
        return e;
    };
    // golden-section search: one minimum between the wall and the cutoff
    double lo = 0.85, hi = 1.15;
    const double g = (std::sqrt(5.0) - 1) / 2;
    double a = hi - g * (hi - lo), b = lo + g * (hi - lo), ea = energy(a), eb = energy(b);
    for (int it = 0; it < 60; ++it) {
        if (ea < eb) {
            hi = b, b = a, eb = ea;
            a = hi - g * (hi - lo), ea = energy(a);
        } else {
            lo = a, a = b, ea = eb;
            b = lo + g * (hi - lo), eb = energy(b);
        }
    }
    return 0.5 * (lo + hi) * params.r0;
}

namespace {

/// Evens out particles laid on a curved surface: steps under spacing forces
/// alone, putting each particle back on the surface (`project` moves a point
/// onto it and returns the normal there) with its frame along the normal and
/// only tangential velocity. A lattice wrapped onto a curved surface has
/// pairs as close as 0.8 r0 and gaps; this leaves it near its rest spacing,
/// so the scene starts near equilibrium instead of with forces of ~100.
void settleOnSurface(World& w, const Params& params, const std::function<Vec3(Vec3&)>& project) {
    Params spacingOnly = params;
    spacingOnly.alphaP = spacingOnly.alphaN = spacingOnly.alphaC = 0;
    spacingOnly.dampingV = 5;
    // inside the limit of the stiffest start: a pair at the 0.8 r0 wall has
    // omega of about 55 per tau (2 / omega = 0.036)
    spacingOnly.dt = 0.02;
    spacingOnly.crowdEvery = spacingOnly.stretchEvery = spacingOnly.growEvery = 0;
    spacingOnly.sleeping = spacingOnly.adaptiveSpacing = false;
    w.setParams(spacingOnly);
    ParticleSet& s = w.particles();
    const int count = s.size();
    // at least 200 steps (the spacing relaxes over about 10 tau), at most
    // 2e7 particle-steps (a few seconds at 100,000 particles)
    const int steps = std::clamp(int(2e7 / std::max(1, count)), 200, 400);
    for (int k = 0; k < steps && count > 1; ++k) {
        w.step();
        for (int i = 0; i < s.size(); ++i) {
            const Vec3 n = project(s.p[i]);
            s.q[i] = frameFromNormal(n);
            s.v[i] -= s.v[i].dot(n) * n;
            s.omega[i].setZero();
        }
        w.touch();
    }
    for (int i = 0; i < s.size(); ++i) {
        s.v[i].setZero();
        s.omega[i].setZero();
    }
    w.setParams(params);
}

}  // namespace

World sphere(int count, const Params& params) {
    // A Fibonacci lattice has the right mean density but pairs as close as
    // 0.8 r0; relax it under spacing forces while projecting onto the sphere,
    // so the scene starts near equilibrium instead of with forces of ~100.
    // (settleOnSurface evens it out further, to a mean nearest spacing of
    // 0.96 r0 against 0.91 here, but the triangulation of that lattice at
    // 20,000 particles has 43 four-vertex holes; not used here yet.)
    Params spacingOnly = params;
    spacingOnly.alphaP = spacingOnly.alphaN = spacingOnly.alphaC = 0;
    spacingOnly.dampingV = 5;
    World w(spacingOnly);
    const double R = sphereRadius(count, params.r0);
    const double golden = kPi * (3 - std::sqrt(5.0));
    for (int k = 0; k < count; ++k) {
        const double z = 1 - (2 * k + 1.0) / count;
        const double rad = std::sqrt(std::max(0.0, 1 - z * z)), phi = golden * k;
        const Vec3 n(rad * std::cos(phi), rad * std::sin(phi), z);
        w.particles().add(at(params, R * n, n));
    }
    const int steps = std::clamp(int(6e6 / std::max(1, count)), 30, 300);
    ParticleSet& s = w.particles();
    for (int k = 0; k < steps && count > 1; ++k) {
        w.step();
        for (int i = 0; i < s.size(); ++i) {
            const Vec3 n = s.p[i].normalized();
            s.p[i] = R * n;
            s.q[i] = frameFromNormal(n);
            s.v[i].setZero();
            s.omega[i].setZero();
        }
        w.touch();
    }
    w.setParams(params);
    return w;
}

World cylinder(int count, const Params& params) {
    World w(params);
    const double r0 = params.r0;
    // ring of k particles, rows with k * r0 ~ rows * 0.866 r0 (square when unrolled)
    const int k = std::max(3, int(std::lround(std::sqrt(count * kRowHeight))));
    const int rows = std::max(1, int(std::lround(double(count) / k)));
    const double R = k * r0 / (2 * kPi);
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < k; ++c) {
            const double a = 2 * kPi * (c + 0.5 * (r & 1)) / k;
            const Vec3 n(std::cos(a), std::sin(a), 0);
            const Vec3 p = R * n + Vec3(0, 0, (r - 0.5 * (rows - 1)) * kRowHeight * r0);
            w.particles().add(at(params, p, n));
        }
    w.touch();
    return w;
}

World torus(int count, const Params& params) {
    World w(params);
    const double r0 = restSpacing(params), ratio = 2.5;
    // at the rest spacing (no tension to open holes): the area 4 pi^2 R r =
    // count (sqrt 3 / 2) r0^2 with R about ratio r, and
    // rings around the z axis a row height apart along the tube (so 2 pi r
    // holds a whole even number of rows),
    // each with as many particles as its own circumference holds (a ring on
    // the inside is (R - r) / (R + r) as long as one on the outside)
    const int rings = std::max(4, 2 * int(std::lround(0.5 * std::sqrt(std::max(1, count) / (ratio * kRowHeight)))));
    const double r = rings * kRowHeight * r0 / (2 * kPi);
    // the mean ring is 2 pi R long: R for the count asked (R / r stays near ratio)
    const double R = std::max(1.5 * r, std::max(1, count) * r0 / (2 * kPi * rings));
    for (int j = 0; j < rings; ++j) {
        const double v = 2 * kPi * j / rings;
        const double around = R + r * std::cos(v);
        const int k = std::max(3, int(std::lround(2 * kPi * around / r0)));
        for (int i = 0; i < k; ++i) {
            const double u = 2 * kPi * (i + 0.5 * (j & 1)) / k;
            const Vec3 radial(std::cos(u), std::sin(u), 0);
            const Vec3 n = std::cos(v) * radial + std::sin(v) * Vec3::UnitZ();
            w.particles().add(at(params, R * radial + r * n, n));
        }
    }
    settleOnSurface(w, params, [R, r](Vec3& x) {
        const Vec3 radial = Vec3(x.x(), x.y(), 0).normalized();
        const Vec3 n = (x - R * radial).normalized();
        x = R * radial + r * n;
        return n;
    });
    return w;
}

void perturb(World& w, double amplitude, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    ParticleSet& s = w.particles();
    const double r0 = w.params().r0;
    for (int i = 0; i < s.size(); ++i) {
        s.p[i] += amplitude * r0 * Vec3(u(rng), u(rng), u(rng));
        s.q[i] = rotateBy(s.q[i], amplitude / std::sqrt(3.0) * Vec3(u(rng), u(rng), u(rng)));
    }
    w.touch();
}

bool byName(const std::string& name, int count, double r0, World& out) {
    Params p = name == "sheet" ? Params() : sphereParams();
    p.r0 = r0;
    if (name == "sheet") out = hexSheet(count, p);
    else if (name == "sphere") out = sphere(count, p);
    else if (name == "cylinder") out = cylinder(count, p);
    else if (name == "torus") out = torus(count, p);
    else return false;
    return true;
}

}  // namespace surfel::model::scenes

namespace surfel::model::scenes {

double RoundedDisc::signedDistance(const Vec3& p, Vec3* normal) const {
    const double radial = std::hypot(p.x(), p.y());
    const Vec3 onDisc = radial <= radius ? Vec3(p.x(), p.y(), 0) : Vec3(p.x() * radius / radial, p.y() * radius / radial, 0);
    const Vec3 away = p - onDisc;
    const double d = away.norm();
    if (normal) *normal = d > 1e-12 ? Vec3(away / d) : Vec3(0, 0, p.z() < 0 ? -1 : 1);
    return d - rim;
}

void RoundedDisc::constrain(ParticleSet& s) const {
    for (int i = 0; i < s.size(); ++i) {
        Vec3 n;
        const double d = signedDistance(s.p[i], &n);
        s.p[i] -= d * n;
        s.v[i] -= s.v[i].dot(n) * n;
        s.q[i] = (Quat::FromTwoVectors(s.normal(i), n) * s.q[i]).normalized();
        s.omega[i] = s.omega[i].dot(n) * n;   // spin about the normal only
    }
}

RoundedDisc::Deviation RoundedDisc::deviation(const Mesh& m) const {
    Deviation out;
    double sum2 = 0;
    long count = 0;
    auto sample = [&](const Vec3& x) {
        const double d = std::abs(signedDistance(x));
        out.max = std::max(out.max, d);
        sum2 += d * d;
        ++count;
    };
    for (const Vec3& v : m.vertices) sample(v);
    for (const auto& f : m.faces) {
        const Vec3 &a = m.vertices[f[0]], &b = m.vertices[f[1]], &c = m.vertices[f[2]];
        sample((a + b + c) / 3);
        // each edge is shared by two faces; sampling it twice weighs all alike
        sample(0.5 * (a + b));
        sample(0.5 * (b + c));
        sample(0.5 * (c + a));
    }
    out.rms = count ? std::sqrt(sum2 / double(count)) : 0;
    return out;
}

World roundedDisc(const RoundedDisc& shape, double spacing, const Params& params) {
    World w(params);
    auto add = [&](const Vec3& p, const Vec3& n) {
        ParticleInit init = at(params, p, n);
        init.scale = spacing / params.r0;
        w.particles().add(init);
    };
    // the faces: a hexagonal lattice inside the rim's start, on both sides
    const double R = shape.radius, h = spacing;
    const int rows = int(std::ceil(R / (kRowHeight * h)));
    for (double z : {shape.rim, -shape.rim})
        for (int r = -rows; r <= rows; ++r)
            for (int c = -int(std::ceil(R / h)) - 1; c <= int(std::ceil(R / h)) + 1; ++c) {
                const Vec3 p((c + 0.5 * (r & 1)) * h, r * kRowHeight * h, z);
                if (std::hypot(p.x(), p.y()) <= R - 0.5 * h) add(p, Vec3(0, 0, z > 0 ? 1 : -1));
            }
    // the rim: rings of the half torus, evenly spread in elevation
    const int rings = std::max(1, int(std::lround(kPi * shape.rim / h)));
    for (int k = 0; k < rings; ++k) {
        const double phi = -kPi / 2 + (k + 0.5) * kPi / rings;
        const double ringRadius = R + shape.rim * std::cos(phi);
        const int around = std::max(3, int(std::lround(2 * kPi * ringRadius / h)));
        for (int a = 0; a < around; ++a) {
            const double theta = (a + 0.5 * (k & 1)) * 2 * kPi / around;
            const Vec3 n(std::cos(phi) * std::cos(theta), std::cos(phi) * std::sin(theta), std::sin(phi));
            add(Vec3(R * std::cos(theta), R * std::sin(theta), 0) + shape.rim * n, n);
        }
    }
    w.touch();
    return w;
}

}  // namespace surfel::model::scenes
