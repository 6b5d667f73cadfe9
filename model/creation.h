// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Particle creation and deletion (paper section 7, note 7.1-7.2): the
/// stretching rule fills openings between neighbours, the growing rule adds
/// particles in angular gaps of a particle's tangent plane, and crowded
/// particles are removed so the density stays uniform. Each pass inserts its
/// candidates one at a time, so later candidates see earlier ones.

#include "world.h"

namespace surfel::model {

struct StretchRule {
    double dMin = 2.0;      ///< (r0) pairs at least this far apart ...
    double dMax = 2.5;      ///< (r0) ... and at most this far get a midpoint candidate
    double rEmpty = 1.0;    ///< (r0) kept when nothing lies this close to it
    double minNormalCos = std::cos(0.785398);   ///< the pair's normals within 45 degrees
    double maxChordCos = 0.5;                   ///< |n_i . r^| below this: one sheet
};

struct GrowRule {
    int nMin = 0, nMax = 6;          ///< immediate-neighbour count in [nMin, nMax)
    double thetaMin = 100;           ///< degrees; gaps of at least this ...
    double thetaMax = 360;           ///< ... and at most this get particles
    double immediate = 1.5;          ///< (r0) radius of the immediate neighbours
    double rEmpty = 0.8;             ///< (r0)
};

/// Applies the stretching rule once over all neighbour pairs; returns the
/// ids of the particles created.
std::vector<ParticleId> stretch(World& w, const StretchRule& rule = {});
/// Applies the growing rule once over all particles; returns the new ids.
std::vector<ParticleId> grow(World& w, const GrowRule& rule = {});
/// Removes particles closer than `fraction` r0 to another (the younger of
/// each pair); returns how many.
int removeCrowded(World& w, double fraction = 0.5);

/// The angular gaps (degrees) between successive immediate neighbours of
/// particle i in its tangent plane, and their count (tests, the grow rule).
std::vector<double> neighbourGaps(const World& w, int i, double immediate = 1.5);

}  // namespace surfel::model
