// SPDX-License-Identifier: GPL-3.0-or-later
#include "adaptive_spacing.h"

#include "creation.h"
#include "spatial_index.h"

#include <algorithm>
#include <cmath>

namespace surfel::model {

double maxSpacingScale(const World& w) {
    const auto& s = w.particles().scale;
    if (!w.params().adaptiveSpacing || s.empty()) return 1;
    return *std::max_element(s.begin(), s.end());
}

std::vector<double> estimateCurvature(const World& w) {
    const ParticleSet& s = w.particles();
    const double r0 = w.params().r0;
    const SpatialIndex index(s.p);
    std::vector<double> kappa(s.size(), 0.0);
    std::vector<int> near;
    for (int i = 0; i < s.size(); ++i) {
        if (s.has(i, ParticleFlag::Unoriented)) continue;
        index.within(s.p[i], 1.5 * r0 * spacingScale(w, i), near);
        const Vec3 ni = s.normal(i);
        for (int j : near) {
            if (j == i || s.has(j, ParticleFlag::Unoriented)) continue;
            const Vec3 r = s.p[j] - s.p[i];
            const double d2 = r.squaredNorm();
            if (d2 < 1e-12 * r0 * r0) continue;
            kappa[i] = std::max(kappa[i], std::abs((s.normal(j) - ni).dot(r)) / d2);
        }
    }
    return kappa;
}

double targetScale(double kappa, const Params& p) {
    const SpacingRule& rule = p.spacingRule;
    if (!(kappa > 0)) return rule.maxScale;
    const double h = std::sqrt(8 * rule.tolerance * p.r0 / kappa);
    return std::clamp(h / p.r0, rule.minScale, rule.maxScale);
}

namespace {

/// Grades the targets: t_i <= t_j + grading * |p_i - p_j| / r0 for the
/// neighbours j within 1.5 of i's spacing, by Gauss-Seidel sweeps until
/// nothing changes (a fine target spreads one neighbour ring or more a sweep).
void grade(const World& w, std::vector<double>& target) {
    const ParticleSet& s = w.particles();
    const Params& p = w.params();
    const SpatialIndex index(s.p);
    std::vector<std::vector<int>> near(s.size());
    for (int i = 0; i < s.size(); ++i) index.within(s.p[i], 1.5 * p.r0 * spacingScale(w, i), near[i]);
    for (int sweep = 0; sweep < 64; ++sweep) {
        bool changed = false;
        for (int i = 0; i < s.size(); ++i)
            for (int j : near[i]) {
                const double bound = target[j] + p.spacingRule.grading * (s.p[i] - s.p[j]).norm() / p.r0;
                if (bound < target[i]) {
                    target[i] = bound;
                    changed = true;
                }
            }
        if (!changed) break;
    }
}

}  // namespace

SpacingUpdate adaptSpacing(World& w, std::size_t limit) {
    SpacingUpdate out;
    if (!w.params().adaptiveSpacing || w.particles().empty()) return out;
    const Params& p = w.params();
    ParticleSet& s = w.particles();
    const std::vector<double> kappa = estimateCurvature(w);
    std::vector<double> target(s.size());
    for (int i = 0; i < s.size(); ++i) target[i] = targetScale(kappa[i], p);
    grade(w, target);

    for (int i = 0; i < s.size(); ++i) {
        const double before = s.scale[i];
        s.scale[i] = std::clamp(before + p.spacingRule.rate * (target[i] - before), p.spacingRule.minScale,
                                p.spacingRule.maxScale);
        const double change = std::abs(s.scale[i] - before) / before;
        out.largestChange = std::max(out.largestChange, change);
        if (change > 1e-3 && s.has(i, ParticleFlag::Asleep)) {   // its forces changed: it must move again
            s.flags[i] &= ~ParticleFlag::Asleep;
            s.calm[i] = 0;
        }
    }
    out.removed = removeCrowded(w, p.spacingRule.crowd);
    const double minHeat = p.heatGating ? p.coldBelow : -1;
    GrowRule growth = p.growRule;
    growth.thetaMin = p.spacingRule.growGap;
    out.created = int(grow(w, growth, minHeat, {}, limit).size());
    if (out.largestChange > 1e-3 && out.removed == 0 && out.created == 0) w.touch();   // forces changed
    const auto [lo, hi] = std::minmax_element(s.scale.begin(), s.scale.end());
    if (lo != s.scale.end()) {
        out.minScale = *lo;
        out.maxScale = *hi;
    }
    return out;
}

}  // namespace surfel::model
