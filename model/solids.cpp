// SPDX-License-Identifier: GPL-3.0-or-later
#include "solids.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

namespace surfel::model {

namespace {
constexpr double kTwoPi = 6.283185307179586;
}

const char* toString(SolidShape s) {
    switch (s) {
    case SolidShape::Plane: return "plane";
    case SolidShape::Sphere: return "sphere";
    case SolidShape::Cylinder: return "cylinder";
    case SolidShape::Box: return "box";
    case SolidShape::Mesh: return "mesh";
    case SolidShape::Torus: return "torus";
    }
    return "?";
}

const char* toString(SolidRole r) {
    switch (r) {
    case SolidRole::Shaper: return "shaper";
    case SolidRole::Attractor: return "attractor";
    case SolidRole::Mover: return "mover";
    case SolidRole::Eraser: return "eraser";
    }
    return "?";
}

bool parseSolidShape(const std::string& s, SolidShape& out) {
    for (SolidShape k : {SolidShape::Plane, SolidShape::Sphere, SolidShape::Cylinder, SolidShape::Box, SolidShape::Mesh,
                         SolidShape::Torus})
        if (s == toString(k)) {
            out = k;
            return true;
        }
    return false;
}

bool parseSolidRole(const std::string& s, SolidRole& out) {
    for (SolidRole k : {SolidRole::Shaper, SolidRole::Attractor, SolidRole::Mover, SolidRole::Eraser})
        if (s == toString(k)) {
            out = k;
            return true;
        }
    return false;
}

// --- polyhedron -------------------------------------------------------------

namespace {

/// Which feature of a triangle holds the closest point: 0-2 vertex, 3-5 edge
/// (3: v0v1, 4: v1v2, 5: v2v0), 6 face.
struct Closest {
    Vec3 point;
    int feature = 6;
};

// Closest point on triangle abc by Voronoi regions (Ericson, Real-Time
// Collision Detection, 5.1.5), keeping the region for the sign test.
Closest closestOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
    const Vec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0 && d2 <= 0) return {a, 0};
    const Vec3 bp = p - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0 && d4 <= d3) return {b, 1};
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return {a + d1 / (d1 - d3) * ab, 3};
    const Vec3 cp = p - c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0 && d5 <= d6) return {c, 2};
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return {a + d2 / (d2 - d6) * ac, 5};
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0)
        return {b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b), 4};
    const double den = 1 / (va + vb + vc);
    return {a + ab * (vb * den) + ac * (vc * den), 6};
}

}  // namespace

TriangleMesh::TriangleMesh(std::vector<Vec3> vertices, std::vector<Eigen::Vector3i> triangles)
    : m_v(std::move(vertices)), m_t(std::move(triangles)) {
    if (m_v.empty() || m_t.empty()) throw std::invalid_argument("the mesh has no triangles");
    for (const Vec3& v : m_v) {
        if (!v.allFinite()) throw std::invalid_argument("the mesh has a non-finite vertex");
        m_radius = std::max(m_radius, v.norm());
    }
    const int nv = int(m_v.size());
    for (const auto& t : m_t)
        for (int k = 0; k < 3; ++k)
            if (t[k] < 0 || t[k] >= nv) throw std::invalid_argument("the mesh has a vertex index out of range");
    // wound inside out (negative enclosed volume): turn it the right way, so
    // "inside" means inside whichever way the file winds its faces
    double volume = 0;
    for (const auto& t : m_t) volume += m_v[t[0]].dot(m_v[t[1]].cross(m_v[t[2]]));
    if (volume < 0)
        for (auto& t : m_t) std::swap(t[1], t[2]);
    m_faceNormal.resize(m_t.size());
    m_vertexNormal.assign(m_v.size(), Vec3::Zero());
    std::map<std::pair<int, int>, Vec3> edgeSum;
    for (std::size_t f = 0; f < m_t.size(); ++f) {
        const auto& t = m_t[f];
        const Vec3 n = (m_v[t[1]] - m_v[t[0]]).cross(m_v[t[2]] - m_v[t[0]]);
        m_faceNormal[f] = n.norm() > 0 ? Vec3(n.normalized()) : Vec3::Zero();
        for (int k = 0; k < 3; ++k) {
            // angle-weighted vertex pseudo-normal (Baerentzen & Aanaes 2005)
            const Vec3 e1 = (m_v[t[(k + 1) % 3]] - m_v[t[k]]).normalized();
            const Vec3 e2 = (m_v[t[(k + 2) % 3]] - m_v[t[k]]).normalized();
            m_vertexNormal[t[k]] += std::acos(std::clamp(e1.dot(e2), -1.0, 1.0)) * m_faceNormal[f];
            const auto key = std::minmax(t[k], t[(k + 1) % 3]);
            // emplace, not operator[]: a default-constructed Eigen vector is uninitialised
            auto [it, fresh] = edgeSum.try_emplace({key.first, key.second}, Vec3::Zero());
            it->second += m_faceNormal[f];
        }
    }
    m_edgeNormal.resize(3 * m_t.size());
    for (std::size_t f = 0; f < m_t.size(); ++f)
        for (int k = 0; k < 3; ++k) {
            const auto key = std::minmax(m_t[f][k], m_t[f][(k + 1) % 3]);
            m_edgeNormal[3 * f + k] = edgeSum[{key.first, key.second}];
        }
}

