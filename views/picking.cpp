// SPDX-License-Identifier: GPL-3.0-or-later
#include "picking.h"

#include <Eigen/SVD>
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
    // The reference is the front-most of those within twice the third
    // nearest's screen distance (about a dozen), not of the nearest three: a
    // closed surface's front and back layers interleave on screen, and on a
    // sphere of 400 the nearest three were at times all at the back (a crease
    // stroke's point, and so its mark, landed on the far side).
    const double reach2 = 4 * near[std::min<std::size_t>(2, near.size() - 1)].screen2;
    double ref = INFINITY;
    for (std::size_t k = 0; k < near.size() && (k < 3 || near[k].screen2 <= reach2); ++k) ref = std::min(ref, near[k].depth);
    std::erase_if(near, [&](const OnScreen& n) { return std::abs(n.depth - ref) > 2.5 * s.params.r0; });
    return near;
}

}  // namespace

int pickParticle(const model::Snapshot& s, const Camera& c, double x, double y, double radiusPx) {
    // The layer is found among the particles within 40 px (as inferDepth's),
    // not only within the pick radius: on a sphere of 400 seen at 25 px per
    // r0 the front particles near the cursor were at times all just beyond
    // the 10 px, and the back one under it was picked (a Stretch from the top
    // pulled the far side).
    const std::vector<OnScreen> near = frontLayer(s, c, x, y, std::max(radiusPx, 40.0));
    return near.empty() || near.front().screen2 > radiusPx * radiusPx ? -1 : near.front().index;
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
    return surfaceDepth(s, c, x, y, radiusPx).value_or(c.distance);   // nothing near: the focus plane
}

std::optional<double> surfaceDepth(const model::Snapshot& s, const Camera& c, double x, double y, double radiusPx) {
    const std::vector<OnScreen> near = frontLayer(s, c, x, y, radiusPx);
    if (near.empty()) return std::nullopt;
    // The surface through the nearest few on screen, evaluated under the
    // cursor: on a plane the reciprocal of the view depth is affine in the
    // pixel coordinates, so a least-squares fit of 1/depth over the six
    // nearest is exact for any tilt, also at a sheet's edge, where the mean
    // depth of the six (used before, right only when they surround the
    // cursor) put the point up to 0.3 r0 off an oblique sheet. When they lie
    // on a line on screen (a sheet seen edge on) the fit is undetermined and
    // their mean depth is used; the fit is kept within 1 r0 of their depths.
    const std::size_t k = std::min<std::size_t>(6, near.size());
    double sum = 0, lo = INFINITY, hi = -INFINITY;
    for (std::size_t i = 0; i < k; ++i) {
        sum += near[i].depth;
        lo = std::min(lo, near[i].depth);
        hi = std::max(hi, near[i].depth);
    }
    const double mean = sum / double(k);
    if (k < 4) return mean;
    double scale = 0;
    for (std::size_t i = 0; i < k; ++i) scale += near[i].screen2;
    scale = std::sqrt(scale / double(k));
    if (scale <= 0) return mean;
    Eigen::MatrixX3d a(k, 3);
    Eigen::VectorXd b(k);
    for (std::size_t i = 0; i < k; ++i) {
        const Vec3 q = c.project(s.p[near[i].index]);
        a.row(Eigen::Index(i)) << 1, (q.x() - x) / scale, (q.y() - y) / scale;
        b(Eigen::Index(i)) = 1 / near[i].depth;
    }
    const Eigen::JacobiSVD<Eigen::MatrixX3d> svd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::Vector3d sv = svd.singularValues();
    if (sv(2) < 0.1 * sv(0)) return mean;
    const double inverse = svd.solve(b)(0);
    if (!(inverse > 0)) return mean;
    return std::clamp(1 / inverse, lo - s.params.r0, hi + s.params.r0);
}

std::optional<Vec3> surfaceUnder(const model::Snapshot& s, const Camera& c, double x, double y) {
    const std::optional<double> depth = surfaceDepth(s, c, x, y);
    if (!depth) return std::nullopt;
    const Vec3 at = pointAtDepth(c, x, y, *depth);
    const double reach2 = s.params.r0 * s.params.r0;
    for (const Vec3& p : s.p)
        if ((p - at).squaredNorm() <= reach2) return at;
    return std::nullopt;
}

Vec3 pointAtDepth(const Camera& c, double x, double y, double depth) {
    Vec3 o, d;
    c.ray(x, y, o, d);
    // depth is measured along the view axis, not along the ray
    return o + d * (depth / d.dot(c.forward()));
}

}  // namespace surfel::views
