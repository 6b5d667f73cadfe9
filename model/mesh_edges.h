// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Small helpers over a triangle mesh's edges, shared by the triangulation,
/// its repairs and the topology report.

#include "triangulate.h"

#include <cstdint>
#include <numeric>
#include <unordered_map>
#include <utility>
#include <vector>

namespace surfel::model::meshing {

/// The undirected edge a-b as one key.
inline std::uint64_t edgeKey(int a, int b) {
    if (a > b) std::swap(a, b);
    return (std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b);
}

struct UnionFind {
    std::vector<int> parent;
    explicit UnionFind(int n) { reset(n); }
    /// n singletons again, keeping the storage.
    void reset(int n) {
        parent.resize(n);
        std::iota(parent.begin(), parent.end(), 0);
    }
    int find(int x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    }
    void join(int a, int b) { parent[find(a)] = find(b); }
};

/// Faces around each undirected edge.
inline std::unordered_map<std::uint64_t, std::vector<int>> edgeFaces(const std::vector<Face>& faces) {
    std::unordered_map<std::uint64_t, std::vector<int>> map;
    map.reserve(faces.size() * 2);
    for (int f = 0; f < int(faces.size()); ++f)
        for (int e = 0; e < 3; ++e) map[edgeKey(faces[f][e], faces[f][(e + 1) % 3])].push_back(f);
    return map;
}

/// +1 when face f runs the edge a -> b, -1 when b -> a, 0 when it has no such edge.
inline int direction(const Face& f, int a, int b) {
    for (int e = 0; e < 3; ++e) {
        if (f[e] == a && f[(e + 1) % 3] == b) return 1;
        if (f[e] == b && f[(e + 1) % 3] == a) return -1;
    }
    return 0;
}

}  // namespace surfel::model::meshing
