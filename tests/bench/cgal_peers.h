// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// CGAL's surface reconstruction, run on the fitting benchmark's inputs as
/// peers of Surfel's fit. Only the benchmark links CGAL, and only when it is
/// installed (libcgal-dev); without it every peer reports that it did not run.

#include "model/triangulate.h"

#include <string>
#include <vector>

namespace surfel::bench {

struct PeerResult {
    bool ran = false;
    std::string error;     ///< why it did not run or failed
    model::Mesh mesh;
    double seconds = 0;    ///< wall time, the whole pipeline (normals included)
};

/// Whether this build has CGAL's peers.
bool havePeers();

/// Screened Poisson reconstruction (CGAL's Poisson_reconstruction_function
/// through poisson_surface_reconstruction_delaunay) with normals estimated
/// by jet fitting and oriented along a minimum spanning tree (18
/// neighbours, as in CGAL's own examples), or the given ones.
PeerResult poisson(const std::vector<model::Vec3>& points, const std::vector<model::Vec3>& normals = {});

/// Advancing front surface reconstruction (Cohen-Steiner and Da), from the points alone.
PeerResult advancingFront(const std::vector<model::Vec3>& points);

}  // namespace surfel::bench