double TriangleMesh::signedDistance(const Vec3& x, Vec3& grad) const {
    // Brute force over the triangles: tool meshes are small (hundreds of
    // faces) and only particles within the bounding sphere get here.
    double best = std::numeric_limits<double>::infinity();
    Vec3 bestPoint = Vec3::Zero(), bestNormal = Vec3::UnitZ();
    for (std::size_t f = 0; f < m_t.size(); ++f) {
        const auto& t = m_t[f];
        const Closest c = closestOnTriangle(x, m_v[t[0]], m_v[t[1]], m_v[t[2]]);
        const double d2 = (x - c.point).squaredNorm();
        if (d2 >= best) continue;
        best = d2;
        bestPoint = c.point;
        if (c.feature < 3) bestNormal = m_vertexNormal[t[c.feature]];
        else if (c.feature < 6) bestNormal = m_edgeNormal[3 * f + (c.feature - 3)];
        else bestNormal = m_faceNormal[f];
    }
    const double d = std::sqrt(best);
    const Vec3 r = x - bestPoint;
    const double sign = r.dot(bestNormal) < 0 ? -1 : 1;
    grad = d > 1e-12 ? Vec3(sign * r / d) : Vec3(bestNormal.normalized());
    return sign * d;
}

// --- solids ------------------------------------------------------------------

namespace {

double sphereDistance(const Vec3& x, double radius, Vec3& g) {
    const double len = x.norm();
    g = len > 1e-12 ? Vec3(x / len) : Vec3::UnitZ();
    return len - radius;
}

/// Finite cylinder along local z, capped: exact distance outside and inside.
double cylinderDistance(const Vec3& x, double radius, double half, Vec3& g) {
    const double rho = std::hypot(x.x(), x.y());
    const Vec3 radial = rho > 1e-12 ? Vec3(x.x() / rho, x.y() / rho, 0) : Vec3::UnitX();
    const Vec3 axial(0, 0, x.z() >= 0 ? 1 : -1);
    const double dr = rho - radius, dz = std::abs(x.z()) - half;
    if (dr > 0 && dz > 0) {
        const double len = std::hypot(dr, dz);
        g = (dr * radial + dz * axial) / len;
        return len;
    }
    if (dr > dz) {
        g = radial;
        return dr;
    }
    g = axial;
    return dz;
}

double boxDistance(const Vec3& x, const Vec3& half, Vec3& g) {
    const Vec3 q = x.cwiseAbs() - half;
    const Vec3 sign(x.x() >= 0 ? 1 : -1, x.y() >= 0 ? 1 : -1, x.z() >= 0 ? 1 : -1);
    const Vec3 outside = q.cwiseMax(0.0);
    const double out = outside.norm();
    if (out > 0) {
        g = outside.cwiseProduct(sign) / out;
        return out;
    }
    int axis = 0;   // inside: the nearest face
    q.maxCoeff(&axis);
    g = Vec3::Zero();
    g[axis] = sign[axis];
    return q[axis];
}

/// A tube of radius `tube` about an arc of the circle of radius `radius` in
/// the x-y plane, from angle 0 to `sweep`: the distance to the nearest point
/// of the arc, less the tube radius. On the circle the distance to the point
/// at angle t grows with |t - angle of x|, so the nearest point is the radial
/// one when x's angle lies on the arc and otherwise the nearer end.
double torusDistance(const Vec3& x, double radius, double tube, double sweep, Vec3& g) {
    double angle = std::atan2(x.y(), x.x());
    if (angle < 0) angle += kTwoPi;
    if (angle > sweep) {   // beyond the arc: the end nearer in angle
        const double pastEnd = angle - sweep, beforeStart = kTwoPi - angle;
        angle = pastEnd < beforeStart ? sweep : 0;
    }
    const Vec3 nearest(radius * std::cos(angle), radius * std::sin(angle), 0);
    const Vec3 off = x - nearest;
    const double len = off.norm();
    g = len > 1e-12 ? Vec3(off / len) : Vec3::UnitZ();
    return len - tube;
}

}  // namespace

