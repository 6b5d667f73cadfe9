// SPDX-License-Identifier: GPL-3.0-or-later
#include "creation.h"

#include "adaptive_spacing.h"
#include "spatial_index.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace surfel::model {

namespace {

constexpr double kDeg = 180 / std::numbers::pi;

/// Particles already there plus those added during a pass.
class Occupancy {
public:
    Occupancy(const std::vector<Vec3>& p, double radius) : m_index(p), m_added(radius) {}
    bool empty(const Vec3& at, double radius) const {
        return !m_index.anyWithin(at, radius, nullptr, 0) && !m_added.anyWithin(at, radius);
    }
    void add(const Vec3& at) { m_added.add(at); }

private:
    SpatialIndex m_index;
    PointGrid m_added;
};

ParticleId addLike(World& w, int parent, const Vec3& at, const Quat& q, const Vec3& v) {
    ParticleInit init = w.particles().get(parent);
    init.p = at;
    init.q = q;
    init.v = v;
    init.omega.setZero();
    init.flags &= ~ParticleFlag::Fixed;
    return w.particles().add(init);
}

}  // namespace

// Distances are in units of the local spacing: r0 times the pair's (or the
// particle's) spacing factor, 1 without adaptive spacing.
std::vector<ParticleId> stretch(World& w, const StretchRule& rule, double minHeat, const PlacementFilter& accept,
                                std::size_t limit, const Ball* region) {
    const double base = w.params().r0, most = maxSpacingScale(w);
    ParticleSet& s = w.particles();
    // what the pass looks at: every particle, or those a pair with its
    // midpoint in the region can involve, with their neighbours within the
    // emptiness radius of such a midpoint
    // (no copy of the positions for a pass over the world: the step runs it)
    std::vector<int> look;
    std::vector<Vec3> local;
    if (region) {
        const double reach = region->radius + (0.5 * rule.dMax + rule.rEmpty) * base * most;
        for (int i = 0; i < s.size(); ++i)
            if ((s.p[i] - region->centre).squaredNorm() <= reach * reach) {
                look.push_back(i);
                local.push_back(s.p[i]);
            }
    }
    const std::vector<Vec3>& at = region ? local : s.p;
    const int count = int(at.size());
    Occupancy occ(at, rule.rEmpty * base * most);
    const SpatialIndex index(at);
    std::vector<ParticleId> created;
    std::vector<int> near;
    for (int a = 0; a < count && created.size() < limit; ++a) {
        const int i = region ? look[a] : a;
        if (s.heat[i] < minHeat) continue;
        index.within(at[a], rule.dMax * base * most, near);
        if (region)
            for (int& b : near) b = look[b];
        std::sort(near.begin(), near.end());
        for (int j : near) {
            if (j <= i || s.heat[j] < minHeat) continue;
            const double r0 = base * 0.5 * (spacingScale(w, i) + spacingScale(w, j));
            const Vec3 r = s.p[j] - s.p[i];
            const double d = r.norm();
            if (d < rule.dMin * r0 || d > rule.dMax * r0) continue;
            if (region && (0.5 * (s.p[i] + s.p[j]) - region->centre).squaredNorm() > region->radius * region->radius) continue;
            // one sheet: normals agree and the chord lies in i's tangent plane
            // (the mean normal instead let through pairs that tear the Figure 8 tent)
            const Vec3 ni = s.normal(i), nj = s.normal(j), rh = r / d;
            if (ni.dot(nj) < rule.minNormalCos || std::abs(ni.dot(rh)) > rule.maxChordCos) continue;
            // the parents count too: a pair closer than 2 rEmpty never qualifies,
            // which keeps a child at least rEmpty from everyone (no runaway)
            Vec3 mid = 0.5 * (s.p[i] + s.p[j]);
            if (!occ.empty(mid, rule.rEmpty * r0)) continue;
            Quat qj = s.q[j];
            if (s.q[i].dot(qj) < 0) qj.coeffs() = -qj.coeffs();   // the short way round
            Quat q = s.q[i].slerp(0.5, qj).normalized();
            if (accept) {
                Vec3 n = q * Vec3::UnitZ();
                const Vec3 before = n;
                if (!accept(mid, n)) continue;
                q = (Quat::FromTwoVectors(before, n) * q).normalized();
                if (!occ.empty(mid, rule.rEmpty * r0)) continue;
            }
            created.push_back(addLike(w, i, mid, q, 0.5 * (s.v[i] + s.v[j])));
            occ.add(mid);
            if (created.size() >= limit) break;
        }
    }
    if (!created.empty()) w.touch();
    return created;
}

