// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Picking and the paper's depth inference (section 6.1) for a 2-D mouse:
/// pure functions of a snapshot and a camera, so tools and tests need no GL.

#include "model/snapshot.h"
#include "views/camera.h"

#include <optional>
#include <vector>

namespace surfel::views {

/// Index of the particle under pixel (x, y): among those projecting within
/// radiusPx, in the front layer, the nearest on screen; -1 when none.
int pickParticle(const model::Snapshot& s, const Camera& c, double x, double y, double radiusPx = 10);

/// Indices of the particles whose projections fall in a pixel rectangle.
std::vector<int> particlesInRect(const model::Snapshot& s, const Camera& c, double x0, double y0, double x1, double y1);

/// The view depth of the surface drawn under (x, y): the plane through the
/// six nearest particles on screen (within radiusPx, front layer only),
/// evaluated under the pointer; none when no particle is drawn that near.
std::optional<double> surfaceDepth(const model::Snapshot& s, const Camera& c, double x, double y, double radiusPx = 40);

/// The view depth a click at (x, y) means: surfaceDepth, else the depth of
/// the camera's focus (its target).
double inferDepth(const model::Snapshot& s, const Camera& c, double x, double y, double radiusPx = 40);

/// The point of the surface drawn under (x, y): at surfaceDepth, and within
/// r0 of a particle (farther, the plane through the nearest is extrapolated
/// beyond the surface's edge, and its depth is clamped); none otherwise.
std::optional<Vec3> surfaceUnder(const model::Snapshot& s, const Camera& c, double x, double y);

/// The world point at pixel (x, y) and view depth d.
Vec3 pointAtDepth(const Camera& c, double x, double y, double depth);

}  // namespace surfel::views
