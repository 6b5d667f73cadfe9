// SPDX-License-Identifier: GPL-3.0-or-later
#include "triangulate.h"

#include "particles.h"
#include "spatial_index.h"
#include "world.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <functional>
#include <numbers>
#include <numeric>
#include <unordered_map>
#include <unordered_set>

namespace surfel::model {

namespace {

std::uint64_t edgeKey(int a, int b) {
    if (a > b) std::swap(a, b);
    return (std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b);
}

struct UnionFind {
    std::vector<int> parent;
    explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
    int find(int x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    }
    void join(int a, int b) { parent[find(a)] = find(b); }
};

/// Faces around each undirected edge.
std::unordered_map<std::uint64_t, std::vector<int>> edgeFaces(const std::vector<Face>& faces) {
    std::unordered_map<std::uint64_t, std::vector<int>> map;
    map.reserve(faces.size() * 2);
    for (int f = 0; f < int(faces.size()); ++f)
        for (int e = 0; e < 3; ++e) map[edgeKey(faces[f][e], faces[f][(e + 1) % 3])].push_back(f);
    return map;
}

/// +1 when face f runs the edge a -> b, -1 when b -> a.
int direction(const Face& f, int a, int b) {
    for (int e = 0; e < 3; ++e) {
        if (f[e] == a && f[(e + 1) % 3] == b) return 1;
        if (f[e] == b && f[(e + 1) % 3] == a) return -1;
    }
    return 0;
}

/// Fills the holes of three to six corners, wound against their neighbours.
/// Where the manifold rule dropped a triangle whose edges each still have
/// one face, a three-corner hole is left. Four corners are left
/// where both splits of a bent, nearly co-circular quad pass the empty-sphere
/// rule (on a curved surface each split's fourth corner lies off the other's
/// plane, outside its sphere), so all four triangles overlap and the manifold
/// rule drops some; or where a quad's diagonals are just past the candidate
/// reach; five and six where such gaps meet a lattice defect. A hole is cut
/// into triangles along its shortest diagonals when `spans` allows each.
void closeSmallHoles(Mesh& mesh, const std::function<bool(int, int)>& spans);

struct Candidate {
    Face face;
    double circumradius;
    bool hasNormal;   // some corner is oriented
};

/// Gives faces without oriented corners the winding of their neighbours
/// (breadth first from the faces that have one).
void propagateWinding(std::vector<Candidate>& c) {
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

}  // namespace

Mesh triangulate(const std::vector<Vec3>& p, const std::vector<Vec3>& n, const std::vector<bool>& oriented,
                 double r0, const TriangulationOptions& opt) {
    Mesh mesh;
    mesh.vertices = p;
    mesh.normals = n;
    const int count = int(p.size());
    if (count < 3) return mesh;
    const SpatialIndex index(p);
    const std::vector<double>* scale = opt.scale && opt.scale->size() == p.size() ? opt.scale : nullptr;
    const double maxScale = scale ? *std::max_element(scale->begin(), scale->end()) : 1.0;
    const double reach = opt.candidateRadius * r0 * maxScale;
    auto isOriented = [&](int v) { return v < int(oriented.size()) && oriented[v] && v < int(n.size()); };

    std::vector<Candidate> found;
    std::vector<int> near;
    // the candidate's normal, for the empty-sphere test's filter (made once:
    // a std::function per candidate would allocate for its captures)
    Vec3 normal = Vec3::Zero();
    bool hasNormal = false;
    const std::function<bool(int)> sameSide = [&](int m) {
        return !hasNormal || !isOriented(m) || normal.dot(n[m]) > 0;
    };
    for (int i = 0; i < count; ++i) {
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
                if (R > opt.maxCircumradius * r0 * s) continue;
                const int corners[3] = {i, j, k};
                // wind along the oriented corners' normals, reject strong disagreement
                Vec3 nAvg = Vec3::Zero();
                for (int c : corners)
                    if (isOriented(c)) nAvg += n[c];
                Face face{i, j, k};
                normal = uxv / std::sqrt(uxv2);
                hasNormal = nAvg.squaredNorm() > 0;
                if (hasNormal && normal.dot(nAvg) < 0) {
                    std::swap(face[1], face[2]);
                    normal = -normal;
                }
                bool agrees = true;
                for (int c : corners)
                    if (isOriented(c) && normal.dot(n[c]) < opt.minNormalCosine) agrees = false;
                if (!agrees) continue;
                // the paper's rule, with a particle on the sphere counted in: of
                // co-circular corners (a vacancy in a perfect lattice leaves six)
                // every split would pass and overlap; none does, and the hole
                // they leave is filled below. A particle facing away from the
                // triangle is the other side of a part thinner than the
                // sphere (an ear, a fin, a fold) and does not count: counted,
                // it punched holes through both sides.
                if (index.anyWithin(centre, R * (1 + 1e-9), corners, 3, sameSide)) continue;
                found.push_back({face, R, hasNormal});
            }
    }
    propagateWinding(found);

