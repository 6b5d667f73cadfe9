// SPDX-License-Identifier: GPL-3.0-or-later
#include "sculpt.h"

#include "analysis.h"
#include "creation.h"
#include "spatial_index.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <unordered_map>
#include <unordered_set>

namespace surfel::model {

namespace {

double distanceToSegment(const Vec3& p, const Vec3& a, const Vec3& b) {
    const Vec3 ab = b - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    return (p - (a + t * ab)).norm();
}

/// How close (r0) particles the knife pushed onto its faces may stay to
/// one another or to the rim already there. Pushed onto a face, the band
/// the blade covers is squeezed into one row; left squeezed (only pairs
/// under 0.5 r0 merged, as before), the row buckled out into the gap as it
/// relaxed: about one sheet cut in 15 re-welded, most left 1-3 strays, and
/// a sphere cut threw 1-7 particles off. Measured with the tool tests: at
/// 0.6 a stray in most sheet cuts, at 0.7 a sphere cut now and then in two
/// pieces, at 0.8 neither in any run.
constexpr double kRimSpacing = 0.8;

/// Removes pushed particles closer than `fraction` r0 to any particle kept,
/// and then those left with fewer than two neighbours within 1.5 r0: where a
/// blade crosses a sheet's edge obliquely it leaves a sliver whose tip is a
/// lone particle on one bond, a hair that joins no triangle of the surface
/// (a stroke at 40 degrees to the rows left one at a corner).
void thinPushed(World& w, const std::vector<int>& pushed, double fraction) {
    ParticleSet& s = w.particles();
    const SpatialIndex index(s.p);
    const double reach = fraction * w.params().r0;
    std::vector<char> isPushed(s.size(), 0), gone(s.size(), 0);
    for (int i : pushed) isPushed[i] = 1;
    std::vector<int> near;
    std::vector<ParticleId> doomed;
    for (int i : pushed) {
        index.within(s.p[i], reach, near);
        for (int j : near) {
            if (j == i || gone[j]) continue;
            // of two pushed, the younger goes; a pushed one gives way to one not pushed
            if (isPushed[j] && s.id[j] > s.id[i]) continue;
            gone[i] = 1;
            doomed.push_back(s.id[i]);
            break;
        }
    }
    const double bond = 1.5 * w.params().r0;
    for (bool changed = true; changed;) {   // a hair removed can leave another
        changed = false;
        for (int i : pushed) {
            if (gone[i]) continue;
            index.within(s.p[i], bond, near);
            const auto bonds = std::count_if(near.begin(), near.end(), [&](int j) { return j != i && !gone[j]; });
            if (bonds >= 2) continue;
            gone[i] = 1;
            doomed.push_back(s.id[i]);
            changed = true;
        }
    }
    for (ParticleId id : doomed) w.remove(id);
}

}  // namespace

int heatRegion(World& w, const Vec3& centre, double radius, double amount) {
    ParticleSet& s = w.particles();
    int n = 0;
    for (int i = 0; i < s.size(); ++i)
        if ((s.p[i] - centre).squaredNorm() <= radius * radius && s.heat[i] < amount) {
            s.heat[i] = amount;
            ++n;
        }
    if (n) w.touch();
    return n;
}

int creaseAlong(World& w, const Vec3& a, const Vec3& b, double radius, bool crease) {
    ParticleSet& s = w.particles();
    int n = 0;
    for (int i = 0; i < s.size(); ++i) {
        if (distanceToSegment(s.p[i], a, b) > radius) continue;
        const std::uint8_t f = crease ? s.flags[i] | ParticleFlag::Unoriented : s.flags[i] & ~ParticleFlag::Unoriented;
        n += f != s.flags[i];
        s.flags[i] = f;
    }
    if (n) w.touch();
    return n;
}

namespace {

/// A blade from a to b holding `viewDir`: its length, the stroke's unit
/// direction t, the normal m of its faces and u, the view direction made
/// orthogonal to the stroke. None for a click or a stroke along the view.
struct BladeFrame {
    double len;
    Vec3 t, m, u;
};
std::optional<BladeFrame> bladeFrame(const Vec3& a, const Vec3& b, const Vec3& viewDir) {
    const Vec3 along = b - a;
    const double len = along.norm();
    Vec3 m = along.cross(viewDir.normalized());
    if (len < 1e-12 || m.norm() < 1e-9 * len) return std::nullopt;
    m.normalize();
    const Vec3 t = along / len;
    return BladeFrame{len, t, m, m.cross(t)};
}

}  // namespace

int knifeCut(World& w, const Vec3& a, const Vec3& b, const Vec3& viewDir, double halfWidth, double depth,
             double heat, std::vector<ParticleId>* pushedOut, double slack) {
    const std::optional<BladeFrame> f = bladeFrame(a, b, viewDir);
    if (!f) return 0;
    const double len = f->len;
    const Vec3 &t = f->t, &m = f->m, &u = f->u;
    ParticleSet& s = w.particles();
    int moved = 0;
    std::vector<int> pushed;
    std::vector<std::pair<ParticleId, Vec3>> by;
    for (int i = 0; i < s.size(); ++i) {
        if (s.has(i, ParticleFlag::Fixed)) continue;
        const Vec3 r = s.p[i] - a;
        const double across = r.dot(m), at = r.dot(t);
        if (std::abs(across) >= halfWidth - slack || at < 0 || at > len || std::abs(r.dot(u)) > depth) continue;
        const Vec3 push = ((across < 0 ? -halfWidth : halfWidth) - across) * m;
        s.p[i] += push;
        s.v[i].setZero();
        s.heat[i] = std::max(s.heat[i], heat);
        pushed.push_back(i);
        by.push_back({s.id[i], push});
        ++moved;
    }
    if (moved) {
        w.touch();
        w.carrySprings(by);   // a held rim is held where the blade put it, or the spring closes the slit
        thinPushed(w, pushed, kRimSpacing);
        if (pushedOut)
            for (const auto& [id, push] : by)
                if (s.indexOf(id) >= 0) pushedOut->push_back(id);
    }
    return moved;
}

int KnifeStroke::cut(World& w, const Vec3& a, const Vec3& b, const Vec3& normal) {
    m_blades.push_back({a, b, normal});
    int moved = 0;
    std::vector<ParticleId> pushed;
    const double creep = kCreep * w.params().r0;
    for (auto blade = m_blades.rbegin(); blade != m_blades.rend(); ++blade)
        moved += knifeCut(w, blade->a, blade->b, blade->normal, m_halfWidth, m_depth, m_heat, &pushed,
                          blade == m_blades.rbegin() ? 0.0 : creep);
    tieRims(w, pushed);
    return moved;
}

void KnifeStroke::tieRims(World& w, const std::vector<ParticleId>& pushed) const {
    const ParticleSet& s = w.particles();
    std::vector<Spring>& ties = w.tethers();
    std::unordered_map<ParticleId, std::size_t> tie;
    for (std::size_t k = 0; k < ties.size(); ++k) tie[ties[k].id] = k;
    std::vector<char> inRim(s.size(), 0);
    const double rim = m_halfWidth + kRimWidth * w.params().r0;
    for (const Blade& blade : m_blades) {
        const std::optional<BladeFrame> f = bladeFrame(blade.a, blade.b, blade.normal);
        if (!f) continue;
        for (int i = 0; i < s.size(); ++i) {
            const Vec3 r = s.p[i] - blade.a;
            const double at = r.dot(f->t);
            inRim[i] |= std::abs(r.dot(f->m)) < rim && at >= 0 && at <= f->len && std::abs(r.dot(f->u)) <= m_depth;
        }
    }
    std::unordered_set<ParticleId> moved(pushed.begin(), pushed.end());
    for (int i = 0; i < s.size(); ++i) {
        if (!inRim[i]) continue;
        if (const auto it = tie.find(s.id[i]); it != tie.end()) {
            if (moved.count(s.id[i])) ties[it->second].anchor = s.p[i];   // pushed out again: held there
            continue;
        }
        tie[s.id[i]] = ties.size();
        ties.push_back({s.id[i], s.p[i], kTieStiffness});
    }
}

std::vector<ParticleId> pieceOf(const World& w, ParticleId seed) {
    const ParticleSet& s = w.particles();
    const int at = s.indexOf(seed);
    if (at < 0) return {};
    std::vector<int> label;
    connectedComponents(s.p, 1.5 * w.params().r0, &label);
    std::vector<ParticleId> out;
    for (int i = 0; i < s.size(); ++i)
        if (label[i] == label[at]) out.push_back(s.id[i]);
    return out;
}

void translate(World& w, const std::vector<ParticleId>& ids, const Vec3& delta) {
    ParticleSet& s = w.particles();
    std::vector<std::pair<ParticleId, Vec3>> by;
    for (ParticleId id : ids) {
        const int k = s.indexOf(id);
        if (k < 0) continue;
        s.p[k] += delta;
        s.v[k].setZero();
        by.push_back({id, delta});
    }
    w.carrySprings(by);
    w.touch();
}

namespace {

/// Removes the particles of `mine` that lie within `gap` of a particle not
/// of it: where a carried piece overlaps the surface it is welded to, that
/// surface stays and the piece gives way. Returns how many went.
int giveWay(World& w, const std::unordered_set<ParticleId>& mine, double gap) {
    const ParticleSet& s = w.particles();
    std::vector<Vec3> others;
    for (int i = 0; i < s.size(); ++i)
        if (!mine.count(s.id[i])) others.push_back(s.p[i]);
    if (others.empty()) return 0;
    const SpatialIndex index(others);
    std::vector<ParticleId> doomed;
    for (int i = 0; i < s.size(); ++i)
        if (mine.count(s.id[i]) && !s.has(i, ParticleFlag::Fixed) && index.anyWithin(s.p[i], gap, nullptr, 0))
            doomed.push_back(s.id[i]);
    for (ParticleId id : doomed) w.remove(id);
    return int(doomed.size());
}

}  // namespace

int weldSeam(World& w, const std::vector<ParticleId>& piece) {
    ParticleSet& s = w.particles();
    const std::unordered_set<ParticleId> mine(piece.begin(), piece.end());
    const SpatialIndex index(s.p);
    const double reach = 1.5 * w.params().r0;
    std::vector<int> near;
    int agree = 0, disagree = 0;
    for (ParticleId id : piece) {
        const int i = s.indexOf(id);
        if (i < 0) continue;
        index.within(s.p[i], reach, near);
        for (int j : near) {
            if (mine.count(s.id[j])) continue;
            (s.normal(i).dot(s.normal(j)) < 0 ? disagree : agree) += 1;
        }
    }
    int flipped = 0;
    if (disagree > agree) {
        // a half turn about the frame's x axis: normal reversed, tangent plane kept
        const Quat half(0, 1, 0, 0);
        for (ParticleId id : piece) {
            const int i = s.indexOf(id);
            if (i < 0) continue;
            s.q[i] = (s.q[i] * half).normalized();
            ++flipped;
        }
    }
    giveWay(w, mine, kWeldGap * w.params().r0);
    removeCrowded(w, 0.5);
    w.touch();
    return flipped;
}

int pull(World& w, ParticleId centre, const Vec3& delta, double radius, std::vector<std::pair<ParticleId, Vec3>>* moved) {
    ParticleSet& s = w.particles();
    const int c = s.indexOf(centre);
    if (c < 0) return 0;
    const Vec3 at = s.p[c];
    int n = 0;
    std::vector<std::pair<ParticleId, Vec3>> by;
    // distance across the pull, not along it: as the grabbed particle rises
    // its neighbours keep their weights, so the pull makes a smooth bump
    const Vec3 dir = delta.norm() > 0 ? Vec3(delta.normalized()) : Vec3::Zero();
    for (int i = 0; i < s.size(); ++i) {
        Vec3 r = s.p[i] - at;
        r -= r.dot(dir) * dir;
        const double dist = r.norm();
        if (dist >= radius || (i != c && s.has(i, ParticleFlag::Fixed))) continue;   // the grabbed one may be held
        // f = (1 - (d/R)^2)^2: flat at the grabbed particle, so the bump has
        // no cone tip, and zero with zero slope at the rim
        const double u = dist / radius, x = 1 - u * u, fall = x * x;
        // the frame tilts with the surface: the slope of the normal part of
        // the displacement, (delta . n) f'(d), along the radial direction
        const Vec3 normal = s.normal(i);
        Vec3 radial = s.p[i] - at;
        radial -= radial.dot(normal) * normal;
        if (radial.norm() > 1e-9 * radius) {
            const double slope = delta.dot(normal) * (-4 * u * x / radius);
            const Vec3 tilted = (normal - slope * radial.normalized()).normalized();
            s.q[i] = (Quat::FromTwoVectors(normal, tilted) * s.q[i]).normalized();
        }
        s.p[i] += fall * delta;
        s.v[i].setZero();
        by.push_back({s.id[i], fall * delta});
        ++n;
    }
    w.carrySprings(by);   // a spring on a pulled particle (an earlier pull's hold) goes with it
    if (moved) moved->insert(moved->end(), by.begin(), by.end());
    // moves only: the neighbour list stays until a particle passes its skin
    // (a stroke pulls at every pointer event; an edit before every step that
    // rebuilt the list held a 100,000-particle sheet to 36 steps a second,
    // against 62 with the list kept)
    w.moved();
    return n;
}

}  // namespace surfel::model