double Solid::signedDistance(const Vec3& x, Vec3& grad) const {
    const Vec3 local = toLocal(x);
    Vec3 g = Vec3::UnitZ();
    double d = 0;
    switch (shape) {
    case SolidShape::Plane: d = local.z(); break;
    case SolidShape::Sphere: d = sphereDistance(local, size.x(), g); break;
    case SolidShape::Cylinder: d = cylinderDistance(local, size.x(), size.z(), g); break;
    case SolidShape::Box: d = boxDistance(local, size, g); break;
    case SolidShape::Mesh:
        if (mesh) d = size.x() * mesh->signedDistance(local / size.x(), g);
        else d = std::numeric_limits<double>::infinity();
        break;
    case SolidShape::Torus: d = torusDistance(local, size.x(), size.y(), std::min(size.z(), kTwoPi), g); break;
    }
    grad = frame * g;
    return d;
}

double Solid::extent() const {
    switch (shape) {
    case SolidShape::Plane: return std::numeric_limits<double>::infinity();
    case SolidShape::Sphere: return size.x();
    case SolidShape::Cylinder: return std::hypot(size.x(), size.z());
    case SolidShape::Box: return size.norm();
    case SolidShape::Mesh: return mesh ? size.x() * mesh->boundingRadius() : 0;
    case SolidShape::Torus: return size.x() + size.y();
    }
    return 0;
}

std::vector<std::string> Solid::problems() const {
    std::vector<std::string> p;
    if (!position.allFinite() || !frame.coeffs().allFinite() || std::abs(frame.norm() - 1) > 1e-6)
        p.push_back("solid '" + name + "' has a non-finite position or a frame that is not a unit quaternion");
    if (!(size.allFinite() && size.minCoeff() > 0) && shape != SolidShape::Plane)
        p.push_back("solid '" + name + "' needs positive sizes");
    if (shape == SolidShape::Torus && size.z() > kTwoPi + 1e-9)
        p.push_back("solid '" + name + "' is a torus sweeping more than a full turn (size z is at most 2 pi)");
    if (shape == SolidShape::Mesh && !mesh) p.push_back("solid '" + name + "' is a mesh without a mesh");
    if (!(friction >= 0 && friction <= 1)) p.push_back("solid '" + name + "' needs friction in [0, 1]");
    for (double v : {stiffness, align, margin, reach, heat, heatReach})
        if (!std::isfinite(v) || v < 0) {
            p.push_back("solid '" + name + "' has a negative or non-finite strength, margin or reach");
            break;
        }
    return p;
}

// --- display meshes -------------------------------------------------------------

namespace {

/// A latitude-longitude grid over (u, v) in [0, 1]^2 mapped by `at`; rows are
/// joined into quads split in two.
template <class F>
void grid(Mesh& m, int nu, int nv, F&& at) {
    const int base = int(m.vertices.size());
    for (int j = 0; j <= nv; ++j)
        for (int i = 0; i <= nu; ++i) m.vertices.push_back(at(double(i) / nu, double(j) / nv));
    for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            const int a = base + j * (nu + 1) + i, b = a + 1, c = a + nu + 1, d = c + 1;
            m.faces.push_back({a, b, d});
            m.faces.push_back({a, d, c});
        }
}

