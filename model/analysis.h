// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Measurements of a particle surface used by tests, `surfel info` and the
/// figure scenes: connectivity and spacing.

#include "particles.h"

#include <vector>

namespace surfel::model {

/// Connected components of the graph joining particles closer than `radius`;
/// `label` (optional) receives each particle's component, 0-based, in order of
/// first appearance.
int connectedComponents(const std::vector<Vec3>& p, double radius, std::vector<int>* label = nullptr);

/// Distance from each particle to its nearest other particle (infinite when alone).
std::vector<double> nearestDistances(const std::vector<Vec3>& p);

struct SpacingStats {
    double mean = 0, stddev = 0, min = 0, max = 0;
};
SpacingStats spacingStats(const std::vector<double>& d);

}  // namespace surfel::model
