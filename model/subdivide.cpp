// SPDX-License-Identifier: GPL-3.0-or-later
#include "subdivide.h"

#include "mesh_edges.h"

#include <cmath>
#include <numbers>
#include <unordered_map>

namespace surfel::model {

using namespace meshing;

namespace {

/// Loop's weight of each of a smooth interior vertex's n neighbours.
double loopBeta(int n) {
    const double c = 3.0 / 8 + std::cos(2 * std::numbers::pi / n) / 4;
    return (5.0 / 8 - c * c) / n;
}

/// The per-vertex quantities the masks act on, together.
struct Attributes {
    std::vector<Vec3> p, n;
    std::vector<Eigen::Vector3f> c;
};

/// A weighted sum of vertices' attributes, written to slot `out`.
class Mixer {
public:
    Mixer(const Mesh& in, Attributes& out) : m_in(in), m_out(out) {}
    void set(int out, std::initializer_list<std::pair<int, double>> terms) {
        begin(out);
        for (const auto& [v, w] : terms) add(out, v, w);
    }
    void begin(int out) {
        m_out.p[out].setZero();
        if (!m_out.n.empty()) m_out.n[out].setZero();
        if (!m_out.c.empty()) m_out.c[out].setZero();
    }
    void add(int out, int v, double w) {
        m_out.p[out] += w * m_in.vertices[v];
        if (!m_out.n.empty()) m_out.n[out] += w * m_in.normals[v];
        if (!m_out.c.empty()) m_out.c[out] += float(w) * m_in.colours[v];
    }

private:
    const Mesh& m_in;
    Attributes& m_out;
};

/// A crease particle's normal is arbitrary: the mesh's own (its faces'
/// area-weighted mean) stands in for it.
Mesh withFaceNormalsAtSharp(const Mesh& m, const std::vector<char>& sharp) {
    Mesh out = m;
    std::vector<Vec3> sum(m.vertices.size(), Vec3::Zero());
    for (const Face& f : m.faces) {
        const Vec3 n = (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]);
        for (int v : f) sum[v] += n;
    }
    for (std::size_t v = 0; v < sharp.size() && v < m.vertices.size(); ++v)
        if (sharp[v] && sum[v].squaredNorm() > 0) out.normals[v] = sum[v].normalized();
    return out;
}

}  // namespace

Mesh subdivide(const Mesh& coarse, Subdivision scheme, const std::vector<char>& sharp) {
    const int nv = int(coarse.vertices.size());
    const bool normals = coarse.normals.size() == coarse.vertices.size(),
               colours = coarse.colours.size() == coarse.vertices.size();
    auto isSharp = [&](int v) { return v < int(sharp.size()) && sharp[v]; };
    const Mesh m = normals ? withFaceNormalsAtSharp(coarse, sharp) : coarse;
    const auto edges = edgeFaces(m.faces);

    // a vertex on each edge, numbered after the old vertices
    std::unordered_map<std::uint64_t, int> edgeVertex;
    edgeVertex.reserve(edges.size());
    for (const auto& [key, faces] : edges) edgeVertex.emplace(key, nv + int(edgeVertex.size()));
    Attributes out;
    const int total = nv + int(edges.size());
    out.p.resize(total);
    if (normals) out.n.resize(total);
    if (colours) out.c.resize(total);
    Mixer mix(m, out);

    // Loop's: crease edges (a rim, or between two sharp vertices) and each
    // vertex's neighbours along them and along all its edges
    std::vector<std::vector<int>> ring(nv), creaseRing(nv);
    auto isCrease = [&](std::uint64_t key, const std::vector<int>& faces) {
        const int a = int(key >> 32), b = int(key & 0xffffffffu);
        return faces.size() != 2 || (isSharp(a) && isSharp(b));
    };
    if (scheme == Subdivision::Loop)
        for (const auto& [key, faces] : edges) {
            const int a = int(key >> 32), b = int(key & 0xffffffffu);
            ring[a].push_back(b);
            ring[b].push_back(a);
            if (isCrease(key, faces)) creaseRing[a].push_back(b), creaseRing[b].push_back(a);
        }

    // edge vertices: the midpoint of a crease edge, else 3/8 of each end
    // and 1/8 of each opposite corner
    for (const auto& [key, faces] : edges) {
        const int a = int(key >> 32), b = int(key & 0xffffffffu), e = edgeVertex.at(key);
        if (scheme == Subdivision::Discs) {
            mix.set(e, {{a, 0.5}, {b, 0.5}});
            if (normals && !isSharp(a) && !isSharp(b)) {
                // the cubic's middle: (a + b) / 2 - (w_ab n_a + w_ba n_b) / 8,
                // w_ab = (b - a) . n_a (PN triangles' edge control points)
                const Vec3 &pa = m.vertices[a], &pb = m.vertices[b], &na = m.normals[a], &nb = m.normals[b];
                out.p[e] -= ((pb - pa).dot(na) * na + (pa - pb).dot(nb) * nb) / 8;
            }
            continue;
        }
        if (isCrease(key, faces)) {
            mix.set(e, {{a, 0.5}, {b, 0.5}});
            continue;
        }
        auto opposite = [&](int f) {
            const Face& t = m.faces[f];
            return t[0] != a && t[0] != b ? t[0] : t[1] != a && t[1] != b ? t[1] : t[2];
        };
        mix.set(e, {{a, 3.0 / 8}, {b, 3.0 / 8}, {opposite(faces[0]), 1.0 / 8}, {opposite(faces[1]), 1.0 / 8}});
    }
    // old vertices: Loop's mask inside and where one crease edge ends (a
    // dart), the curve rule on a crease of two edges, fixed at a corner of
    // three or more
    for (int v = 0; v < nv; ++v) {
        const std::vector<int>& around = ring[v];
        const std::vector<int>& along = creaseRing[v];
        if (scheme == Subdivision::Discs) {
            mix.set(v, {{v, 1.0}});   // the particles are the surface
        } else if (along.size() == 2) {
            mix.set(v, {{v, 3.0 / 4}, {along[0], 1.0 / 8}, {along[1], 1.0 / 8}});
        } else if (along.size() > 2 || around.empty()) {
            mix.set(v, {{v, 1.0}});
        } else {
            const int n = int(around.size());
            const double beta = loopBeta(n);
            mix.begin(v);
            mix.add(v, v, 1 - n * beta);
            for (int w : around) mix.add(v, w, beta);
        }
    }

    Mesh fine;
    fine.vertices = std::move(out.p);
    if (normals) {
        for (Vec3& n : out.n)
            if (n.squaredNorm() > 0) n.normalize();
        fine.normals = std::move(out.n);
    }
    if (colours) fine.colours = std::move(out.c);
    fine.faces.reserve(4 * m.faces.size());
    for (const Face& f : m.faces) {
        const int ab = edgeVertex.at(edgeKey(f[0], f[1])), bc = edgeVertex.at(edgeKey(f[1], f[2])),
                  ca = edgeVertex.at(edgeKey(f[2], f[0]));
        fine.faces.push_back({f[0], ab, ca});
        fine.faces.push_back({ab, f[1], bc});
        fine.faces.push_back({ca, bc, f[2]});
        fine.faces.push_back({ab, bc, ca});
    }
    return fine;
}

}  // namespace surfel::model
