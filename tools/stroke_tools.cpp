// SPDX-License-Identifier: GPL-3.0-or-later
// The brush strokes: press, moves and release become one undo step of
// segments along the surface under the pointer. Cut (a hot knife), Crease
// (marks a fold) and Heat (a brush).
#include "stroke_tools.h"

#include "model/sculpt.h"
#include "tool_helpers.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

namespace surfel::tools {

namespace {

using model::Vec3;
using model::World;
using namespace helpers;

/// The surface's tangent plane at a point of it: the mean normal there,
/// turned to face the viewer; the view direction where there is none.
TangentPlane tangentPlaneAt(const model::Snapshot& s, const Vec3& at, const Vec3& view) {
    const Vec3 n = meanNormalNear(s, at, -view);
    return {at, n.isZero() ? Vec3(-view) : n};
}

/// Base of the brush strokes: press, moves and release become one undo step
/// of segments from the previous pointer position to the current one, on
/// the surface drawn under the pointer. Where the pointer is off the surface
/// (a stroke begun beside a sheet, or leaving it) the stroke follows the
/// surface's tangent plane where it meets it, so a knife drawn across a
/// sheet from outside enters at its edge, in its plane. Before the stroke
/// first meets the surface its points wait (it meets it also where the
/// pointer passed over it between two events); a stroke that never meets
/// it does nothing.
class StrokeTool : public Tool {
public:
    void press(ToolContext& c, const Pointer& p) override {
        m_active = true;
        m_onSurface = false;
        m_waiting.clear();
        c.beginStroke(label());
        begin(c);
        add(c, p);
    }
    void move(ToolContext& c, const Pointer& p) override {
        if (m_active) add(c, p);
    }
    void release(ToolContext& c, const Pointer& p) override {
        if (!m_active) return;
        add(c, p);
        end(c);
        c.endStroke();
        m_active = false;
    }
    bool dragging() const override { return m_active; }
    void cancel(ToolContext& c) override {
        if (m_active) c.cancelStroke();
        m_active = false;
    }

protected:
    /// A new stroke begins (before its first segment), or ends (after its last).
    virtual void begin(ToolContext&) {}
    virtual void end(ToolContext&) {}
    virtual void segment(ToolContext& c, const Vec3& from, const Vec3& to, const Pointer& p) = 0;

private:
    void add(ToolContext& c, const Pointer& p) {
        const model::SnapshotPtr s = c.snapshot();
        std::optional<Vec3> under = s ? c.surfaceUnder(*s, p.x, p.y) : std::nullopt;
        if (m_onSurface && under && throughAHole(c, *s, p, *under)) under.reset();
        if (!m_onSurface) {
            if (under) {
                meet(c, *s, p, *under);
                return;
            }
            // a stroke fast enough to cross the surface between two events:
            // it meets it where the pointer first passed over it, and runs on
            // over it as the pointer did
            const std::vector<std::pair<Pointer, Vec3>> over =
                s && !m_waiting.empty() ? passedOver(c, *s, m_waiting.back(), p) : std::vector<std::pair<Pointer, Vec3>>{};
            if (over.empty()) {
                m_waiting.push_back(p);
                return;
            }
            meet(c, *s, over.front().first, over.front().second);
            for (std::size_t k = 1; k < over.size(); ++k) {
                m_plane = tangentPlaneAt(*s, over[k].second, c.viewDirection());
                segment(c, m_last, over[k].second, over[k].first);
                m_last = over[k].second;
            }
        }
        if (under) m_plane = tangentPlaneAt(*s, *under, c.viewDirection());
        const Vec3 now = under ? *under : onPlane(c, p, m_plane);
        segment(c, m_last, now, p);
        m_last = now;
    }
    /// Whether the pointer's ray passed through a hole in the surface the
    /// stroke runs on to a layer behind it: the point under the pointer lies
    /// deeper than the stroke's tangent plane goes on, and the plane's point
    /// there has that surface all round it. A knife's slit opens ahead of a
    /// slow pointer, and a segment on to the layer behind runs through the
    /// body: a knife stroke over CGAL's kitten dived 23 r0 to its far side
    /// and cut a second hole there. Over a hole the stroke follows the plane,
    /// as off its surface. A layer nearer than the plane (an occluding part)
    /// and one behind the surface's edge are what the user sees under the
    /// pointer, and the stroke goes on there.
    bool throughAHole(ToolContext& c, const model::Snapshot& s, const Pointer& p, const Vec3& under) const {
        const double r0 = s.params.r0;
        const Vec3 ahead = onPlane(c, p, m_plane);
        // a step along a surface curved to radius R leaves its tangent plane
        // by step^2 / 2R, within the step itself wherever R is over half of it
        const double reach = std::max(kLayerGap * r0, (ahead - m_last).norm());
        return c.depthOf(under) - c.depthOf(ahead) > reach && surrounded(s, m_plane.normal, ahead, kHoleReach * r0);
    }
    /// Whether particles near the plane through `at` (normal `n`) lie all
    /// round it within `radius`: the directions to them leave no gap of a
    /// half turn or more. Inside a hole or at a slit's tip they do; beyond
    /// the surface's edge they lie on one side.
    static bool surrounded(const model::Snapshot& s, const Vec3& n, const Vec3& at, double radius) {
        const Vec3 u = n.unitOrthogonal(), v = n.cross(u);
        std::vector<double> angles;
        for (const Vec3& q : s.p) {
            const Vec3 d = q - at;
            if (d.squaredNorm() > radius * radius || std::abs(d.dot(n)) > s.params.r0) continue;
            angles.push_back(std::atan2(d.dot(v), d.dot(u)));
        }
        if (angles.size() < 3) return false;
        std::sort(angles.begin(), angles.end());
        double widest = angles.front() + 2 * M_PI - angles.back();
        for (std::size_t k = 1; k < angles.size(); ++k) widest = std::max(widest, angles[k] - angles[k - 1]);
        return widest < M_PI;
    }
    /// The stroke first meets the surface at `point`, under the pointer at
    /// `at`: what was drawn before, on the surface's tangent plane there,
    /// then on to the point.
    void meet(ToolContext& c, const model::Snapshot& s, const Pointer& at, const Vec3& point) {
        m_onSurface = true;
        m_plane = tangentPlaneAt(s, point, c.viewDirection());
        m_last = m_waiting.empty() ? point : onPlane(c, m_waiting.front(), m_plane);
        segment(c, m_last, m_last, m_waiting.empty() ? at : m_waiting.front());
        for (std::size_t k = 1; k < m_waiting.size(); ++k) {
            const Vec3 q = onPlane(c, m_waiting[k], m_plane);
            segment(c, m_last, q, m_waiting[k]);
            m_last = q;
        }
        m_waiting.clear();
        segment(c, m_last, point, at);
        m_last = point;
    }
    /// Where the pointer, moved straight from `a` to `b` on the screen,
    /// passed over the surface (every kProbe pixels). Drawn fast, a stroke's
    /// events may all lie off the surface: a flick across a sheet came as a
    /// press beside it and one move past its other side, and cut nothing.
    static std::vector<std::pair<Pointer, Vec3>> passedOver(ToolContext& c, const model::Snapshot& s, const Pointer& a,
                                                            const Pointer& b) {
        std::vector<std::pair<Pointer, Vec3>> over;
        const int samples = int(std::ceil(std::hypot(b.x - a.x, b.y - a.y) / kProbe));
        for (int k = 1; k < samples; ++k) {
            Pointer q = b;
            q.x = a.x + (b.x - a.x) * k / samples;
            q.y = a.y + (b.y - a.y) * k / samples;
            const std::optional<Vec3> at = c.surfaceUnder(s, q.x, q.y);
            if (at && onTheSurface(s, *at)) over.push_back({q, *at});
        }
        return over;
    }
    /// Within half a spacing of a particle: over the surface itself. Passing
    /// beside a sheet seen from the orbit, the pointer's ray came within r0
    /// of its edge particles half r0 above the sheet and 0.85 r0 aside, and a
    /// stroke met the sheet there, kinked at its entry.
    static bool onTheSurface(const model::Snapshot& s, const Vec3& at) {
        const double near = 0.5 * s.params.r0;
        return std::any_of(s.p.begin(), s.p.end(), [&](const Vec3& p) { return (p - at).squaredNorm() < near * near; });
    }
    static constexpr double kProbe = 3;   // pixels
    static constexpr double kLayerGap = 2;    // (r0) how far behind the stroke's plane a layer is another
    static constexpr double kHoleReach = 4;   // (r0) how far round a point a hole's rim is looked for

