// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// The triangulation's repairs of what the candidate triangles leave: small
/// holes, and particles whose triangles form several fans.

#include "triangulate.h"
#include "umbrella.h"

#include <functional>

namespace surfel::model::meshing {

/// Fills the holes of three to twelve corners, wound against their neighbours.
/// Where the manifold rule dropped a triangle whose edges each still have
/// one face, a three-corner hole is left. Four corners are left
/// where both splits of a bent, nearly co-circular quad pass the empty-sphere
/// rule (on a curved surface each split's fourth corner lies off the other's
/// plane, outside its sphere), so all four triangles overlap and the manifold
/// rule drops some; or where a quad's diagonals are just past the candidate
/// reach; five and six where such gaps meet a lattice defect. A hole is cut
/// into triangles along its shortest diagonals when `spans` allows each:
/// each ear the shortest whose face is wound along its oriented corners'
/// normals, or, where a fold parts them and no such cut exists, by the
/// shortest alone when most of the fill's area faces along (the rim of a
/// lone patch, walked as a hole, faces against them and is left open).
/// Holes of up to 96 corners are filled too where their corners' normals
/// part by more than 90 degrees: a band round a fold sharper than the
/// spacing (a thin part's rim, as fitted scans have at ears and fins), whose
/// fill, where the ear cuts get stuck, is the cut of shortest diagonals over
/// all cuts. A longer hole in a smooth surface (a cut) stays open. No fill
/// puts an edge on a third face.
void closeSmallHoles(Mesh& mesh, const TangentFrames& frames, const std::function<bool(int, int)>& spans);


/// Makes every vertex's faces one fan. Where a vertex's faces form several
/// (holes meeting at it, which an importer reports as a non-manifold
/// vertex), the gap from one fan's last ray to the next fan's first is
/// closed with a face when one fits: under 120 degrees about the vertex in
/// its tangent plane, its far edge within `spans` and free, overlapping no
/// corner's faces. What is still more than one fan keeps its largest; the
/// others' faces are dropped. The small holes the drops leave are filled as
/// closeSmallHoles fills (and those fills' corners made one fan again); the
/// rest are boundary loops of the mesh, reported as such.
void joinFans(Mesh& mesh, const TangentFrames& frames, const std::function<bool(int, int)>& spans);

/// Drops the faces of pieces that stand as a second layer on a larger piece. Where particles crowd (the rim a
/// ball drags through a sheet, compressed until it buckles; a noisy scan
/// fitted within the noise's thickness) some stand off the surface within a
/// neighbour's reach of it: a lump, not a part. They triangulate as small
/// pieces that no triangle can join to the surface (it would stand across
/// both layers). A piece of at most 40 faces and an eighth of the largest
/// piece that the particles' neighbours (within 1.5 r0, the reach
/// `surfel info` counts components by; a piece's own faces join it whole)
/// join it to is such a layer when its every neighbour faces its way (a crease
/// particle faces none), or when no neighbour of it lies on another
/// piece's boundary (the surface beside it is whole, so it covers nothing).
/// A piece facing against a neighbour at another's rim is kept: a fold's far
/// side. The surface it lay on keeps its faces and loops; its particles
/// stay in the world, off the mesh.
void dropLayers(Mesh& mesh, const std::vector<char>& oriented, double r0, const std::vector<double>* scale);

}  // namespace surfel::model::meshing
