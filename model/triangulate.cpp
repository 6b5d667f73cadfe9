// SPDX-License-Identifier: GPL-3.0-or-later
#include "triangulate.h"

#include "mesh_edges.h"
#include "mesh_repair.h"
#include "particles.h"
#include "spatial_index.h"
#include "thread_governor.h"
#include "umbrella.h"
#include "world.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <numeric>
#include <optional>
#include <unordered_map>
#include <unordered_set>

namespace surfel::model {

using namespace meshing;

namespace {

struct Candidate {
    Face face;
    double circumradius;
    bool hasNormal;   // some corner is oriented
};

/// Gives faces without oriented corners the winding of their neighbours
/// (breadth first from the faces that have one).
void propagateWinding(std::vector<Candidate>& c) {
    if (std::all_of(c.begin(), c.end(), [](const Candidate& x) { return x.hasNormal; })) return;
    std::vector<Face> faces;
    for (const Candidate& x : c) faces.push_back(x.face);
    const auto adj = edgeFaces(faces);
    std::vector<int> queue;
    std::vector<char> done(c.size(), 0);
    for (int f = 0; f < int(c.size()); ++f)
        if (c[f].hasNormal) { queue.push_back(f); done[f] = 1; }
    for (std::size_t q = 0; q < queue.size(); ++q) {
        const Face& f = c[queue[q]].face;
        for (int e = 0; e < 3; ++e) {
            const int a = f[e], b = f[(e + 1) % 3];
            for (int g : adj.at(edgeKey(a, b))) {
                if (done[g]) continue;
                if (direction(c[g].face, a, b) == 1) std::swap(c[g].face[1], c[g].face[2]);
                done[g] = 1;
                queue.push_back(g);
            }
        }
    }
}

/// The triangles of neighbouring particles whose first corner is in
/// [begin, end) that pass the paper's rule, wound along their oriented
/// corners' normals.
void candidatesFrom(int begin, int end, const SpatialIndex& index, const std::vector<Vec3>& p,
                    const std::vector<Vec3>& n, const std::vector<char>& isOriented, double r0,
                    const TriangulationOptions& opt, const std::vector<double>* scale, std::vector<Candidate>& found) {
    const double maxScale = scale ? *std::max_element(scale->begin(), scale->end()) : 1.0;
    const double reach = opt.candidateRadius * r0 * maxScale;
    std::vector<int> near;
    // the candidate's normal, for the empty-sphere test's filter (made once:
    // a std::function per candidate would allocate for its captures)
    Vec3 normal = Vec3::Zero();
    bool hasNormal = false;
    const std::function<bool(int)> sameSide = [&](int m) {
        return !hasNormal || !isOriented[m] || normal.dot(n[m]) > 0;
    };
    for (int i = begin; i < end; ++i) {
        index.within(p[i], reach, near);
        near.erase(std::remove_if(near.begin(), near.end(), [i](int j) { return j <= i; }), near.end());
        std::sort(near.begin(), near.end());
        for (std::size_t a = 0; a < near.size(); ++a)
            for (std::size_t b = a + 1; b < near.size(); ++b) {
                const int j = near[a], k = near[b];
                const double s = scale ? ((*scale)[i] + (*scale)[j] + (*scale)[k]) / 3 : 1.0;
                const double local = opt.candidateRadius * r0 * s, local2 = local * local;
                const Vec3 u = p[j] - p[i], v = p[k] - p[i];
                if (scale && (u.squaredNorm() > local2 || v.squaredNorm() > local2)) continue;
                if ((p[j] - p[k]).squaredNorm() > local2) continue;
                const Vec3 uxv = u.cross(v);
                const double uxv2 = uxv.squaredNorm();
                if (uxv2 <= 1e-12 * u.squaredNorm() * v.squaredNorm()) continue;   // degenerate
                const Vec3 centre = p[i] + (u.squaredNorm() * v - v.squaredNorm() * u).cross(uxv) / (2 * uxv2);
                const double R = (centre - p[i]).norm();
                // at the bound counts as within it: a lattice's rows give
                // triangles of sides 1, 1 and sqrt 3 (120 degrees), whose
                // radius is the bound exactly, and rounding (the scene's
                // scale) decided which of them stayed; kept, a rim is whole
                if (R > opt.maxCircumradius * r0 * s * (1 + 1e-9)) continue;
                const int corners[3] = {i, j, k};
                // wind along the oriented corners' normals, reject strong disagreement
                Vec3 nAvg = Vec3::Zero();
                for (int c : corners)
                    if (isOriented[c]) nAvg += n[c];
                Face face{i, j, k};
                normal = uxv / std::sqrt(uxv2);
                hasNormal = nAvg.squaredNorm() > 0;
                if (hasNormal && normal.dot(nAvg) < 0) {
                    std::swap(face[1], face[2]);
                    normal = -normal;
                }
                bool agrees = true;
                for (int c : corners)
                    if (isOriented[c] && normal.dot(n[c]) < opt.minNormalCosine) agrees = false;
                if (!agrees) continue;
                // the paper's rule, with a particle on the sphere counted in: of
                // co-circular corners (a vacancy in a perfect lattice leaves six)
                // every split would pass and overlap; none does, and the hole
                // they leave is filled later. A particle facing away from the
                // triangle is the other side of a part thinner than the
                // sphere (an ear, a fin, a fold) and does not count: counted,
                // it punched holes through both sides.
                if (index.anyWithin(centre, R * (1 + 1e-9), corners, 3, sameSide)) continue;
                found.push_back({face, R, hasNormal});
            }
    }
}

/// Every candidate, in the order of their first corner: blocks of particles
/// are searched on all threads and their candidates joined in block order,
/// so the result is the same for any thread count.
std::vector<Candidate> candidates(const std::vector<Vec3>& p, const std::vector<Vec3>& n,
                                  const std::vector<char>& isOriented, double r0, const TriangulationOptions& opt,
                                  const std::vector<double>* scale) {
    const SpatialIndex index(p);
    constexpr int kBlock = 1024;
    const int count = int(p.size()), blocks = (count + kBlock - 1) / kBlock;
    std::vector<std::vector<Candidate>> found(blocks);
    // dynamic blocks: a thread another process holds up leaves the rest to the others
    const int threads = opt.threads > 0 ? opt.threads : ThreadGovernor::threadsAllowed();
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (blocks > 1 && threads > 1)
    for (int b = 0; b < blocks; ++b)
        candidatesFrom(b * kBlock, std::min(count, (b + 1) * kBlock), index, p, n, isOriented, r0, opt, scale, found[b]);
    std::vector<Candidate> all;
    std::size_t total = 0;
    for (const auto& f : found) total += f.size();
    all.reserve(total);
    for (const auto& f : found) all.insert(all.end(), f.begin(), f.end());
    return all;
}

/// Each particle's umbrella, reconciled with its neighbours': candidates
/// are taken best-shaped first (smallest circumradius), and one that would
/// overlap, in the tangent plane of an oriented corner, a face that corner
/// already has is refused. Overlapping faces pass the empty-sphere rule
/// together where particles sit off a common plane: both splits of a bent
/// quad, a triangle folded over its neighbour where a stretched surface
/// crowds. Kept, they ran their shared edge the same way (an inconsistent
/// edge) and split their corners' faces into several fans.
/// The acceptance is in order and stays on one thread; the candidates'
/// sectors (two arc tangents a corner, a tenth of a 100,000-particle
/// triangulation on one thread) are computed beforehand on every thread.
std::vector<char> reconciled(const std::vector<Candidate>& found, const TangentFrames& frames, int particles,
                             int threads) {
    const int count = int(found.size());
    std::vector<Sector> sectors(3 * std::size_t(count), Sector{0, 0});
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1 && count > 4096)
    for (int f = 0; f < count; ++f)
        for (int k = 0; k < 3; ++k)
            if (frames.oriented(found[f].face[k])) sectors[3 * std::size_t(f) + k] = frames.sector(found[f].face, k);
    std::vector<int> order(found.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return found[a].circumradius < found[b].circumradius; });
    Umbrellas umbrellas(frames, particles);
    std::vector<char> keep(found.size(), 0);
    for (int f : order) {
        const Sector* at = &sectors[3 * std::size_t(f)];
        if (umbrellas.fits(found[f].face, at)) {
            umbrellas.add(found[f].face, at);
            keep[f] = 1;
        }
    }
    return keep;
}

