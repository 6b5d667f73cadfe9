// SPDX-License-Identifier: GPL-3.0-or-later
#include "picking.h"

#include <algorithm>
#include <cmath>

namespace surfel::views {

namespace {

struct OnScreen {
    int index;
    double screen2, depth;
};

/// Particles projecting within radiusPx of (x, y), sorted by screen distance,
/// in the layer of the front-most of the nearest few: a sheet behind must not
/// interfere, but an oblique sheet spans several r0 of depth over the radius,
/// so the layer is a band of 2.5 r0 around that particle, not around the
/// front-most of all.
std::vector<OnScreen> frontLayer(const model::Snapshot& s, const Camera& c, double x, double y, double radiusPx) {
    std::vector<OnScreen> near;
    for (int i = 0; i < s.size(); ++i) {
        const Vec3 q = c.project(s.p[i]);
        const double d2 = (q.x() - x) * (q.x() - x) + (q.y() - y) * (q.y() - y);
        if (q.z() > 0 && d2 <= radiusPx * radiusPx) near.push_back({i, d2, q.z()});
    }
    if (near.empty()) return near;
    std::sort(near.begin(), near.end(), [](const OnScreen& a, const OnScreen& b) { return a.screen2 < b.screen2; });
    double ref = INFINITY;
    for (std::size_t k = 0; k < near.size() && k < 3; ++k) ref = std::min(ref, near[k].depth);
    std::erase_if(near, [&](const OnScreen& n) { return std::abs(n.depth - ref) > 2.5 * s.r0; });
    return near;
}

}  // namespace

int pickParticle(const model::Snapshot& s, const Camera& c, double x, double y, double radiusPx) {
    const std::vector<OnScreen> near = frontLayer(s, c, x, y, radiusPx);
    return near.empty() ? -1 : near.front().index;
}

std::vector<int> particlesInRect(const model::Snapshot& s, const Camera& c, double x0, double y0, double x1, double y1) {
    if (x0 > x1) std::swap(x0, x1);
    if (y0 > y1) std::swap(y0, y1);
    std::vector<int> out;
    for (int i = 0; i < s.size(); ++i) {
        const Vec3 q = c.project(s.p[i]);
        if (q.z() > 0 && q.x() >= x0 && q.x() <= x1 && q.y() >= y0 && q.y() <= y1) out.push_back(i);
    }
    return out;
}

double inferDepth(const model::Snapshot& s, const Camera& c, double x, double y, double radiusPx) {
    const std::vector<OnScreen> near = frontLayer(s, c, x, y, radiusPx);
    if (near.empty()) return c.distance;   // nothing near: the focus plane
    // the mean depth of the nearest few on screen: on a surface they surround
    // the cursor, so a tilt cancels to first order
    const std::size_t k = std::min<std::size_t>(6, near.size());
    double sum = 0;
    for (std::size_t i = 0; i < k; ++i) sum += near[i].depth;
    return sum / double(k);
}

Vec3 pointAtDepth(const Camera& c, double x, double y, double depth) {
    Vec3 o, d;
    c.ray(x, y, o, d);
    // depth is measured along the view axis, not along the ray
    return o + d * (depth / d.dot(c.forward()));
}

}  // namespace surfel::views
