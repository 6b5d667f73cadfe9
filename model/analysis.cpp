// SPDX-License-Identifier: GPL-3.0-or-later
#include "analysis.h"

#include "spatial_index.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace surfel::model {

int connectedComponents(const std::vector<Vec3>& p, double radius, std::vector<int>* label) {
    const int n = int(p.size());
    std::vector<int> comp(n, -1), stack, near;
    if (n == 0) {
        if (label) label->clear();
        return 0;
    }
    const SpatialIndex index(p);
    int count = 0;
    for (int seed = 0; seed < n; ++seed) {
        if (comp[seed] >= 0) continue;
        comp[seed] = count;
        stack.assign(1, seed);
        while (!stack.empty()) {
            const int i = stack.back();
            stack.pop_back();
            index.within(p[i], radius, near);
            for (int j : near)
                if (comp[j] < 0) {
                    comp[j] = count;
                    stack.push_back(j);
                }
        }
        ++count;
    }
    if (label) *label = std::move(comp);
    return count;
}

std::vector<double> nearestDistances(const std::vector<Vec3>& p) {
    std::vector<double> d(p.size(), std::numeric_limits<double>::infinity());
    if (p.size() < 2) return d;
    const SpatialIndex index(p);
    std::vector<int> near;
    for (std::size_t i = 0; i < p.size(); ++i) {
        // the nearest other particle: search a growing ball
        for (double r = 1.0;; r *= 2) {
            index.within(p[i], r * (1 + p[i].norm() * 1e-12), near);
            double best = std::numeric_limits<double>::infinity();
            for (int j : near)
                if (j != int(i)) best = std::min(best, (p[j] - p[i]).norm());
            if (best <= r || r > 1e12) {
                d[i] = best;
                break;
            }
        }
    }
    return d;
}

SpacingStats spacingStats(const std::vector<double>& d) {
    SpacingStats s;
    if (d.empty()) return s;
    s.mean = std::accumulate(d.begin(), d.end(), 0.0) / double(d.size());
    double var = 0;
    for (double x : d) var += (x - s.mean) * (x - s.mean);
    s.stddev = std::sqrt(var / double(d.size()));
    s.min = *std::min_element(d.begin(), d.end());
    s.max = *std::max_element(d.begin(), d.end());
    return s;
}

}  // namespace surfel::model
