// SPDX-License-Identifier: GPL-3.0-or-later
#include "generators.h"

#include "../integrators.h"

#include <algorithm>
#include <cmath>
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

double sphereRadius(int count, double r0) {
    // area per particle of a hexagonal lattice: (sqrt 3 / 2) r0^2
    return r0 * std::sqrt(count * kRowHeight / (4 * kPi));
}

World sphere(int count, const Params& params) {
    // A Fibonacci lattice has the right mean density but pairs as close as
    // 0.8 r0; relax it under spacing forces while projecting onto the sphere,
    // so the scene starts near equilibrium instead of with forces of ~100.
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
    const double r0 = params.r0, ratio = 2.5;
    // minor rings of km particles (km r0 = 2 pi r), kM rings around the
    // centre line (kM * 0.866 r0 = 2 pi R, R = ratio r), kM even for the stagger
    const double km0 = std::sqrt(count * kRowHeight / ratio);
    const int km = std::max(3, int(std::lround(km0)));
    int kM = std::max(4, int(std::lround(double(count) / km)));
    kM += kM & 1;
    const double r = km * r0 / (2 * kPi), R = kM * kRowHeight * r0 / (2 * kPi);
    for (int i = 0; i < kM; ++i) {
        const double u = 2 * kPi * i / kM;
        const Vec3 radial(std::cos(u), std::sin(u), 0);
        for (int j = 0; j < km; ++j) {
            const double v = 2 * kPi * (j + 0.5 * (i & 1)) / km;
            const Vec3 n = std::cos(v) * radial + std::sin(v) * Vec3::UnitZ();
            w.particles().add(at(params, R * radial + r * n, n));
        }
    }
    w.touch();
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

void scaleScene(World& w, double s) {
    Params p = w.params();
    p.r0 *= s;
    w.setParams(p);
    ParticleSet& ps = w.particles();
    for (Vec3& x : ps.p) x *= s;
    for (Vec3& x : ps.restP) x *= s;
    for (Vec3& wv : ps.omega) wv /= s;
    for (Spring& sp : w.springs()) sp.anchor *= s;
    std::vector<Solid> solids = w.solids();
    for (Solid& so : solids) {
        so.position *= s;
        const double sweep = so.size.z();
        so.size *= s;
        if (so.shape == SolidShape::Torus) so.size.z() = sweep;
    }
    w.setSolids(std::move(solids));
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
