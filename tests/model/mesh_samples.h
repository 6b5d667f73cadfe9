// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Real models as fitting input and as ground truth: points sampled from a
/// mesh uniformly by area, with Gaussian noise, and the distances between
/// two surfaces (chamfer, Hausdorff, normal consistency) measured on samples
/// of each against the other's faces.

#include "model/fit.h"
#include "model/spatial_index.h"
#include "model/triangulate.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <limits>
#include <random>
#include <vector>

namespace surfel::testing {

using model::Face;
using model::Mesh;
using model::Vec3;

/// The mesh moved and scaled so its bounding box has diagonal 1 and its centre at the origin.
inline Mesh normalised(Mesh m) {
    Eigen::AlignedBox3d box;
    for (const Vec3& v : m.vertices) box.extend(v);
    const double diag = box.diagonal().norm();
    for (Vec3& v : m.vertices) v = (v - box.center()) / diag;
    m.normals.clear();
    return m;
}

struct SurfaceSample {
    std::vector<Vec3> points, normals;   ///< normals: of the face each point lies on
};

/// n points on the mesh, uniform by area; Gaussian noise of `noise` (absolute) per coordinate.
inline SurfaceSample sampleSurface(const Mesh& m, int n, unsigned seed, double noise = 0) {
    SurfaceSample out;
    std::vector<double> cumulative;
    double total = 0;
    for (const Face& f : m.faces) {
        total += 0.5 * (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]).norm();
        cumulative.push_back(total);
    }
    if (cumulative.empty() || total <= 0) return out;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    std::normal_distribution<double> gauss(0, noise > 0 ? noise : 1);
    for (int k = 0; k < n; ++k) {
        const auto it = std::lower_bound(cumulative.begin(), cumulative.end(), u(rng) * total);
        const Face& f = m.faces[std::size_t(std::min<std::ptrdiff_t>(it - cumulative.begin(), std::ptrdiff_t(m.faces.size()) - 1))];
        double a = u(rng), b = u(rng);
        if (a + b > 1) a = 1 - a, b = 1 - b;
        const Vec3 &p = m.vertices[f[0]], e1 = m.vertices[f[1]] - p, e2 = m.vertices[f[2]] - p;
        Vec3 x = p + a * e1 + b * e2;
        if (noise > 0) x += Vec3(gauss(rng), gauss(rng), gauss(rng));
        out.points.push_back(x);
        out.normals.push_back(e1.cross(e2).normalized());
    }
    return out;
}

/// Nearest faces of a mesh: the faces around a query's nearest vertices
/// (exact where the query is nearer the mesh than its edges are long, as
/// for every sample of a surface fitted to the same shape).
class FaceQuery {
public:
    explicit FaceQuery(const Mesh& m) : m_mesh(m), m_index(m.vertices), m_faces(m.vertices.size()) {
        for (int f = 0; f < int(m.faces.size()); ++f)
            for (int v : m.faces[f]) m_faces[v].push_back(f);
    }
    /// Distance to the nearest face found, and that face's unit normal.
    double distance(const Vec3& p, Vec3* normal) const {
        double best = std::numeric_limits<double>::infinity();
        m_index.nearestK(p, 8, m_near);
        for (int v : m_near)
            for (int f : m_faces[v]) {
                const Face& t = m_mesh.faces[f];
                const Vec3 &a = m_mesh.vertices[t[0]], &b = m_mesh.vertices[t[1]], &c = m_mesh.vertices[t[2]];
                const double d = (model::closestPointOnTriangle(p, a, b, c) - p).norm();
                if (d < best) {
                    best = d;
                    if (normal) *normal = (b - a).cross(c - a).normalized();
                }
            }
        return best;
    }

private:
    const Mesh& m_mesh;
    model::SpatialIndex m_index;
    std::vector<std::vector<int>> m_faces;
    mutable std::vector<int> m_near;
};

struct SurfaceDistance {
    double chamfer = std::numeric_limits<double>::infinity();     ///< mean of the two mean distances
    double hausdorff = std::numeric_limits<double>::infinity();   ///< largest distance either way
    double normalConsistency = 0;   ///< mean |cos| between a sample's face normal and the other's nearest face
};

/// Distances between two surfaces, each sampled at n points against the other's faces.
inline SurfaceDistance compareSurfaces(const Mesh& a, const Mesh& b, int n = 20000) {
    SurfaceDistance out;
    if (a.faces.empty() || b.faces.empty()) return out;
    double meanSum = 0, cosSum = 0, worst = 0;
    for (int way = 0; way < 2; ++way) {
        const Mesh& from = way ? b : a;
        const FaceQuery to(way ? a : b);
        const SurfaceSample s = sampleSurface(from, n, 7 + way);
        double sum = 0;
        for (std::size_t i = 0; i < s.points.size(); ++i) {
            Vec3 normal = Vec3::Zero();
            const double d = to.distance(s.points[i], &normal);
            sum += d;
            worst = std::max(worst, d);
            cosSum += std::abs(normal.dot(s.normals[i]));
        }
        meanSum += sum / double(s.points.size());
    }
    out.chamfer = meanSum / 2;
    out.hausdorff = worst;
    out.normalConsistency = cosSum / (2.0 * n);
    return out;
}

}  // namespace surfel::testing
