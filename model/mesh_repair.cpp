// SPDX-License-Identifier: GPL-3.0-or-later
#include "mesh_repair.h"

#include "mesh_edges.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <unordered_set>

namespace surfel::model::meshing {

namespace {

constexpr std::size_t kMaxHoleCorners = 12;
// Bands round a fold sharper than the spacing (acrossAFold) are filled up to
// this many corners: over the 54 fits of bench_fit at 2,000 and 10,000
// points, those left open had 13 to 51.
constexpr std::size_t kMaxFoldCorners = 96;

/// Whether face f's winding agrees with the mean normal of its oriented
/// corners (a face with none agrees).
bool facesAlong(const Mesh& mesh, const TangentFrames& frames, const Face& f) {
    const Vec3 &a = mesh.vertices[f[0]], &b = mesh.vertices[f[1]], &c = mesh.vertices[f[2]];
    Vec3 normals = Vec3::Zero();
    for (int v : f)
        if (frames.oriented(v)) normals += mesh.normals[v];
    return (b - a).cross(c - a).dot(normals) >= 0;
}

/// Triangulates a hole, its corners in order, by cutting off ears, each time
/// the one of the shortest diagonal among those that `spans` allows and that
/// are not an edge already; with `alongOnly`, also only ears whose face is
/// wound along its corners' normals. False (nothing made) where no ear is.
bool clipEars(const Mesh& mesh, const TangentFrames& frames, std::vector<int> v,
              const std::unordered_map<std::uint64_t, std::vector<int>>& adj,
              const std::function<bool(int, int)>& spans, bool alongOnly, std::vector<Face>& out) {
    const std::vector<Vec3>& p = mesh.vertices;
    while (v.size() > 3) {
        const int n = int(v.size());
        int best = -1;
        double bestLength = 0;
        for (int i = 0; i < n; ++i) {
            const int a = v[(i + n - 1) % n], c = v[i], b = v[(i + 1) % n];
            const double length = (p[a] - p[b]).squaredNorm();
            if (best >= 0 && length >= bestLength) continue;
            if (adj.count(edgeKey(a, b)) || !spans(a, b) || (alongOnly && !facesAlong(mesh, frames, {a, c, b}))) continue;
            best = i, bestLength = length;
        }
        if (best < 0) return false;
        const int a = v[(best + n - 1) % n], c = v[best], b = v[(best + 1) % n];
        out.push_back({a, c, b});
        v.erase(v.begin() + best);
    }
    const Face last{v[0], v[1], v[2]};
    if (alongOnly && !facesAlong(mesh, frames, last)) return false;
    out.push_back(last);
    return true;
}

/// Triangulates a hole, its corners in order, by the cut of least cost over
/// all cuts whose diagonals `spans` allows and are not an edge already
/// (dynamic programming over the polygon's chords, O(n^3)), the cost of a
/// triangle its squared edge lengths, four times more for a sliver. Where
/// the ear cuts get stuck (a band round a fold, 13 to 51 corners, whose
/// shortest ears leave a remainder wider than the reach or cut along edges
/// the far side already has) a cut of short diagonals often still exists.
/// False where none does.
bool cutByChords(const Mesh& mesh, const std::vector<int>& v, const std::unordered_map<std::uint64_t, std::vector<int>>& adj,
                 const std::function<bool(int, int)>& spans, std::vector<Face>& out) {
    const std::vector<Vec3>& p = mesh.vertices;
    const int n = int(v.size());
    if (n < 3) return false;
    // a chord (i, j) may close a triangle: a side of the polygon, or a free diagonal within reach
    std::vector<char> chord(std::size_t(n) * n, 0);
    for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j) {
            const bool side = j == i + 1 || (i == 0 && j == n - 1);
            chord[i * n + j] = side || (v[i] != v[j] && !adj.count(edgeKey(v[i], v[j])) && spans(v[i], v[j]));
        }
    constexpr double kNone = std::numeric_limits<double>::infinity();
    const auto cost = [&](int i, int k, int j) {
        const Vec3 &a = p[v[i]], &b = p[v[k]], &c = p[v[j]];
        const double edges = (a - b).squaredNorm() + (b - c).squaredNorm() + (c - a).squaredNorm();
        const double area = (b - a).cross(c - a).norm();   // twice the area
        if (area <= 1e-6 * edges) return kNone;   // corners on one line: no face
        return area < 0.1 * edges ? 4 * edges : edges;   // a sliver: its angles near 0 or 180 degrees
    };
    std::vector<double> best(std::size_t(n) * n, kNone);
    std::vector<int> split(std::size_t(n) * n, -1);
    for (int i = 0; i + 1 < n; ++i) best[i * n + i + 1] = 0;
    for (int span = 2; span < n; ++span)
        for (int i = 0; i + span < n; ++i) {
            const int j = i + span;
            if (!chord[i * n + j]) continue;
            for (int k = i + 1; k < j; ++k) {
                const double c = best[i * n + k] + best[k * n + j];
                if (c == kNone) continue;
                const double total = c + cost(i, k, j);   // infinite for a face on one line
                if (total < best[i * n + j]) best[i * n + j] = total, split[i * n + j] = k;
            }
        }
    if (best[n - 1] == kNone) return false;
    std::vector<std::pair<int, int>> todo{{0, n - 1}};
    while (!todo.empty()) {
        const auto [i, j] = todo.back();
        todo.pop_back();
        if (j - i < 2) continue;
        const int k = split[i * n + j];
        out.push_back({v[i], v[k], v[j]});
        todo.push_back({i, k});
        todo.push_back({k, j});
    }
    return true;
}

/// The faces' area, those wound against their corners' normals counted
/// negative (r0^2, twice the area).
double areaFacingAlong(const Mesh& mesh, const TangentFrames& frames, const std::vector<Face>& faces) {
    double sum = 0;
    for (const Face& f : faces) {
        const Vec3 &a = mesh.vertices[f[0]], &b = mesh.vertices[f[1]], &c = mesh.vertices[f[2]];
        const double area = (b - a).cross(c - a).norm();
        sum += facesAlong(mesh, frames, f) ? area : -area;
    }
    return sum;
}

/// Whether the oriented corners' normals part by more than 90 degrees.
bool acrossAFold(const Mesh& mesh, const TangentFrames& frames, const std::vector<int>& v) {
    for (std::size_t i = 0; i < v.size(); ++i)
        for (std::size_t j = i + 1; j < v.size(); ++j)
            if (frames.oriented(v[i]) && frames.oriented(v[j]) && mesh.normals[v[i]].dot(mesh.normals[v[j]]) < 0) return true;
    return false;
}

/// A hole's fill: cut wound along its corners' normals where it can be.
/// Where it cannot (the corners' normals part across a fold: on thin parts
/// of fitted scans a corner's normal points up to 170 degrees from the
/// hole's), the cut by shortest diagonals (each ear the shortest, or, across
/// a fold where those get stuck, the best cut over all: cutByChords), kept
/// when most of its area faces along; the faces against it are reported as
/// flipped. A fill that mostly faces against its corners is the rim of a
/// patch walked as a hole (a centre and its ring lifted off a sheet by the
/// Move tool were closed from behind into a pillow) and is none. In a
/// smooth surface a hole the ear cuts cannot close within reach is a gap
/// (a vacancy stretched past the reach, that relaxation widens further),
/// and stays open.
bool fillHole(const Mesh& mesh, const TangentFrames& frames, const std::vector<int>& v,
              const std::unordered_map<std::uint64_t, std::vector<int>>& adj,
              const std::function<bool(int, int)>& spans, std::vector<Face>& out) {
    std::vector<Face> fill;
    if (!clipEars(mesh, frames, v, adj, spans, true, fill)) {
        fill.clear();
        if (!clipEars(mesh, frames, v, adj, spans, false, fill)) {
            fill.clear();
            if (!acrossAFold(mesh, frames, v) || !cutByChords(mesh, v, adj, spans, fill)) return false;
        }
        if (areaFacingAlong(mesh, frames, fill) <= 0) return false;
    }
    out.insert(out.end(), fill.begin(), fill.end());
    return true;
}

/// Whether a hole's fill keeps every edge on at most two faces: each side of
/// the hole gets one face, each new edge two, and no edge is one the mesh
/// or an earlier fill (`added`) already has. Holes that share a corner
/// (one walked twice through a pinch, or two neighbours') could otherwise
/// both cut along one diagonal.
bool fillIsManifold(const std::vector<Face>& fill, const std::unordered_map<std::uint64_t, std::vector<int>>& adj,
                    const std::unordered_set<std::uint64_t>& added) {
    for (const auto& [key, faces] : edgeFaces(fill)) {
        const auto side = adj.find(key);
        const std::size_t wanted = side == adj.end() ? 2 : side->second.size() == 1 ? 1 : 0;
        if (faces.size() != wanted || added.count(key)) return false;
    }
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

/// Face f's corners after v, in its winding: the rays (v, x) and (v, y) it spans.
std::pair<int, int> raysAt(const Face& f, int v) {
    const int k = f[0] == v ? 0 : f[1] == v ? 1 : 2;
    return {f[(k + 1) % 3], f[(k + 2) % 3]};
}

/// Whether faces f and g at v share a ray from v (an edge at v).
bool shareARay(const Face& f, const Face& g, int v) {
    const auto [fx, fy] = raysAt(f, v);
    const auto [gx, gy] = raysAt(g, v);
    return fx == gx || fx == gy || fy == gx || fy == gy;
}

/// Groups the k faces at[0..k) of v into fans: `join` ends up with one
/// root per fan.
void groupFans(const std::vector<Face>& faces, const int* at, int k, int v, UnionFind& join) {
    join.reset(k);
    for (int a = 0; a < k; ++a)
        for (int b = a + 1; b < k; ++b)
            if (shareARay(faces[at[a]], faces[at[b]], v)) join.join(a, b);
}

/// One fan of faces about a vertex. An open fan's faces run from the ray to
/// `first` round to the ray to `last`.
struct Fan {
    std::vector<int> faces;
    int first = -1, last = -1;   // -1 for a closed fan
};

/// The fans of vertex v, given the (live) faces at it.
std::vector<Fan> fansAt(const std::vector<Face>& faces, const std::vector<int>& at, int v) {
    UnionFind join(0);
    groupFans(faces, at.data(), int(at.size()), v, join);
    std::vector<Fan> out;
    std::vector<int> fanOf(at.size(), -1);
    for (std::size_t a = 0; a < at.size(); ++a) {
        int& slot = fanOf[join.find(int(a))];
        if (slot < 0) slot = int(out.size()), out.emplace_back();
        out[slot].faces.push_back(at[a]);
    }
    for (Fan& fan : out)
        for (int f : fan.faces) {
            const auto [x, y] = raysAt(faces[f], v);
            bool arrives = false, leaves = false;   // does another face of the fan end at x, start at y?
            for (int g : fan.faces) {
                const auto [gx, gy] = raysAt(faces[g], v);
                arrives = arrives || gy == x;
                leaves = leaves || gx == y;
            }
            if (!arrives) fan.first = x;
            if (!leaves) fan.last = y;
        }
    return out;
}

/// The repair of the vertices of several fans, face by face.
class FanRepair {
public:
    FanRepair(Mesh& mesh, const TangentFrames& frames, const std::function<bool(int, int)>& spans)
        : m_faces(mesh.faces), m_frames(frames), m_spans(spans), m_alive(m_faces.size(), 1),
          m_at(mesh.vertices.size()), m_umbrellas(frames, int(mesh.vertices.size())) {
        for (int f = 0; f < int(m_faces.size()); ++f) {
            for (int v : m_faces[f]) m_at[v].push_back(f);
            m_umbrellas.add(m_faces[f]);
        }
    }

    /// Parts the vertices in `work`; returns the vertices whose faces it
    /// changed (those given, the corners of the faces added and dropped).
    std::vector<int> repair(std::vector<int> work) {
        m_touched.clear();
        while (!work.empty()) {
            const int v = work.back();
            work.pop_back();
            m_touched.push_back(v);
            std::vector<Fan> fans = fansAt(m_faces, live(v), v);
            while (fans.size() > 1 && closeAGap(v, fans)) fans = fansAt(m_faces, live(v), v);
            if (fans.size() < 2) continue;
            const auto largest = std::max_element(fans.begin(), fans.end(), [](const Fan& a, const Fan& b) {
                return a.faces.size() < b.faces.size();
            });
            for (auto fan = fans.begin(); fan != fans.end(); ++fan)
                if (fan != largest)
                    for (int f : fan->faces) {
                        m_alive[f] = 0;
                        m_umbrellas.remove(m_faces[f]);
                        for (int c : m_faces[f])
                            if (c != v) work.push_back(c);   // its other corners may part now
                    }
        }
        std::vector<Face> kept;
        for (std::size_t f = 0; f < m_faces.size(); ++f)
            if (m_alive[f]) kept.push_back(m_faces[f]);
        m_faces = std::move(kept);
        return m_touched;
    }

private:
    const std::vector<int>& live(int v) {
        std::vector<int>& list = m_at[v];
        list.erase(std::remove_if(list.begin(), list.end(), [&](int f) { return !m_alive[f]; }), list.end());
        return list;
    }

    // closes the narrowest gap that a face can close; false where none can
    bool closeAGap(int v, const std::vector<Fan>& fans) {
        if (!m_frames.oriented(v)) return false;
        std::optional<Face> best;
        double bestGap = 2 * std::numbers::pi / 3;
        for (const Fan& from : fans)
            for (const Fan& to : fans) {
                const int b = from.last, a = to.first;
                if (&from == &to || a < 0 || b < 0 || a == b) continue;
                const double gap = m_frames.turn(v, b, a);
                const Face f{v, b, a};
                if (gap < bestGap && m_spans(a, b) && edgeFree(b, a) && m_umbrellas.fits(f)) best = f, bestGap = gap;
            }
        if (!best) return false;
        const int id = int(m_faces.size());
        m_faces.push_back(*best);
        m_alive.push_back(1);
        for (int c : *best) {
            m_at[c].push_back(id);
            m_touched.push_back(c);
        }
        m_umbrellas.add(*best);
        return true;
    }

    // the face (v, b, a) may close a gap when its edge b-a has no face, or
    // one that runs it a -> b
    bool edgeFree(int b, int a) {
        int count = 0;
        bool against = true;
        for (int f : live(a))
            if (const int d = direction(m_faces[f], a, b)) {
                ++count;
                against = against && d == 1;
            }
        return count == 0 || (count == 1 && against);
    }

    std::vector<Face>& m_faces;
    const TangentFrames& m_frames;
    const std::function<bool(int, int)>& m_spans;
    std::vector<char> m_alive;
    std::vector<std::vector<int>> m_at;
    Umbrellas m_umbrellas;   // the live faces' sectors
    std::vector<int> m_touched;
};

/// Fills the small holes (see closeSmallHoles), or where `through` is given
/// only those with a corner it marks.
void closeHoles(Mesh& mesh, const TangentFrames& frames, const std::function<bool(int, int)>& spans,
                const std::vector<char>* through) {
    const auto adj = edgeFaces(mesh.faces);
    std::vector<Face> extra, fill;
    std::unordered_set<std::uint64_t> added;   // the edges of the fills so far
    for (const std::vector<int>& v : holeWalks(mesh, adj, kMaxFoldCorners)) {
        if (through && std::none_of(v.begin(), v.end(), [&](int c) { return (*through)[c]; })) continue;
        if (v.size() > kMaxHoleCorners && !acrossAFold(mesh, frames, v)) continue;
        // the rim of a lone patch (its faces all on the loop's corners) is
        // no hole: filling it would close the patch on itself
        bool lonePatch = true;
        for (std::size_t i = 0; i < v.size(); ++i)
            for (int f : adj.at(edgeKey(v[i], v[(i + 1) % v.size()])))
                for (int c : mesh.faces[f])
                    lonePatch = lonePatch && std::find(v.begin(), v.end(), c) != v.end();
        if (lonePatch) continue;
        fill.clear();
        if (!fillHole(mesh, frames, v, adj, spans, fill) || !fillIsManifold(fill, adj, added)) continue;
        for (const Face& f : fill)
            for (int e = 0; e < 3; ++e) added.insert(edgeKey(f[e], f[(e + 1) % 3]));
        extra.insert(extra.end(), fill.begin(), fill.end());
    }
    mesh.faces.insert(mesh.faces.end(), extra.begin(), extra.end());
}

}  // namespace

void joinFans(Mesh& mesh, const TangentFrames& frames, const std::function<bool(int, int)>& spans) {
    // the faces at each vertex as compressed rows: a clean mesh (almost
    // every one) is checked without a list per vertex
    const int nv = int(mesh.vertices.size());
    std::vector<int> start(nv + 1, 0), list(3 * mesh.faces.size());
    for (const Face& f : mesh.faces)
        for (int v : f) ++start[v + 1];
    std::partial_sum(start.begin(), start.end(), start.begin());
    std::vector<int> next(start.begin(), start.end() - 1);
    for (int f = 0; f < int(mesh.faces.size()); ++f)
        for (int v : mesh.faces[f]) list[next[v]++] = f;
    std::vector<int> work;
    UnionFind join(0);   // reused: no allocation a vertex
    for (int v = 0; v < nv; ++v) {
        const int k = start[v + 1] - start[v];
        groupFans(mesh.faces, list.data() + start[v], k, v, join);
        for (int a = 1; a < k; ++a)
            if (join.find(a) != join.find(0)) {
                work.push_back(v);
                break;
            }
    }
    // Dropping a fan leaves a hole, and joining two fans turns two holes
    // that met at a vertex (one walk of many corners, or none) into separate
    // ones; where the faces round them are whole they are small (at the
    // stretch figure's end two well-shaped triangles beside the torn rim's
    // second layer). Those are filled as closeSmallHoles fills, then the
    // fills' corners made one fan again. Each round works only where the
    // last one did; two fills settled every case seen, and the fans are
    // parted once more after the last.
    constexpr int kFills = 2;
    for (int fill = 0; !work.empty(); ++fill) {
        const std::vector<int> touched = FanRepair(mesh, frames, spans).repair(std::move(work));
        work.clear();
        if (fill == kFills) break;
        std::vector<char> through(nv, 0);
        for (int v : touched) through[v] = 1;
        const std::size_t before = mesh.faces.size();
        closeHoles(mesh, frames, spans, &through);
        for (std::size_t f = before; f < mesh.faces.size(); ++f)
            work.insert(work.end(), mesh.faces[f].begin(), mesh.faces[f].end());
    }
}

void closeSmallHoles(Mesh& mesh, const TangentFrames& frames, const std::function<bool(int, int)>& spans) {
    closeHoles(mesh, frames, spans, nullptr);
}

}  // namespace surfel::model::meshing
