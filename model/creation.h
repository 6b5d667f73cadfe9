// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Particle creation and deletion (paper section 7, note 7.1-7.2): the
/// stretching rule fills openings between neighbours, the growing rule adds
/// particles in angular gaps of a particle's tangent plane, and crowded
/// particles are removed so the density stays uniform. Each pass inserts its
/// candidates one at a time, so later candidates see earlier ones.

#include "world.h"

namespace surfel::model {

/// Applies the stretching rule once over all neighbour pairs; returns the
/// ids of the particles created. Only particles with heat >= minHeat are
/// parents (the heat gate of note 6.5).
std::vector<ParticleId> stretch(World& w, const StretchRule& rule = {}, double minHeat = -1);
/// Applies the growing rule once over all particles; returns the new ids.
std::vector<ParticleId> grow(World& w, const GrowRule& rule = {}, double minHeat = -1);
/// Removes particles closer than `fraction` r0 to another (the younger of
/// each pair); returns how many.
int removeCrowded(World& w, double fraction = 0.5);

/// The angular gaps (degrees) between successive immediate neighbours of
/// particle i in its tangent plane, and their count (tests, the grow rule).
std::vector<double> neighbourGaps(const World& w, int i, double immediate = 1.5);

}  // namespace surfel::model