std::vector<double> neighbourGaps(const World& w, int i, double immediate) {
    const ParticleSet& s = w.particles();
    const double r0 = w.params().r0;
    const Vec3 t1 = s.q[i] * Vec3::UnitX(), t2 = s.q[i] * Vec3::UnitY();
    std::vector<double> angles;
    for (int j = 0; j < s.size(); ++j) {
        if (j == i) continue;
        const Vec3 r = s.p[j] - s.p[i];
        if (r.squaredNorm() < immediate * immediate * r0 * r0) angles.push_back(std::atan2(r.dot(t2), r.dot(t1)) * kDeg);
    }
    std::sort(angles.begin(), angles.end());
    std::vector<double> gaps;
    for (std::size_t k = 0; k < angles.size(); ++k)
        gaps.push_back(k + 1 < angles.size() ? angles[k + 1] - angles[k] : angles[0] + 360 - angles[k]);
    return gaps;
}

std::vector<ParticleId> grow(World& w, const GrowRule& rule, double minHeat, const PlacementFilter& accept,
                             std::size_t limit) {
    const double base = w.params().r0;
    ParticleSet& s = w.particles();
    const int n = s.size();
    Occupancy occ(s.p, rule.rEmpty * base * maxSpacingScale(w));
    const SpatialIndex index(s.p);
    std::vector<ParticleId> created;
    std::vector<int> near;
    for (int i = 0; i < n && created.size() < limit; ++i) {
        if (s.has(i, ParticleFlag::Unoriented) || s.heat[i] < minHeat) continue;   // no plane, or cold
        const double r0 = base * spacingScale(w, i);
        const Vec3 t1 = s.q[i] * Vec3::UnitX(), t2 = s.q[i] * Vec3::UnitY();
        index.within(s.p[i], rule.immediate * r0, near);
        std::vector<double> angles;
        for (int j : near)
            if (j != i) {
                const Vec3 r = s.p[j] - s.p[i];
                angles.push_back(std::atan2(r.dot(t2), r.dot(t1)) * kDeg);
            }
        const int count = int(angles.size());
        if (count < rule.nMin || count >= rule.nMax) continue;
        std::vector<double> candidates;   // angles (degrees) of new particles
        if (count == 0) {
            candidates.push_back(0);   // isolated: one along t1
        } else {
            std::sort(angles.begin(), angles.end());
            for (int k = 0; k < count; ++k) {
                const double from = angles[k], gap = k + 1 < count ? angles[k + 1] - from : angles[0] + 360 - from;
                if (gap < rule.thetaMin || gap > rule.thetaMax) continue;
                const int m = std::max(1, int(std::lround(gap / 60)) - 1);
                for (int c = 1; c <= m; ++c) candidates.push_back(from + c * gap / (m + 1));
            }
        }
        for (double deg : candidates) {
            const double a = deg / kDeg;
            Vec3 at = s.p[i] + r0 * (std::cos(a) * t1 + std::sin(a) * t2);
            Quat q = s.q[i];
            if (accept) {
                Vec3 n = s.normal(i);
                if (!accept(at, n)) continue;
                q = (Quat::FromTwoVectors(s.normal(i), n) * q).normalized();
            }
            if (!occ.empty(at, rule.rEmpty * r0)) continue;
            created.push_back(addLike(w, i, at, q, s.v[i]));
            occ.add(at);
            if (created.size() >= limit) break;
        }
    }
    if (!created.empty()) w.touch();
    return created;
}

// The younger of each crowded pair goes, unless it is pinned: then the other
// (two pinned particles both stay). World::remove, so sleepers near it wake.
int removeCrowded(World& w, double fraction) {
    ParticleSet& s = w.particles();
    const SpatialIndex index(s.p);
    const double base = fraction * w.params().r0, reach = base * maxSpacingScale(w);
    std::vector<int> near;
    std::vector<ParticleId> doomed;
    std::vector<char> gone(s.size(), 0);
    for (int i = 0; i < s.size(); ++i) {
        if (gone[i]) continue;
        index.within(s.p[i], reach, near);
        for (int j : near) {
            if (j == i || gone[j]) continue;
            const double r = base * 0.5 * (spacingScale(w, i) + spacingScale(w, j));
            if ((s.p[j] - s.p[i]).squaredNorm() >= r * r) continue;
            int drop = s.id[j] > s.id[i] ? j : i;
            if (s.has(drop, ParticleFlag::Fixed)) drop = drop == i ? j : i;
            if (s.has(drop, ParticleFlag::Fixed)) continue;
            gone[drop] = 1;
            doomed.push_back(s.id[drop]);
            if (drop == i) break;
        }
    }
    for (ParticleId id : doomed) w.remove(id);
    return int(doomed.size());
}

}  // namespace surfel::model
