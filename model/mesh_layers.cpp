// SPDX-License-Identifier: GPL-3.0-or-later
// The triangulation's last stage: small pieces that stand as a second layer
// on a larger one are not pieces of the surface.
#include "mesh_repair.h"

#include "mesh_edges.h"
#include "spatial_index.h"

#include <algorithm>

namespace surfel::model::meshing {

namespace {

/// A layer has at most this many faces ...
constexpr int kLayerFaces = 40;
/// ... and at most this share of the largest piece it lies against.
constexpr int kLayerShare = 8;
/// Particles closer than this (r0, times the pair's spacing factor) are
/// neighbours: the reach `surfel info` counts the particles' components by.
constexpr double kNeighbourReach = 1.5;

/// Each vertex's piece (the root of its faces' union), -1 where no face has
/// it; `faces` receives each piece's face count at its root.
std::vector<int> pieceOfVertex(const Mesh& mesh, std::vector<int>& faces) {
    UnionFind pieces(int(mesh.vertices.size()));
    for (const Face& f : mesh.faces) {
        pieces.join(f[0], f[1]);
        pieces.join(f[1], f[2]);
    }
    std::vector<int> piece(mesh.vertices.size(), -1);
    faces.assign(mesh.vertices.size(), 0);
    for (const Face& f : mesh.faces) {
        ++faces[pieces.find(f[0])];
        for (int v : f) piece[v] = pieces.find(v);
    }
    return piece;
}

/// How a small piece meets the particles of other pieces.
struct Contact {
    bool touches = false;   ///< a neighbour is a vertex of another piece
    bool against = false;   ///< a neighbour faces against it (or one of the two has no facing: a crease)
    bool rim = false;       ///< a neighbour is on its own piece's boundary
};

}  // namespace

void dropLayers(Mesh& mesh, const std::vector<char>& oriented, double r0, const std::vector<double>* scale) {
    const int n = int(mesh.vertices.size());
    if (int(oriented.size()) < n || int(mesh.normals.size()) < n) return;   // no facing to go by
    if (scale && int(scale->size()) != n) scale = nullptr;
    std::vector<int> faces;
    const std::vector<int> piece = pieceOfVertex(mesh, faces);
    const auto small = [&](int root) { return root >= 0 && faces[root] <= kLayerFaces; };
    int pieces = 0, smallPieces = 0;
    for (int v = 0; v < n; ++v) {
        pieces += faces[v] > 0;
        smallPieces += faces[v] > 0 && small(v);
    }
    if (pieces < 2 || smallPieces == 0) return;   // most meshes: nothing to look at

    std::vector<char> rim(n, 0);
    for (const auto& [key, list] : edgeFaces(mesh.faces))
        if (list.size() == 1) rim[int(key >> 32)] = rim[int(key & 0xffffffffu)] = 1;
    // the particles' own components (a piece is in one, whatever its edges'
    // lengths), and how each small piece meets the rest
    const double most = scale ? *std::max_element(scale->begin(), scale->end()) : 1.0;
    const SpatialIndex index(mesh.vertices);
    UnionFind neighbours(n);
    for (const Face& f : mesh.faces) {
        neighbours.join(f[0], f[1]);
        neighbours.join(f[1], f[2]);
    }
    std::vector<Contact> contact(n);   // at small pieces' roots
    std::vector<int> near;
    const auto meet = [&](int v, int u) {   // v's piece is small; u is a neighbour in no piece or another
        Contact& c = contact[piece[v]];
        // a crease particle has no facing: it is not known to face v's way
        c.against = c.against || !oriented[u] || !oriented[v] || mesh.normals[u].dot(mesh.normals[v]) <= 0;
        if (piece[u] < 0) return;
        c.touches = true;
        c.rim = c.rim || rim[u];
    };
    for (int v = 0; v < n; ++v) {
        // as far as v's largest pair with any particle reaches
        index.within(mesh.vertices[v], kNeighbourReach * r0 * (scale ? 0.5 * ((*scale)[v] + most) : 1.0), near);
        for (int u : near) {
            if (u <= v) continue;
            const double sc = scale ? 0.5 * ((*scale)[u] + (*scale)[v]) : 1.0;
            if ((mesh.vertices[u] - mesh.vertices[v]).norm() >= kNeighbourReach * r0 * sc) continue;
            neighbours.join(u, v);
            if (piece[u] == piece[v]) continue;
            if (small(piece[v])) meet(v, u);
            if (small(piece[u])) meet(u, v);
        }
    }
    std::vector<int> largest(n, 0);   // component's root -> faces of its largest piece
    for (int v = 0; v < n; ++v) {
        int& best = largest[neighbours.find(v)];
        best = std::max(best, faces[v]);
    }
    // facing the surface's way, a lump on it; over a stretch of surface
    // with no hole beside it, a second layer whichever way it faces
    std::vector<char> layer(n, 0);
    for (int v = 0; v < n; ++v) {
        const Contact& c = contact[v];
        layer[v] = small(v) && c.touches && (!c.against || !c.rim) && faces[v] * kLayerShare <= largest[neighbours.find(v)];
    }
    std::erase_if(mesh.faces, [&](const Face& f) { return layer[piece[f[0]]] != 0; });
}

}  // namespace surfel::model::meshing
