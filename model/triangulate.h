// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Triangulation of a particle surface (paper 5, note 5.1) and a topology
/// report of any triangle mesh.
///
/// The paper's rule: a triangle of neighbouring particles is kept when the
/// smallest sphere through its corners (centred on its circumcentre) holds no
/// other particle (facing the triangle's way: one facing away is the far
/// side of a part thinner than the sphere). Beyond the paper: triangles are
/// wound so their normals agree with the particle normals (unoriented
/// particles take the winding of neighbouring faces), slivers and
/// gap-spanning triangles are dropped by a circumradius bound, and each
/// particle's umbrella is reconciled with its neighbours': triangles are
/// taken best-shaped first, and one that would overlap another at a corner,
/// seen in that corner's tangent plane, is refused. Small holes are filled,
/// and where a particle's triangles still form several fans the gaps between
/// them are closed where a triangle fits, or the smaller fans dropped (their
/// holes are boundary loops). The output is edge- and vertex-manifold and
/// consistently wound.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

namespace surfel::model {

using Vec3 = Eigen::Vector3d;
using Face = std::array<int, 3>;

struct Mesh {
    std::vector<Vec3> vertices;
    std::vector<Vec3> normals;   ///< per vertex (may be empty)
    std::vector<Face> faces;     ///< counter-clockwise seen from the normal side
    std::vector<Eigen::Vector3f> colours;   ///< per vertex, 0..1 (optional)
};

struct TriangulationOptions {
    double candidateRadius = 1.8;   ///< (r0) corners of a triangle are at most this far apart
    double maxCircumradius = 1.0;   ///< (r0) larger triangles are slivers or span gaps
    double minNormalCosine = 0.5;   ///< faces must agree with every oriented corner within 60 deg
    /// Per-vertex spacing factors (adaptive spacing): the radii above are in
    /// units of r0 times a triangle's mean factor. Null: every factor is 1.
    const std::vector<double>* scale = nullptr;
    /// Threads for the candidate search (the same mesh for any count); 0:
    /// OMP_NUM_THREADS, or every core.
    int threads = 0;
};

/// `oriented[i]` false marks crease particles, whose normals are ignored.
Mesh triangulate(const std::vector<Vec3>& p, const std::vector<Vec3>& n, const std::vector<bool>& oriented,
                 double r0, const TriangulationOptions& opt = {});

struct TopologyReport {
    int vertices = 0;              ///< vertices used by faces
    int faces = 0, edges = 0;
    int components = 0;
    int boundaryEdges = 0, boundaryLoops = 0;
    int nonManifoldEdges = 0;      ///< edges with more than two faces
    int nonManifoldVertices = 0;   ///< vertices whose faces do not form one fan
    int flippedFaces = 0;          ///< faces whose normal disagrees with their vertex normals
    int inconsistentEdges = 0;     ///< interior edges run the same way by both faces
    int degenerateFaces = 0;       ///< a corner repeated, or corners on one line
    int duplicateFaces = 0;        ///< faces on the corners of an earlier face
    int eulerCharacteristic = 0;   ///< V - E + F
    int genus = 0;                 ///< (2C - chi - B) / 2, for orientable surfaces
    double area = 0;
};

TopologyReport analyze(const Mesh& m);

/// The vertices of each boundary loop (those on edges with one face), in no
/// particular order within a loop.
std::vector<std::vector<int>> boundaryLoops(const Mesh& m);

class ParticleSet;
/// Triangulates particles as stored in a world.
Mesh triangulate(const ParticleSet& s, double r0, const TriangulationOptions& opt = {});
class World;
/// The world's particles at the world's spacing (its particles' own factors
/// while adaptive spacing is on).
Mesh triangulate(const World& w, TriangulationOptions opt = {});

}  // namespace surfel::model