/// Edge-manifold where both ends of an edge are unoriented (a crease has no
/// tangent plane to part their faces): where more than two faces share such
/// an edge, the two with the smallest circumradius stay. An oriented end
/// already allows one face on each side of its edge.
void keepTwoAtUnorientedEdges(const std::vector<Candidate>& found, const TangentFrames& frames,
                              std::vector<char>& keep) {
    std::vector<Face> faces;
    std::vector<int> of;   // the candidate of each face considered
    for (std::size_t f = 0; f < found.size(); ++f) {
        const Face& t = found[f].face;
        const int unoriented = !frames.oriented(t[0]) + !frames.oriented(t[1]) + !frames.oriented(t[2]);
        if (keep[f] && unoriented >= 2) faces.push_back(t), of.push_back(int(f));
    }
    for (auto& [key, list] : edgeFaces(faces)) {
        const int a = int(key >> 32), b = int(key & 0xffffffffu);
        if (list.size() <= 2 || frames.oriented(a) || frames.oriented(b)) continue;
        std::stable_sort(list.begin(), list.end(),
                         [&](int x, int y) { return found[of[x]].circumradius < found[of[y]].circumradius; });
        for (std::size_t x = 2; x < list.size(); ++x) keep[of[list[x]]] = 0;
    }
}

}  // namespace

