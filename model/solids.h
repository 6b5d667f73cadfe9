// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Solid objects used as tools (paper section 6.2, note 6.2): planes,
/// spheres, cylinders, boxes, tori (whole or an arc of one)
/// and closed polyhedra, each with a role.
///
/// Every solid is a signed distance s(x) (< 0 inside) with gradient g = grad s,
/// in a local frame placed by `position` and `frame`, so direct manipulation
/// moves all shapes the same way.

#include "particles.h"
#include "triangulate.h"

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace surfel::model {

enum class SolidShape { Plane, Sphere, Cylinder, Box, Mesh, Torus };
enum class SolidRole {
    Shaper,      ///< impenetrable: particles are kept `margin` outside it
    Attractor,   ///< pulls particles within `reach` onto its surface and aligns their normals
    Mover,       ///< particles inside follow its rigid motion and are held by it
    Eraser,      ///< particles inside are deleted
};

const char* toString(SolidShape s);
const char* toString(SolidRole r);
bool parseSolidShape(const std::string& s, SolidShape& out);
bool parseSolidRole(const std::string& s, SolidRole& out);

/// A closed triangle mesh (a polyhedron tool) with what its distance query needs.
class TriangleMesh {
public:
    /// Throws std::invalid_argument when the mesh is empty, has bad indices or
    /// non-finite vertices. A mesh wound inside out is turned outwards.
    TriangleMesh(std::vector<Vec3> vertices, std::vector<Eigen::Vector3i> triangles);
    const std::vector<Vec3>& vertices() const { return m_v; }
    const std::vector<Eigen::Vector3i>& triangles() const { return m_t; }
    /// Signed distance (negative inside, by angle-weighted pseudo-normals) and its gradient.
    double signedDistance(const Vec3& x, Vec3& grad) const;
    /// Radius of a sphere about the origin holding every vertex.
    double boundingRadius() const { return m_radius; }

private:
    std::vector<Vec3> m_v;
    std::vector<Eigen::Vector3i> m_t;
    std::vector<Vec3> m_faceNormal, m_vertexNormal;
    std::vector<Vec3> m_edgeNormal;   // 3 per triangle, shared-edge pseudo-normals
    double m_radius = 0;
};

struct Solid {
    std::uint32_t id = 0;
    std::string name;
    SolidShape shape = SolidShape::Sphere;
    SolidRole role = SolidRole::Shaper;
    Vec3 position = Vec3::Zero();
    Quat frame = Quat::Identity();   ///< local -> world
    /// Sphere: x = radius. Cylinder: x = radius, z = half length (axis local z).
    /// Box: half extents. Plane (local z = 0, inside below): unused. Mesh: scale x.
    /// Torus: x = radius of its centre circle (about local z, in the local x-y
    /// plane), y = tube radius, z = the arc it sweeps from the local x axis
    /// (radians, at most 2 pi; short of a full ring the ends are round): a ring,
    /// or a curved rod that turns about its axis within its own track.
    Vec3 size = Vec3::Ones();
    std::shared_ptr<const TriangleMesh> mesh;   ///< the polyhedron, local coordinates
    double stiffness = 20;     ///< attractor spring constant (per unit mass)
    double align = 1;          ///< attractor normal-alignment strength k_n
    double margin = 0.5;       ///< (r0) shaper keeps particle centres this far outside
    double reach = 2;          ///< (r0) attractor range
    double friction = 0;       ///< shaper: share of its own motion it gives the particles it touches (0..1)
    bool traps = true;         ///< shaper: what it pinches against another trapping shaper is deleted; else squeezed out
    double heat = 0;           ///< particles within heatReach are raised to this heat
    double heatReach = 1;      ///< (r0)
    bool active = true;
    /// Mover: the particles it holds, grabbed (those inside) when it first
    /// moves and let go when it is deactivated or released.
    std::vector<ParticleId> held;
    Vec3 lastMove = Vec3::Zero();       ///< displacement of its latest placement (for friction) ...
    Quat lastTurn = Quat::Identity();   ///< ... and its turn about the new position

    /// Where its latest placement carried a point that was at `x` (friction
    /// moves touching particles along the surface's own motion, turns included).
    Vec3 carried(const Vec3& x) const { return position + lastTurn * (x - (position - lastMove)); }
    /// Whether its latest placement moved or turned it.
    bool moved() const { return !lastMove.isZero() || lastTurn.coeffs() != Quat::Identity().coeffs(); }

    /// Signed distance of a world point and its world gradient (unit where defined).
    double signedDistance(const Vec3& x, Vec3& grad) const;
    double signedDistance(const Vec3& x) const {
        Vec3 g;
        return signedDistance(x, g);
    }
    /// World point of local coordinates, and back.
    Vec3 toWorld(const Vec3& local) const { return position + frame * local; }
    Vec3 toLocal(const Vec3& world) const { return frame.conjugate() * (world - position); }
    /// A radius beyond which the solid cannot reach (infinite for planes).
    double extent() const;
    /// Reasons the solid is unusable; empty when valid.
    std::vector<std::string> problems() const;
};

/// A triangle mesh of a solid's surface for display (a plane as a square of
/// half-width `planeHalf` about its position), wound outwards.
Mesh solidMesh(const Solid& s, double planeHalf = 5);

/// Indices of the particles inside a region (signed distance below `within`).
std::vector<int> particlesInside(const ParticleSet& s, const Solid& region, double within);

}  // namespace surfel::model
