// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Small helpers the tool files share (not part of the tool interface).
#include "tool.h"

namespace surfel::tools::helpers {

inline ToolParam number(const QString& key, const QString& label, double value, double lo, double hi, double step) {
    return {key, label, value, lo, hi, step, {}};
}

inline ToolParam choice(const QString& key, const QString& label, const QStringList& choices, int value = 0) {
    return {key, label, double(value), 0, double(choices.size() - 1), 1, choices};
}

/// The point under the pointer on the surface (depth from nearby particles).
inline Vec3 surfacePoint(const ToolContext& c, const Pointer& p) {
    const model::SnapshotPtr s = c.snapshot();
    return c.surfacePoint(s.get(), p.x, p.y);
}

inline double r0Of(const ToolContext& c) {
    const model::SnapshotPtr s = c.snapshot();
    return s ? s->params.r0 : 1.0;
}

/// A plane a tool carries the pointer in: for a stroke off the surface the
/// tangent plane where it last met it, for a carried piece its own plane.
struct TangentPlane {
    model::Vec3 point = model::Vec3::Zero(), normal = model::Vec3::UnitZ();
};

/// The mean of the oriented frames' normals within 1.5 r0 of `at`, each
/// turned to `side` (so the two sides of a fold do not cancel); zero where
/// none is oriented.
inline model::Vec3 meanNormalNear(const model::Snapshot& s, const model::Vec3& at, const model::Vec3& side) {
    const double reach = 1.5 * s.params.r0;
    model::Vec3 sum = model::Vec3::Zero();
    for (int i = 0; i < s.size(); ++i) {
        if ((s.flags[i] & model::ParticleFlag::Unoriented) || (s.p[i] - at).squaredNorm() > reach * reach) continue;
        const model::Vec3 n = s.q[i] * model::Vec3::UnitZ();
        sum += n.dot(side) < 0 ? model::Vec3(-n) : n;
    }
    return sum.norm() > 1e-9 ? model::Vec3(sum.normalized()) : model::Vec3::Zero();
}

/// Where the pointer's ray meets the plane; where it meets it too obliquely
/// (beyond a sphere's outline the tangent plane runs almost along the view)
/// or far beyond where the pointer is drawn, the point under the pointer at
/// the plane's point's depth.
inline model::Vec3 onPlane(const ToolContext& c, const Pointer& p, const TangentPlane& plane) {
    const model::Vec3 flat = c.pointAtDepth(p.x, p.y, c.depthOf(plane.point));
    const ToolContext::Ray r = c.ray(p.x, p.y);
    const double facing = plane.normal.dot(r.direction);
    if (std::abs(facing) < 0.2) return flat;
    const double t = plane.normal.dot(plane.point - r.origin) / facing;
    const model::Vec3 hit = r.origin + t * r.direction;
    if (t < r.nearT || t > r.farT || (hit - plane.point).norm() > 3 * (flat - plane.point).norm()) return flat;
    return hit;
}

}  // namespace surfel::tools::helpers
