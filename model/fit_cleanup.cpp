// SPDX-License-Identifier: GPL-3.0-or-later
// What the fit takes off its surface before it is handed over: particles
// that no face has, and small pieces lying against the surface.
#include "fit_stages.h"

#include "mesh_edges.h"

#include <algorithm>
#include <unordered_map>

namespace surfel::model::fitting {

namespace {

/// An island has at most this many faces, and at most this share of the mesh's ...
constexpr int kIslandFaces = 40;
constexpr double kIslandShare = 0.01;
/// ... and each of its vertices has a vertex of a larger piece within this (r0).
constexpr double kIslandReach = 2.5;
/// Triangulations at most, each without the strays of the one before.
constexpr int kStrayRounds = 4;

}  // namespace

/// Removes the particles no face of the fit's mesh has, and triangulates
/// again. They are no part of the surface: strays the growth left off it,
/// or a particle turned across or against its neighbours where they crowd
/// (2,000 points of a bunny with noise of 1% of the diagonal left 22 of
/// 2,151, three of them alone); kept, they float free in the editor and count
/// as pieces of the particles' own. The triangulation without them can
/// leave another (a noisy knot's fit kept one of 1,895), so it goes round
/// until none is left, a few times at most. Returns how many went.
int dropStrays(FitResult& res, const TriangulationOptions& options) {
    ParticleSet& s = res.world.particles();
    int dropped = 0;
    for (int round = 0; round < kStrayRounds; ++round) {
        std::vector<char> used(s.size(), 0);
        for (const Face& f : res.mesh.faces)
            for (int v : f) used[v] = 1;
        std::vector<ParticleId> strays;
        for (int i = 0; i < s.size(); ++i)
            if (!used[i]) strays.push_back(s.id[i]);
        if (strays.empty()) break;
        for (ParticleId id : strays) s.remove(id);
        res.world.touch();
        res.mesh = triangulate(s, res.stats.r0, options);
        dropped += int(strays.size());
    }
    return dropped;
}

int dropIslands(World& w, const Mesh& mesh, double r0) {
    const int n = int(mesh.vertices.size());
    meshing::UnionFind pieces(n);
    for (const Face& f : mesh.faces) {
        pieces.join(f[0], f[1]);
        pieces.join(f[1], f[2]);
    }
    std::unordered_map<int, int> faces;   // piece -> its faces
    for (const Face& f : mesh.faces) ++faces[pieces.find(f[0])];
    const double most = std::min<double>(kIslandFaces, kIslandShare * double(mesh.faces.size()));
    const SpatialIndex index(mesh.vertices);
    std::vector<int> near;
    // a piece is an island until one of its vertices has no larger piece near
    std::unordered_map<int, bool> island;
    for (int v = 0; v < n; ++v) {
        const auto it = faces.find(pieces.find(v));
        if (it == faces.end() || it->second > most) continue;
        const auto entry = island.try_emplace(it->first, true).first;
        if (!entry->second) continue;
        index.within(mesh.vertices[v], kIslandReach * r0, near);
        entry->second = std::any_of(near.begin(), near.end(), [&](int u) {
            const auto other = faces.find(pieces.find(u));
            return other != faces.end() && other->second > it->second;
        });
    }
    ParticleSet& s = w.particles();
    std::vector<ParticleId> doomed;
    for (int v = 0; v < n; ++v)
        if (const auto it = island.find(pieces.find(v)); it != island.end() && it->second) doomed.push_back(s.id[v]);
    for (ParticleId id : doomed) s.remove(id);
    if (!doomed.empty()) w.touch();
    return int(doomed.size());
}

}  // namespace surfel::model::fitting
