// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Builders of standard particle surfaces, shared by the CLI, tests and
/// benchmarks. Each places about `count` particles (the sheet, sphere and
/// torus exactly) at spacing r0 on a (locally) hexagonal lattice with
/// outward normals; curved ones are evened out on their surface so their mean
/// nearest spacing is 0.985 r0, where a relaxed curved lattice settles.

#include "../params.h"
#include "../triangulate.h"
#include "../world.h"

#include <string>

namespace surfel::model::scenes {

/// Parameters for closed curved surfaces: spacing and co-circularity
/// (the paper's "uniform local curvature" term), bending terms off.
Params sphereParams();

/// Flat hexagonal sheet in the z = 0 plane, centred at the origin, normals +z.
/// Rows x columns chosen close to a square with rows * cols ~ count.
World hexSheet(int count, const Params& params = {});
/// The hexagonal sheet with each particle raised or lowered by up to
/// amplitude / 2 (a fixed pseudo-random sequence from `seed`): the reference
/// scene of the stability tests and benchmarks, whose equilibrium is flat.
World perturbedSheet(int count, const Params& params = {}, double amplitude = 0.1, std::uint32_t seed = 7);
/// Sphere of `count` particles (a Fibonacci lattice evened out), outward
/// normals. Preset: co-circularity on.
World sphere(int count, const Params& params = sphereParams());
/// Open cylinder along z, as tall as its circumference. Preset: co-circularity.
World cylinder(int count, const Params& params = sphereParams());
/// Torus of `count` particles around the z axis, major radius 2.5 x minor
/// radius (2 x where the tube would be under 4 r0 across).
World torus(int count, const Params& params = sphereParams());

/// A closed reference surface with flat and curved parts, for measuring
/// spacing against geometric error: the points at distance `rim` from a flat
/// disc of radius `radius` in the plane z = 0 (a puck: two flat faces joined
/// by a half-torus rim of curvature 1 / rim). Its distances are exact.
struct RoundedDisc {
    double radius = 4, rim = 0.5;
    /// Signed distance (positive outside) and the outward unit normal.
    double signedDistance(const Vec3& p, Vec3* normal = nullptr) const;
    /// Moves every particle onto the surface, turns its normal to the
    /// surface's and takes the normal part out of its velocity and the
    /// tilting part out of its spin: the surface as a hard constraint.
    void constrain(ParticleSet& s) const;
    struct Deviation {
        double max = 0, rms = 0;   ///< absolute
    };
    /// Distance of a mesh from the surface at its vertices, edge midpoints
    /// and face centroids (where a chord strays furthest).
    Deviation deviation(const Mesh& m) const;
};
/// Particles about `spacing` apart on the rounded disc (hexagonal on the
/// faces, rings on the rim), normals outwards, each with spacing factor
/// spacing / params.r0.
World roundedDisc(const RoundedDisc& shape, double spacing, const Params& params = {});

/// Adds reproducible noise: positions by up to `amplitude` r0 per axis,
/// frames turned by up to `amplitude` rad.
void perturb(World& w, double amplitude, unsigned seed = 1);

/// The same scene s times larger: positions, r0, spring anchors, solids'
/// positions and sizes (a torus's sweep stays), the timeline's keys and regions, and the angular velocities
/// 1 / s (time goes with r0: speeds stay). In the scene's own units nothing
/// else changes, so the scaled world steps as the original does.
void scaleScene(World& w, double s);

/// The fewest particles a shape by name holds together with at spacing r0
/// (a torus's tube must be wide enough not to fold shut).
int minimumCount(const std::string& name);

/// Builds by name ("sheet", "sphere", "cylinder", "torus"); false if unknown.
bool byName(const std::string& name, int count, double r0, World& out);

/// Radius of a sphere of `count` particles at hexagonal density (the one
/// `sphere(count)` starts from before evening out).
double sphereRadius(int count, double r0);

}  // namespace surfel::model::scenes