    Vec3 m_last = Vec3::Zero();
    TangentPlane m_plane;
    std::vector<Pointer> m_waiting;   ///< pointer positions before the stroke met the surface
    bool m_active = false, m_onSurface = false;
};

/// Paints heat: the region becomes deformable (and, under heat gating, the
/// only part that moves and grows).
class HeatTool final : public StrokeTool {
public:
    HeatTool() { m_params = {number("radius", "radius (r0)", 2, 0.2, 50, 0.5), number("amount", "heat", 1, 0, 3, 0.1)}; }
    QString name() const override { return "heat"; }
    QString label() const override { return "Heat"; }

protected:
    void segment(ToolContext& c, const Vec3&, const Vec3& to, const Pointer&) override {
        c.edit([to, r = param("radius") * r0Of(c), h = param("amount")](World& w) { model::heatRegion(w, to, r, h); });
    }
};

/// Marks the particles along the stroke unoriented (Shift: oriented again).
class CreaseTool final : public StrokeTool {
public:
    CreaseTool() { m_params = {number("width", "half width (r0)", 0.6, 0.1, 10, 0.1)}; }
    QString name() const override { return "crease"; }
    QString label() const override { return "Crease"; }

protected:
    void segment(ToolContext& c, const Vec3& from, const Vec3& to, const Pointer& p) override {
        c.edit([from, to, r = param("width") * r0Of(c), on = !p.shift](World& w) { model::creaseAlong(w, from, to, r, on); });
    }
};

/// The normal of the surface along the segment ab: the mean of the frames'
/// normals within 1.5 r0 of it, each turned to face the viewer (so the two
/// sides of a fold do not cancel); the view direction where there are none.
Vec3 surfaceNormalAlong(const World& w, const Vec3& a, const Vec3& b, const Vec3& view) {
    const model::ParticleSet& s = w.particles();
    const double reach = 1.5 * w.params().r0;
    const Vec3 ab = b - a;
    Vec3 sum = Vec3::Zero();
    for (int i = 0; i < s.size(); ++i) {
        if (s.has(i, model::ParticleFlag::Unoriented)) continue;   // a crease has no normal
        const double t = ab.squaredNorm() > 0 ? std::clamp((s.p[i] - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
        if ((s.p[i] - a - t * ab).norm() > reach) continue;
        const Vec3 n = s.normal(i);
        sum += n.dot(view) > 0 ? Vec3(-n) : n;
    }
    return sum.norm() > 1e-9 ? Vec3(sum.normalized()) : view;
}

/// A hot knife: the stroke's blade pushes the surface apart and warms it.
class CutTool final : public StrokeTool {
public:
    CutTool() {
        m_params = {number("width", "half width (r0)", 1.4, 0.3, 10, 0.1), number("heat", "heat", 1, 0, 3, 0.1),
                    number("depth", "depth (r0)", 3, 0.5, 50, 0.5)};
    }
    QString name() const override { return "cut"; }
    QString label() const override { return "Cut"; }

protected:
    void begin(ToolContext& c) override {
        const double r0 = r0Of(c);
        // touched only by the stroke's edits, on the solver thread
        m_knife = std::make_shared<model::KnifeStroke>(param("width") * r0, param("depth") * r0, param("heat"));
        c.edit([](World& w) { w.clearTethers(); });   // an earlier stroke's, fading
    }
    /// The knife tied what it pushed while the stroke was drawn; now the
    /// slit runs its whole length, its rims beyond each other's reach, and
    /// the ties let go over kFadeSteps.
    void end(ToolContext& c) override {
        c.edit([](World& w) { w.fadeTethers(kFadeSteps); });
    }
    void segment(ToolContext& c, const Vec3& from, const Vec3& to, const Pointer&) override {
        if ((to - from).norm() < 1e-9) return;
        // The blade stands on the surface: it holds the stroke and the
        // surface's normal under it, not the view direction. Seen obliquely,
        // a blade along the view lies almost flat on a sheet and pushes its
        // particles out of it instead of apart (from an orbited view, 26
        // degrees above the sheet, the sheet was left whole); seen from
        // straight above the two blades are the same.
        c.edit([from, to, view = c.viewDirection(), knife = m_knife](World& world) {
            knife->cut(world, from, to, surfaceNormalAlong(world, from, to, view));
        });
    }

private:
    static constexpr std::uint64_t kFadeSteps = 200;
    std::shared_ptr<model::KnifeStroke> m_knife;
};

}  // namespace

std::unique_ptr<Tool> makeCutTool() { return std::make_unique<CutTool>(); }
std::unique_ptr<Tool> makeCreaseTool() { return std::make_unique<CreaseTool>(); }
std::unique_ptr<Tool> makeHeatTool() { return std::make_unique<HeatTool>(); }

}  // namespace surfel::tools
