// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// One level of subdivision, for a smoother exported surface than the
/// particle lattice: each triangle becomes four, with a vertex on every
/// edge. Two schemes:
/// - Discs: the surface of the paper's oriented discs. The particles stay
///   where they are, and each edge's vertex is the middle of the cubic that
///   leaves both ends in their tangent planes (the edge curve of Vlachos et
///   al.'s curved PN triangles, 2001); its normal is the ends' mean. A
///   sphere's mesh comes nearer the sphere, not inside it.
/// - Loop (Loop 1987): every vertex moves by Loop's masks, normals and
///   colours too (renormalised). Smoother (its limit is C2 away from a few
///   vertices) but approximating: a sphere of 6 r0 shrinks by 0.06 r0.
/// Boundary edges and edges between two sharp vertices (crease particles)
/// are creases: Loop gives them the curve rule (Hoppe et al. 1994), Discs
/// their straight midpoint, so rims and creases stay sharp. The mesh must be
/// edge-manifold (the triangulation's output is); faces keep their winding,
/// and components, boundary loops and genus are those of the input.

#include "triangulate.h"

#include <vector>

namespace surfel::model {

enum class Subdivision { Discs, Loop };

/// `sharp[v]` marks crease vertices (may be empty: none), whose normals are
/// not used.
Mesh subdivide(const Mesh& m, Subdivision scheme, const std::vector<char>& sharp = {});

}  // namespace surfel::model
