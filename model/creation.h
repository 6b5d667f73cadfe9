// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Particle creation and deletion (paper section 7, note 7.1-7.2): the
/// stretching rule fills openings between neighbours, the growing rule adds
/// particles in angular gaps of a particle's tangent plane, and crowded
/// particles are removed so the density stays uniform. Each pass inserts its
/// candidates one at a time, so later candidates see earlier ones.

#include "world.h"

#include <cstddef>
#include <functional>
#include <limits>

namespace surfel::model {

/// Decides whether a particle may be created at a point with a normal, and
/// may move the point and turn the normal (fitting puts candidates on the
/// sampled surface, and keeps open surfaces inside their samples).
using PlacementFilter = std::function<bool(Vec3& at, Vec3& normal)>;

/// No cap on what one pass creates (the editor's tools and the fit, which
/// bound their own rules).
inline constexpr std::size_t kUnlimited = std::numeric_limits<std::size_t>::max();

/// A ball a pass of a rule is confined to: only candidates inside it are
/// made, and the pass costs what lies near it, not the whole world.
struct Ball {
    Vec3 centre = Vec3::Zero();
    double radius = 0;
};

/// Applies the stretching rule once over all neighbour pairs; returns the
/// ids of the particles created. Only particles with heat >= minHeat are
/// parents (the heat gate of note 6.5); `accept` as for grow(). At most
/// `limit` particles are made (World::step gives each pass a budget).
/// With a `region`, only pairs whose midpoint lies in it are looked at:
/// the same particles as a pass over the world whose `accept` turns down
/// every midpoint outside it, at the cost of the region (the Stretch tool
/// runs the rule at every pointer event; over a 100,000-particle sheet a
/// pass over the world took longer than a solver step).
std::vector<ParticleId> stretch(World& w, const StretchRule& rule = {}, double minHeat = -1,
                                const PlacementFilter& accept = {}, std::size_t limit = kUnlimited,
                                const Ball* region = nullptr);
/// Applies the growing rule once over all particles; returns the new ids.
/// Candidates that `accept` (when given) turns down are not created.
std::vector<ParticleId> grow(World& w, const GrowRule& rule = {}, double minHeat = -1,
                             const PlacementFilter& accept = {}, std::size_t limit = kUnlimited);
/// Removes particles closer than `fraction` local spacings to another (the
/// younger of each pair, never a pinned one); returns how many.
int removeCrowded(World& w, double fraction = 0.5);

/// The angular gaps (degrees) between successive immediate neighbours of
/// particle i in its tangent plane, and their count (tests, the grow rule).
std::vector<double> neighbourGaps(const World& w, int i, double immediate = 1.5);

}  // namespace surfel::model