Mesh triangulate(const std::vector<Vec3>& p, const std::vector<Vec3>& n, const std::vector<bool>& oriented,
                 double r0, const TriangulationOptions& opt) {
    Mesh mesh;
    mesh.vertices = p;
    mesh.normals = n;
    const int count = int(p.size());
    if (count < 3) return mesh;
    const std::vector<double>* scale = opt.scale && opt.scale->size() == p.size() ? opt.scale : nullptr;
    std::vector<char> isOriented(count);
    for (int v = 0; v < count; ++v) isOriented[v] = v < int(oriented.size()) && oriented[v] && v < int(n.size());

    std::vector<Candidate> found = candidates(p, n, isOriented, r0, opt, scale);
    propagateWinding(found);
    const TangentFrames frames(p, n, isOriented);
    const int threads = opt.threads > 0 ? opt.threads : ThreadGovernor::threadsAllowed();
    std::vector<char> keep = reconciled(found, frames, count, threads);
    keepTwoAtUnorientedEdges(found, frames, keep);
    for (std::size_t f = 0; f < found.size(); ++f)
        if (keep[f]) mesh.faces.push_back(found[f].face);
    // the corners of a hole whose diagonals are within a pair's reach (the
    // candidate reach and a quarter) hold the surface between them
    const auto spans = [&](int a, int b) {
        const double sc = scale ? 0.5 * ((*scale)[a] + (*scale)[b]) : 1.0;
        return (p[a] - p[b]).norm() <= 1.25 * opt.candidateRadius * r0 * sc;
    };
    closeSmallHoles(mesh, frames, spans);
    joinFans(mesh, frames, spans);
    dropLayers(mesh, isOriented, r0, scale);
    return mesh;
}

Mesh triangulate(const ParticleSet& s, double r0, const TriangulationOptions& opt) {
    std::vector<Vec3> normals(s.size());
    std::vector<bool> oriented(s.size());
    for (int i = 0; i < s.size(); ++i) {
        normals[i] = s.normal(i);
        oriented[i] = !s.has(i, ParticleFlag::Unoriented);
    }
    return triangulate(s.p, normals, oriented, r0, opt);
}

Mesh triangulate(const World& w, TriangulationOptions opt) {
    if (w.params().adaptiveSpacing) opt.scale = &w.particles().scale;
    if (opt.threads <= 0) opt.threads = w.params().threads;   // --threads, where it was given
    return triangulate(w.particles(), w.params().r0, opt);
}

std::vector<std::vector<int>> boundaryLoops(const Mesh& m) {
    const int nv = int(m.vertices.size());
    UnionFind loops(nv);
    std::vector<char> onBoundary(nv, 0);
    for (const auto& [key, list] : edgeFaces(m.faces))
        if (list.size() == 1) {
            const int a = int(key >> 32), b = int(key & 0xffffffffu);
            loops.join(a, b);
            onBoundary[a] = onBoundary[b] = 1;
        }
    std::unordered_map<int, int> loopOfRoot;
    std::vector<std::vector<int>> out;
    for (int v = 0; v < nv; ++v) {
        if (!onBoundary[v]) continue;
        const auto [it, fresh] = loopOfRoot.try_emplace(loops.find(v), int(out.size()));
        if (fresh) out.emplace_back();
        out[it->second].push_back(v);
    }
    return out;
}