/// The tube of a torus arc, and a round cap over each end short of a full ring.
void torusMesh(Mesh& m, double radius, double tube, double sweep) {
    const int along = std::max(4, int(std::ceil(48 * sweep / kTwoPi)));
    auto centre = [&](double t) { return Vec3(radius * std::cos(t), radius * std::sin(t), 0); };
    // u runs along the arc, v around the tube (outwards, then up)
    grid(m, along, 16, [&](double u, double v) -> Vec3 {
        const double t = sweep * u, a = kTwoPi * v;
        const Vec3 out(std::cos(t), std::sin(t), 0);
        return centre(t) + tube * (std::cos(a) * out + std::sin(a) * Vec3::UnitZ());
    });
    if (sweep >= kTwoPi - 1e-9) return;
    for (int end = 0; end < 2; ++end) {
        const double t = end ? sweep : 0;
        const Vec3 out(std::cos(t), std::sin(t), 0);
        const Vec3 ahead = (end ? 1.0 : -1.0) * Vec3(-std::sin(t), std::cos(t), 0);   // away from the arc
        grid(m, 16, 6, [&](double u, double v) -> Vec3 {
            const double a = kTwoPi * (end ? 1 - u : u), lat = 0.25 * kTwoPi * v;
            const Vec3 ring = std::cos(a) * out + std::sin(a) * Vec3::UnitZ();
            return centre(t) + tube * (std::cos(lat) * ring + std::sin(lat) * ahead);
        });
    }
}

}  // namespace

Mesh solidMesh(const Solid& s, double planeHalf) {
    Mesh m;
    switch (s.shape) {
    case SolidShape::Plane:
        grid(m, 4, 4, [&](double u, double v) { return Vec3((2 * u - 1) * planeHalf, (2 * v - 1) * planeHalf, 0); });
        break;
    case SolidShape::Sphere:
        grid(m, 24, 12, [&](double u, double v) {
            const double th = kTwoPi * u, ph = 0.5 * kTwoPi * v;
            return Vec3(s.size.x() * std::sin(ph) * std::cos(th), s.size.x() * std::sin(ph) * std::sin(th),
                        -s.size.x() * std::cos(ph));
        });
        break;
    case SolidShape::Cylinder:
        grid(m, 24, 1, [&](double u, double v) {
            return Vec3(s.size.x() * std::cos(kTwoPi * u), s.size.x() * std::sin(kTwoPi * u), (2 * v - 1) * s.size.z());
        });
        break;
    case SolidShape::Box:
        for (int axis = 0; axis < 3; ++axis)
            for (int sign = -1; sign <= 1; sign += 2) {
                const int a = (axis + 1) % 3, b = (axis + 2) % 3;
                grid(m, 1, 1, [&](double u, double v) {
                    Vec3 p;
                    p[axis] = sign * s.size[axis];
                    p[a] = (2 * u - 1) * s.size[a];
                    p[b] = sign * (2 * v - 1) * s.size[b];
                    return p;
                });
            }
        break;
    case SolidShape::Mesh:
        if (s.mesh) {
            for (const Vec3& v : s.mesh->vertices()) m.vertices.push_back(s.size.x() * v);
            for (const auto& t : s.mesh->triangles()) m.faces.push_back({t[0], t[1], t[2]});
        }
        break;
    case SolidShape::Torus: torusMesh(m, s.size.x(), s.size.y(), std::min(s.size.z(), kTwoPi)); break;
    }
    for (Vec3& v : m.vertices) v = s.toWorld(v);
    return m;
}

std::vector<int> particlesInside(const ParticleSet& s, const Solid& region, double within) {
    std::vector<int> out;
    const double reach = region.extent() + within;
    for (int i = 0; i < s.size(); ++i)
        if ((s.p[i] - region.position).norm() <= reach && region.signedDistance(s.p[i]) < within) out.push_back(i);
    return out;
}

}  // namespace surfel::model
