// SPDX-License-Identifier: GPL-3.0-or-later
// How near a fit lies to its points: the distance from each point to the
// nearest face of a mesh (fit.h).
#include "fit.h"

#include "spatial_index.h"

#include <limits>

namespace surfel::model {

// Closest point by Voronoi region, after Ericson, Real-Time Collision
// Detection 5.1.5 (solids.cpp keeps a variant that also names the region,
// for its inside test).
Vec3 closestPointOnTriangle(const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
    const Vec3 ab = b - a, ac = c - a, ap = q - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0 && d2 <= 0) return a;
    const Vec3 bp = q - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0 && d4 <= d3) return b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
    const Vec3 cp = q - c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0 && d5 <= d6) return c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
    const double denom = 1 / (va + vb + vc);
    return a + ab * (vb * denom) + ac * (vc * denom);
}

MeshDistance distanceToMesh(const std::vector<Vec3>& points, const Mesh& m) {
    MeshDistance out;
    if (points.empty() || m.faces.empty()) {
        out.mean = out.max = std::numeric_limits<double>::infinity();
        return out;
    }
    std::vector<std::vector<int>> facesAt(m.vertices.size());
    for (int f = 0; f < int(m.faces.size()); ++f)
        for (int v : m.faces[f]) facesAt[v].push_back(f);
    const SpatialIndex index(m.vertices);
    std::vector<int> near;
    double sum = 0;
    for (const Vec3& q : points) {
        index.nearestK(q, 6, near);
        double best = std::numeric_limits<double>::infinity();
        for (int v : near) {
            if (facesAt[v].empty()) best = std::min(best, (q - m.vertices[v]).norm());
            for (int f : facesAt[v]) {
                const Face& t = m.faces[f];
                best = std::min(best, (closestPointOnTriangle(q, m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]) - q).norm());
            }
        }
        sum += best;
        out.max = std::max(out.max, best);
    }
    out.mean = sum / double(points.size());
    return out;
}

}  // namespace surfel::model