    // edge-manifold: where more than two triangles share an edge keep the two
    // with the smallest circumradius (the best-shaped ones)
    std::vector<Face> faces;
    for (const Candidate& c : found) faces.push_back(c.face);
    std::vector<char> keep(found.size(), 1);
    for (auto& [key, list] : edgeFaces(faces)) {
        if (list.size() <= 2) continue;
        std::sort(list.begin(), list.end(), [&](int a, int b) { return found[a].circumradius < found[b].circumradius; });
        for (std::size_t x = 2; x < list.size(); ++x) keep[list[x]] = 0;
    }
    for (std::size_t f = 0; f < found.size(); ++f)
        if (keep[f]) mesh.faces.push_back(found[f].face);
    // the corners of a hole whose diagonals are within a pair's reach (the
    // candidate reach and a quarter) hold the surface between them
    closeSmallHoles(mesh, [&](int a, int b) {
        const double sc = scale ? 0.5 * ((*scale)[a] + (*scale)[b]) : 1.0;
        return (p[a] - p[b]).norm() <= 1.25 * opt.candidateRadius * r0 * sc;
    });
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

namespace {

constexpr std::size_t kMaxHoleCorners = 12;

/// Triangulates a hole, its corners in order, by cutting off the ear of the
/// shortest diagonal each time; false (nothing made) where a diagonal is an
/// edge already or one `spans` refuses.
bool clipEars(const std::vector<Vec3>& p, std::vector<int> v,
              const std::unordered_map<std::uint64_t, std::vector<int>>& adj,
              const std::function<bool(int, int)>& spans, std::vector<Face>& out) {
    while (v.size() > 3) {
        const int n = int(v.size());
        int best = -1;
        double bestLength = 0;
        for (int i = 0; i < n; ++i) {
            const int a = v[(i + n - 1) % n], b = v[(i + 1) % n];
            const double length = (p[a] - p[b]).squaredNorm();
            if (best < 0 || length < bestLength) best = i, bestLength = length;
        }
        const int a = v[(best + n - 1) % n], c = v[best], b = v[(best + 1) % n];
        if (adj.count(edgeKey(a, b)) || !spans(a, b)) return false;
        out.push_back({a, c, b});
        v.erase(v.begin() + best);
    }
    out.push_back({v[0], v[1], v[2]});
    return true;
}

/// The walks round the holes of a mesh, each hole's corners in order. A
/// hole runs each of its edges against the one face on it, with the hole on
/// its left. Where holes meet at a corner (two vacancies in a row of a
/// lattice pinch the corner between them) the walk goes on along the edge
/// that turns least to the right, the hole's own, so that each hole is one
/// walk rather than the two a dead end.
std::vector<std::vector<int>> holeWalks(const Mesh& mesh, const std::unordered_map<std::uint64_t, std::vector<int>>& adj,
                                        std::size_t maxCorners) {
    const std::vector<Face>& faces = mesh.faces;
    const std::vector<Vec3>& p = mesh.vertices;
    auto directed = [](int a, int b) { return (std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b); };
    struct Out {
        int to, face;
    };
    std::unordered_map<int, std::vector<Out>> leaving;   // hole edges from each corner
    for (const auto& [key, list] : adj) {
        if (list.size() != 1) continue;
        const int a = int(key >> 32), b = int(key & 0xffffffffu);
        const bool ab = direction(faces[list[0]], a, b) > 0;
        leaving[ab ? b : a].push_back({ab ? a : b, list[0]});
    }
    // nullptr where no hole edge leaves `to` (the faces' winding flips there)
    auto after = [&](int from, int to, int face) -> const Out* {
        const auto found = leaving.find(to);
        if (found == leaving.end()) return nullptr;
        const std::vector<Out>& out = found->second;
        if (out.size() == 1) return &out[0];
        const Face& f = faces[face];
        const Vec3 n = (p[f[1]] - p[f[0]]).cross(p[f[2]] - p[f[0]]);
        const Vec3 u = p[from] - p[to];
        const Out* best = nullptr;
        double bestTurn = 0;
        for (const Out& o : out) {
            const Vec3 w = p[o.to] - p[to];
            double ccw = std::atan2(n.dot(u.cross(w)) / std::max(n.norm(), 1e-300), u.dot(w));
            const double cw = ccw <= 0 ? -ccw : 2 * std::numbers::pi - ccw;   // clockwise from u
            if (!best || cw < bestTurn) best = &o, bestTurn = cw;
        }
        return best;
    };
    std::vector<std::vector<int>> walks;
    std::unordered_set<std::uint64_t> walked;
    for (const auto& [start, out] : leaving)
        for (const Out& o : out) {
            if (walked.count(directed(start, o.to))) continue;
            std::vector<int> v{start};
            int from = start;
            const Out* at = &o;
            bool closed = false;
            while (at && v.size() <= maxCorners && walked.insert(directed(from, at->to)).second) {
                if (at->to == start) {
                    closed = true;
                    break;
                }
                v.push_back(at->to);
                const Out* next = after(from, at->to, at->face);
                from = at->to;
                at = next;
            }
            if (closed && v.size() >= 3) walks.push_back(std::move(v));
        }
    return walks;
}

void closeSmallHoles(Mesh& mesh, const std::function<bool(int, int)>& spans) {
    const auto adj = edgeFaces(mesh.faces);
    std::vector<Face> extra;
    for (const std::vector<int>& v : holeWalks(mesh, adj, kMaxHoleCorners)) {
        // the rim of a lone patch (its faces all on the loop's corners) is
        // no hole: filling it would close the patch on itself
        bool lonePatch = true;
        for (std::size_t i = 0; i < v.size(); ++i)
            for (int f : adj.at(edgeKey(v[i], v[(i + 1) % v.size()])))
                for (int c : mesh.faces[f])
                    lonePatch = lonePatch && std::find(v.begin(), v.end(), c) != v.end();
        if (lonePatch) continue;
        std::vector<Face> fill;
        if (clipEars(mesh.vertices, v, adj, spans, fill)) extra.insert(extra.end(), fill.begin(), fill.end());
    }
    mesh.faces.insert(mesh.faces.end(), extra.begin(), extra.end());
}

}  // namespace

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