TopologyReport analyze(const Mesh& m) {
    TopologyReport r;
    const int nv = int(m.vertices.size());
    r.faces = int(m.faces.size());
    std::vector<char> used(nv, 0);
    UnionFind parts(nv);
    for (const Face& f : m.faces) {
        for (int v : f) used[v] = 1;
        parts.join(f[0], f[1]);
        parts.join(f[1], f[2]);
        const Vec3 cr = (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]);
        r.area += 0.5 * cr.norm();
        if (!m.normals.empty()) {
            const Vec3 nAvg = m.normals[f[0]] + m.normals[f[1]] + m.normals[f[2]];
            if (cr.dot(nAvg) < 0) ++r.flippedFaces;
        }
    }
    r.vertices = int(std::count(used.begin(), used.end(), 1));
    struct CornersHash {
        std::size_t operator()(const std::array<int, 3>& c) const {
            return std::hash<std::uint64_t>()((std::uint64_t(std::uint32_t(c[0])) << 32 | std::uint32_t(c[1])) ^
                                              (std::uint64_t(std::uint32_t(c[2])) * 0x9e3779b97f4a7c15ull));
        }
    };
    std::unordered_set<std::array<int, 3>, CornersHash> corners;   // each face's corners, sorted
    for (const Face& f : m.faces) {
        const Vec3 &a = m.vertices[f[0]], &b = m.vertices[f[1]], &c = m.vertices[f[2]];
        const double longest = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
        r.degenerateFaces += f[0] == f[1] || f[1] == f[2] || f[0] == f[2] || (b - a).cross(c - a).norm() <= 1e-12 * longest;
        std::array<int, 3> sorted = f;
        std::sort(sorted.begin(), sorted.end());
        r.duplicateFaces += !corners.insert(sorted).second;
    }

    const auto adj = edgeFaces(m.faces);
    r.edges = int(adj.size());
    UnionFind loops(nv);
    std::vector<char> onBoundary(nv, 0);
    std::vector<std::vector<int>> vertexFaces(nv);
    for (int f = 0; f < r.faces; ++f)
        for (int v : m.faces[f]) vertexFaces[v].push_back(f);
    for (const auto& [key, list] : adj) {
        const int a = int(key >> 32), b = int(key & 0xffffffffu);
        if (list.size() == 1) {
            ++r.boundaryEdges;
            loops.join(a, b);
            onBoundary[a] = onBoundary[b] = 1;
        } else if (list.size() > 2) {
            ++r.nonManifoldEdges;
        } else if (direction(m.faces[list[0]], a, b) == direction(m.faces[list[1]], a, b)) {
            ++r.inconsistentEdges;
        }
    }
    for (int v = 0; v < nv; ++v) {
        if (used[v] && parts.find(v) == v) ++r.components;
        if (onBoundary[v] && loops.find(v) == v) ++r.boundaryLoops;
    }
    // a manifold vertex's faces are connected through edges at that vertex
    for (int v = 0; v < nv; ++v) {
        const auto& fs = vertexFaces[v];
        if (fs.size() < 2) continue;
        std::unordered_map<int, int> local;
        for (std::size_t k = 0; k < fs.size(); ++k) local[fs[k]] = int(k);
        UnionFind fan(int(fs.size()));
        for (std::size_t k = 0; k < fs.size(); ++k)
            for (int w : m.faces[fs[k]]) {
                if (w == v) continue;
                for (int g : adj.at(edgeKey(v, w)))
                    if (local.count(g)) fan.join(int(k), local[g]);
            }
        int roots = 0;
        for (std::size_t k = 0; k < fs.size(); ++k) roots += fan.find(int(k)) == int(k);
        if (roots > 1) ++r.nonManifoldVertices;
    }
    r.eulerCharacteristic = r.vertices - r.edges + r.faces;
    r.genus = (2 * r.components - r.eulerCharacteristic - r.boundaryLoops) / 2;
    return r;
}

}  // namespace surfel::model
