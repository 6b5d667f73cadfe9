// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// The scenes of the paper's figures (note section 9), each a world with
/// its solids and a timeline that plays the demonstration to its end.
/// The same builders write the shipped scene files and feed the tests.

#include "../world.h"

#include <string>
#include <vector>

namespace surfel::model::scenes {

/// Appends a rows x cols hexagonal sheet at spacing r0 whose first particle
/// sits at `origin`, lying in the plane spanned by `frame`'s x and y axes,
/// normals along its z. Returns the new ids.
std::vector<ParticleId> appendSheet(World& w, int rows, int cols, const Vec3& origin,
                                    const Quat& frame = Quat::Identity());

/// Figure 5: two 10 x 10 sheets, a mover brings the second to the first's
/// edge and lets go; forces weld them into one.
World weldScene();
/// Figure 6: a hot wire knife sweeps across a sheet and leaves two.
World cutScene();
/// Figure 7: a sheet folded along its middle row; the row is creased
/// (unoriented) at the start, so the fold stays sharp. `crease = false`
/// gives the uncreased control, which smooths out.
World creaseScene(bool crease = true);
/// Figure 8: a ball pushed up through a sheet pinned at its rim; the
/// stretching rule fills the openings.
World stretchScene();
/// Figure 12: two spherical shapers squeeze a sphere from its poles into a
/// torus; particles trapped between them are deleted, stretching adds more.
World torusScene();
/// Figure 11: a sheet looped over onto itself; two spherical shapers press
/// the layers together from outside until they fuse, then draw back: a
/// tunnel opens through both layers and the loop becomes a handle.
World handleScene();
/// Section 8: a cloth sheet under gravity draped over a sphere.
World drapeScene();

/// Builds a figure scene by name (weld, cut, crease, stretch, drape, ...);
/// false when unknown.
bool figureByName(const std::string& name, World& out);
/// Names figureByName knows, in gallery order.
std::vector<std::string> figureNames();

}  // namespace surfel::model::scenes
