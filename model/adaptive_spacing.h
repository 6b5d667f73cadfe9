// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Curvature-adaptive spacing, the paper's future work (section 9): each
/// particle's natural spacing is scale * r0, and the scale follows the local
/// curvature within the user's bounds, so flat regions carry fewer particles
/// for the same geometric error.
///
/// The rule: a chord of length h on a surface of curvature kappa strays
/// kappa h^2 / 8 from it, so the spacing that keeps that deviation at the
/// tolerance t is h = sqrt(8 t / kappa). The target is graded (a factor
/// changes by at most `grading` per r0 of distance, so a fine region does not
/// end in a cliff) and approached at `rate` per update. The force field then
/// evaluates each pair at the mean factor of the two (ForceField, ConfigView::
/// scale), creation fills gaps at the local spacing and a particle closer
/// than `crowd` local spacings to an older one is removed.

#include "world.h"

#include <vector>

namespace surfel::model {

/// The largest normal curvature at each particle, |(n_j - n_i) . r| / |r|^2
/// over the oriented neighbours within 1.5 local spacings (exactly 1/R on a
/// sphere of radius R; 0 on a plane and for particles without neighbours).
std::vector<double> estimateCurvature(const World& w);

/// The spacing factor that keeps a chord's deviation at the rule's
/// tolerance on curvature kappa, within the rule's bounds.
double targetScale(double kappa, const Params& p);

struct SpacingUpdate {
    int created = 0, removed = 0;
    double minScale = 1, maxScale = 1;   ///< the factors after the update
    double largestChange = 0;            ///< of any particle's factor
};

/// One update: factors towards their graded targets, then removal of the
/// crowded and growth into the gaps at the new spacing. Sleepers whose
/// factor changed wake. World::step calls it every rule.every steps while
/// Params::adaptiveSpacing is on.
/// At most `limit` particles are created.
SpacingUpdate adaptSpacing(World& w, std::size_t limit);

/// Spacing factor of particle i: its own while adaptive spacing is on, else 1.
inline double spacingScale(const World& w, int i) {
    return w.params().adaptiveSpacing ? w.particles().scale[i] : 1.0;
}
/// The largest factor in the world (1 without adaptive spacing).
double maxSpacingScale(const World& w);

}  // namespace surfel::model
