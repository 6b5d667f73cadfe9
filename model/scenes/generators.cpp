// SPDX-License-Identifier: GPL-3.0-or-later
#include "generators.h"

#include "../analysis.h"
#include "../integrators.h"
#include "../spatial_index.h"
#include "../triangulate.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <numeric>
#include <random>

namespace surfel::model::scenes {

namespace {

constexpr double kPi = std::numbers::pi;
const double kRowHeight = std::sqrt(3.0) / 2;   // hexagonal row spacing / r0
// Mean nearest spacing (r0) a curved lattice is made at: a little below
// where relaxed spheres and tori settle (0.978 to 0.981 at 2,000 and 20,000
// particles), so that they start pressed, never stretched
constexpr double kRestSpacing = 0.975;
// Mean nearest spacing (r0) at which a laid lattice is evened out
constexpr double kPressedSpacing = 0.95;
const double kGolden = (std::sqrt(5.0) - 1) / 2;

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
    // Co-circularity (the paper's term for spheres) costs nothing on any
    // sphere and keeps closed surfaces round; a little co-normality resists
    // the creases that co-circularity alone lets through at the lattice's
    // five-fold defects. Co-normality also pushes a closed shell outwards, and
    // strongly it tears small ones: relaxed 5,000 steps from the generators,
    // (alpha_N, alpha_C) = (3, 5) split a 100-particle sphere and tori of 300
    // and 1,000 in two; (0.3, 5) kept every sphere, torus and cylinder from
    // 200 to 5,000 particles whole (resources/stability-table.sh).
    p.alphaP = 0;
    p.alphaN = 0.6;
    p.alphaC = 5;
    return p;
}

int minimumCount(const std::string& name) {
    // a torus of fewer has a tube under 3 r0 across: 150 particles folded
    // shut in 5,000 steps, 200 kept genus 1
    return name == "torus" ? 200 : name == "sphere" ? 12 : name == "cylinder" ? 6 : 1;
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

namespace {

/// Moves a point onto a surface of size 1 and returns the outward normal there.
using UnitProjection = std::function<Vec3(Vec3& x)>;

/// Puts a particle into each vacancy of a lattice evened out at `spacing` on
/// a surface `size` times the unit one, and returns how many it put. A
/// vacancy shows in the triangulation as the faces that bridge it: a hexagon
/// of neighbours without its centre is cut into triangles whose circumcircle
/// is the hexagon's own (radius one spacing), where a lattice's own
/// triangles have radius 0.58 and the quads of its dislocations 0.71. The
/// shared circumcentre is where the missing particle belongs.
int fillVacancies(World& w, const UnitProjection& onUnit, double size, double spacing) {
    ParticleSet& s = w.particles();
    const Mesh mesh = triangulate(s, w.params().r0);
    const SpatialIndex taken(s.p);
    const double apart = 0.75 * spacing;
    std::vector<Vec3> added;
    auto free = [&](const Vec3& x) {
        if (taken.anyWithin(x, apart, nullptr, 0)) return false;
        return std::none_of(added.begin(), added.end(), [&](const Vec3& a) { return (a - x).norm() < apart; });
    };
    for (const Face& f : mesh.faces) {
        const Vec3 &a = mesh.vertices[f[0]], &b = mesh.vertices[f[1]], &c = mesh.vertices[f[2]];
        const Vec3 ab = b - a, ac = c - a, n = ab.cross(ac);
        if (n.squaredNorm() == 0) continue;
        const Vec3 centre = a + (ac.squaredNorm() * n.cross(ab) + ab.squaredNorm() * ac.cross(n)) / (2 * n.squaredNorm());
        if ((centre - a).norm() < 0.85 * spacing) continue;
        Vec3 x = centre / size;
        onUnit(x);
        if (free(size * x)) added.push_back(size * x);
    }
    for (const Vec3& x : added) {
        Vec3 u = x / size;
        const Vec3 normal = onUnit(u);
        s.add(at(w.params(), size * u, normal));
    }
    if (!added.empty()) w.touch();
    return int(added.size());
}

/// Evens out particles laid on a surface `size` times the unit one: spacing
/// forces alone, strongly damped, with the surface as a hard constraint.
/// Between rounds the surface is scaled so that the mean nearest spacing
/// comes to r0; a lattice laid by formula is compressed where rings bunch up
/// (a torus's inner side at 0.6 of its outer spacing) or where its pattern
/// breaks (a Fibonacci sphere's poles), and a compressed closed surface
/// buckles and tears as it expands.
void settleOnSurface(World& w, const UnitProjection& onUnit, double size) {
    const Params params = w.params();
    Params spacingOnly = params;
    spacingOnly.alphaP = spacingOnly.alphaN = spacingOnly.alphaC = 0;
    spacingOnly.dampingV = 5;
    spacingOnly.dt = 0.02;   // twice the scene's: the spacing forces alone allow it
    w.setParams(spacingOnly);
    ParticleSet& s = w.particles();
    auto constrain = [&] {
        for (int i = 0; i < s.size(); ++i) {
            Vec3 x = s.p[i] / size;
            const Vec3 n = onUnit(x);
            s.p[i] = size * x;
            s.q[i] = frameFromNormal(n);
            s.v[i] -= s.v[i].dot(n) * n;   // damped motion along the surface
            s.omega[i].setZero();
        }
        w.touch();
    };
    constrain();
    const int count = s.size();
    // The steps a round do not shrink with the count: the laid pattern's
    // flaws are local (a few r0 across) and take as many steps to even out
    // in a large lattice as in a small one. With fewer steps for larger counts
    // (40 at 100,000), a 100,000-particle sphere came out with its mean
    // nearest spacing at 0.89 of the spacing its area implies (0.97 at 2,000),
    // full of gaps that opened into 971 holes in its first 1,000 steps.
    const int steps = 200;
    // Evened out under pressure, at a spacing a little below the rest one,
    // where every nearest pair repels: a lattice evened out at its rest
    // spacing is under tension wherever the laid pattern is thin, and from
    // 20,000 particles up a Fibonacci sphere cracked open along its grain
    // boundaries (slits 1.7 r0 wide and 8 r0 long that relaxation never
    // closed). Scaled up to the rest spacing at the end, where a uniform
    // stretch leaves the evened pattern as it is.
    auto scaleTo = [&](double target) {
        const double grow = target / spacingStats(nearestDistances(s.p)).mean;
        size *= grow;
        for (Vec3& x : s.p) x *= grow;
        constrain();
        return grow;
    };
    const double pressed = kPressedSpacing * params.r0;
    auto even = [&] {
        for (int k = 0; k < steps; ++k) {
            w.step();
            constrain();
        }
    };
    for (int round = 0; round < 4 && count > 1; ++round) {
        if (std::abs(scaleTo(pressed) - 1) < 0.003 && round > 0) break;
        even();
    }
    // Evening out moves particles but never makes one: where the laid
    // pattern's grains meet it leaves vacancies (a 100,000-particle sphere
    // had 745 in three passes of filling), which the triangulation bridges
    // as made and which relaxation opened into slits two vacancies long.
    for (int pass = 0; pass < 3 && count > 1; ++pass) {
        if (fillVacancies(w, onUnit, size, pressed) == 0) break;
        scaleTo(pressed);
        even();
    }
    if (count > 1) scaleTo(kRestSpacing * params.r0);
    // made at rest: the evening's last velocities are not the scene's
    for (int i = 0; i < s.size(); ++i) s.v[i].setZero();
    w.touch();
    w.setParams(params);
}

}  // namespace

World sphere(int count, const Params& params) {
    // a Fibonacci lattice: the right mean density, pairs as close as 0.8 r0
    World w(params);
    const double golden = kPi * (3 - std::sqrt(5.0));
    for (int k = 0; k < count; ++k) {
        const double z = 1 - (2 * k + 1.0) / count;
        const double rad = std::sqrt(std::max(0.0, 1 - z * z)), phi = golden * k;
        const Vec3 n(rad * std::cos(phi), rad * std::sin(phi), z);
        w.particles().add(at(params, sphereRadius(count, params.r0) * n, n));
    }
    settleOnSurface(w, [](Vec3& x) { return Vec3(x = x.normalized()); }, sphereRadius(count, params.r0));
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
    count = std::max(8, count);
    // Major radius `ratio` minor radii; a hexagonal lattice of count particles
    // covers area count 0.866 r0^2 = 4 pi^2 ratio r^2. Below about 300
    // particles a tube of ratio 2.5 would be under 1.6 r0 across, inside the
    // potential's reach of its far side; a fatter torus keeps the tube and the
    // hole alike wide.
    const double area = count * kRowHeight * params.r0 * params.r0;
    double ratio = 2.5;
    if (std::sqrt(area / (4 * kPi * kPi * ratio)) < 2.0 * params.r0) ratio = 2;
    const double r = std::sqrt(area / (4 * kPi * kPi * ratio));
    // rings around the z axis, 0.866 r0 apart along the tube, each with
    // particles in proportion to its length (largest remainder, so the count
    // is exact), each turned by its own fraction of a spacing: a lattice
    // symmetric about a plane keeps exactly co-circular quads through the
    // settling, and those triangulate with holes
    const int rings = std::max(3, int(std::lround(2 * kPi * r / (kRowHeight * params.r0))));
    std::vector<double> share(rings);
    for (int j = 0; j < rings; ++j) share[j] = ratio + std::cos(2 * kPi * j / rings);
    const double total = std::accumulate(share.begin(), share.end(), 0.0);
    std::vector<int> n(rings);
    std::vector<std::pair<double, int>> remainder;
    int placed = 0;
    for (int j = 0; j < rings; ++j) {
        const double exact = count * share[j] / total;
        n[j] = int(exact);
        placed += n[j];
        remainder.push_back({n[j] - exact, j});
    }
    std::sort(remainder.begin(), remainder.end());
    for (int k = 0; placed < count; ++k, ++placed) ++n[remainder[k % rings].second];
    for (int j = 0; j < rings; ++j) {
        const double v = 2 * kPi * j / rings;
        for (int i = 0; i < n[j]; ++i) {
            const double turn = std::fmod(j * kGolden, 1.0);
            const double u = 2 * kPi * (i + turn) / n[j];
            const Vec3 radial(std::cos(u), std::sin(u), 0);
            const Vec3 normal = std::cos(v) * radial + std::sin(v) * Vec3::UnitZ();
            w.particles().add(at(params, r * (ratio * radial + normal), normal));
        }
    }
    const auto onUnit = [ratio](Vec3& x) {
        Vec3 radial(x.x(), x.y(), 0);
        radial = radial.norm() > 1e-12 ? Vec3(radial.normalized()) : Vec3::UnitX();
        const Vec3 centre = ratio * radial;
        const Vec3 d = x - centre;
        const Vec3 normal = d.norm() > 1e-12 ? Vec3(d.normalized()) : radial;
        x = centre + normal;
        return normal;
    };
    settleOnSurface(w, onUnit, r);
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
    auto scaleSolid = [s](Solid& so) {
        so.position *= s;
        so.lastMove *= s;
        const double sweep = so.size.z();
        so.size *= s;
        if (so.shape == SolidShape::Torus) so.size.z() = sweep;   // degrees, not a length
    };
    std::vector<Solid> solids = w.solids();
    for (Solid& so : solids) scaleSolid(so);
    w.setSolids(std::move(solids));
    // the timeline moves the solids to places and acts in regions: both are lengths
    for (SolidKey& k : w.timeline().keys) k.position *= s;
    for (TimelineAction& a : w.timeline().actions) scaleSolid(a.region);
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
