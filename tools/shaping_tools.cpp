// SPDX-License-Identifier: GPL-3.0-or-later
// The shaping tools of paper sections 6.2-7: solids placed and moved by
// direct manipulation and the weld (the brush strokes, cut, crease and
// heat, are in stroke_tools.cpp, the stretch in stretch_tool.cpp). Each
// turns pointer input into edits of the model (model/sculpt.h); a stroke is
// one undo step.
#include "tool.h"

#include "hold.h"
#include "stretch_tool.h"
#include "stroke_tools.h"
#include "tool_helpers.h"
#include "model/analysis.h"
#include "model/sculpt.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <iterator>
#include <numbers>
#include <optional>

namespace surfel::tools {

namespace {

using model::Quat;
using model::Solid;
using model::SolidRole;
using model::SolidShape;
using model::Vec3;
using model::World;
using namespace helpers;

/// The nearest solid the pick ray enters (sphere tracing its signed
/// distance), or 0. A plane counts only over its displayed square.
std::uint32_t pickSolid(const ToolContext& c, const Pointer& p) {
    const model::SnapshotPtr s = c.snapshot();
    if (!s) return 0;
    const ToolContext::Ray ray = c.ray(p.x, p.y);
    const Vec3 &o = ray.origin, &d = ray.direction;
    const double far = ray.farT, eps = 0.01 * s->params.r0;
    std::uint32_t best = 0;
    double bestT = far;
    for (const Solid& so : s->solids) {
        double t = ray.nearT;
        for (int k = 0; k < 256 && t < bestT; ++k) {
            const Vec3 x = o + t * d;
            const double dist = so.signedDistance(x);
            if (dist < eps) {
                const bool onPlane = so.shape != SolidShape::Plane || (so.toLocal(x).head<2>().cwiseAbs().maxCoeff() < 6 * s->params.r0);
                if (onPlane) {
                    bestT = t;
                    best = so.id;
                }
                break;
            }
            t += std::max(dist, eps);
        }
    }
    return best;
}

/// Places solids with a click and moves them by dragging; Ctrl+click removes one.
class SolidTool final : public Tool {
public:
    SolidTool() {
        m_params = {choice("shape", "shape", {"plane", "sphere", "cylinder", "box", "torus"}, 1),
                    choice("role", "role", {"shaper", "attractor", "mover", "eraser"}),
                    number("size", "size (r0)", 2, 0.1, 100, 0.5),
                    number("tube", "tube radius (r0, torus)", 0.7, 0.05, 50, 0.1),
                    number("sweep", "sweep (degrees, torus)", 360, 5, 360, 15),
                    number("heat", "heat", 0, 0, 3, 0.1)};
    }
    QString name() const override { return "solid"; }
    QString label() const override { return "Solid"; }
    // Drag a solid to move it in the view plane; Shift+drag turns it about
    // the view direction by the angle the pointer sweeps round its centre;
    // Ctrl+Shift+drag resizes it by the ratio of the pointer's distances from
    // its centre; Ctrl+click removes it. Each is one undo step. A click on a
    // solid that does not move the pointer only chooses it (no undo step).
    void press(ToolContext& c, const Pointer& p) override {
        const std::uint32_t hit = pickSolid(c, p);
        if (hit && p.ctrl && !p.shift) {
            c.commit("Remove solid", [hit](World& w) { w.removeSolid(hit); });
            return;
        }
        if (hit) {
            *m_chosen = hit;
            const model::SnapshotPtr s = c.snapshot();
            for (const Solid& so : s->solids)
                if (so.id == hit) {
                    m_at = so.position;
                    m_frame = so.frame;
                    m_size = so.size;
                    m_shape = so.shape;
                }
            m_id = hit;
            m_mode = !p.shift ? Drag::Move : p.ctrl ? Drag::Resize : Drag::Turn;
            m_depth = c.depthOf(m_at);
            m_grab = c.pointAtDepth(p.x, p.y, m_depth) - m_at;
            m_pressX = p.x;
            m_pressY = p.y;
            m_started = false;   // the stroke begins when the pointer first moves
            return;
        }
        Solid so = paletteSolid(r0Of(c));
        so.role = SolidRole(int(param("role")));
        so.heat = param("heat");
        so.position = surfacePoint(c, p);
        so.frame = model::frameFromNormal(-c.viewDirection());
        c.commit("Add solid", [so, chosen = m_chosen](World& w) { *chosen = w.addSolid(so); });
    }
    void move(ToolContext& c, const Pointer& p) override {
        if (!m_id) return;
        if (!m_started) {
            if (p.x == m_pressX && p.y == m_pressY) return;
            c.beginStroke(m_mode == Drag::Move ? "Move solid" : m_mode == Drag::Turn ? "Turn solid" : "Resize solid");
            m_started = true;
        }
        const Vec3 from = m_grab, to = c.pointAtDepth(p.x, p.y, m_depth) - m_at;
        const std::uint32_t id = m_id;
        switch (m_mode) {
        case Drag::Move:
            c.edit([id, at = Vec3(m_at + to - from), frame = m_frame](World& w) { w.placeSolid(id, at, frame); });
            break;
        case Drag::Turn: {
            if (from.norm() < 1e-12 || to.norm() < 1e-12) return;   // at the centre the angle is undefined
            const Quat frame = (Quat::FromTwoVectors(from, to) * m_frame).normalized();
            c.edit([id, at = m_at, frame](World& w) { w.placeSolid(id, at, frame); });
            break;
        }
        case Drag::Resize: {
            if (from.norm() < 1e-12) return;
            const double factor = std::clamp(to.norm() / from.norm(), 0.05, 20.0);
            Vec3 size = m_size * factor;
            if (m_shape == SolidShape::Torus) size.z() = m_size.z();   // the sweep is an angle
            c.edit([id, size](World& w) {
                if (Solid* so = w.solid(id)) so->size = size;
            });
            break;
        }
        }
    }
    void release(ToolContext& c, const Pointer& p) override {
        if (!m_id) return;
        move(c, p);
        if (m_started) {
            c.edit([id = m_id](World& w) { w.releaseSolid(id); });   // a mover lets go with the mouse
            c.endStroke();
        }
        m_id = 0;
        m_started = false;
    }
    bool dragging() const override { return m_id != 0; }
    void cancel(ToolContext& c) override {
        if (m_id && m_started) c.cancelStroke();   // the solid's pose and what it held come back with the stroke's start
        m_id = 0;
        m_started = false;
    }
    bool choosesSolids() const override { return true; }
    std::uint32_t chosenSolid() const override { return *m_chosen; }
    void chooseSolid(std::uint32_t id) override { *m_chosen = id; }

private:
    /// The palette's shape and its sizes in model units. The choice's index
    /// is the palette's order, not the enum's (meshes come from File ›
    /// Import Solid). Size is the radius (the half width of a box, the
    /// centre circle's radius of a torus); a cylinder is twice as long as wide.
    Solid paletteSolid(double r0) const {
        static constexpr SolidShape kShapes[] = {SolidShape::Plane, SolidShape::Sphere, SolidShape::Cylinder, SolidShape::Box,
                                                 SolidShape::Torus};
        Solid so;
        so.shape = kShapes[std::clamp(int(param("shape")), 0, int(std::size(kShapes)) - 1)];
        const double size = param("size") * r0;
        switch (so.shape) {
        case SolidShape::Cylinder: so.size = Vec3(size, size, 2 * size); break;
        case SolidShape::Torus: so.size = Vec3(size, param("tube") * r0, param("sweep") * std::numbers::pi / 180); break;
        default: so.size = Vec3::Constant(size); break;
        }
        return so;
    }

    enum class Drag { Move, Turn, Resize };
    std::uint32_t m_id = 0;   ///< the solid being dragged
    bool m_started = false;   ///< whether the drag has moved (and begun its stroke)
    double m_pressX = 0, m_pressY = 0;
    /// Written by the placing edit on the solver thread, read by the interface.
    std::shared_ptr<std::atomic<std::uint32_t>> m_chosen = std::make_shared<std::atomic<std::uint32_t>>(0u);
    Drag m_mode = Drag::Move;
    double m_depth = 0;
    Vec3 m_at = Vec3::Zero(), m_grab = Vec3::Zero(), m_size = Vec3::Ones();
    Quat m_frame = Quat::Identity();
    SolidShape m_shape = SolidShape::Sphere;
};

/// Drags a whole piece of surface (everything connected to the grabbed
/// particle) against another; on release the seam is prepared and the
/// inter-particle forces weld the two (paper Figure 5).
class WeldTool final : public Tool {
public:
    QString name() const override { return "weld"; }
    QString label() const override { return "Weld"; }
    void press(ToolContext& c, const Pointer& p) override {
        const model::SnapshotPtr s = c.snapshot();
        const int i = s ? c.pickParticle(*s, p.x, p.y) : -1;
        if (i < 0) return;
        std::vector<int> label;
        model::connectedComponents(s->p, 1.5 * s->params.r0, &label);
        m_piece.clear();
        Vec3 normals = Vec3::Zero();
        int oriented = 0;
        for (int k = 0; k < s->size(); ++k) {
            if (label[k] != label[i]) continue;
            m_piece.push_back(s->id[k]);
            if (s->flags[k] & model::ParticleFlag::Unoriented) continue;
            normals += s->q[k] * Vec3::UnitZ();
            ++oriented;
        }
        // a flat piece (its normals within about 25 degrees of their mean) has a plane to slide in
        m_flat = oriented > 0 && normals.norm() >= kFlat * oriented;
        m_plane = {s->p[i], m_flat ? Vec3(normals.normalized()) : Vec3::UnitZ()};
        m_last = carriedTo(c, p);
        m_active = true;
        c.beginStroke("Weld");
        c.edit(m_hold.pin(m_piece));   // held still while it is carried, apart from the rest
    }
    void move(ToolContext& c, const Pointer& p) override {
        if (!m_active) return;
        const Vec3 now = carriedTo(c, p), delta = now - m_last;
        m_last = now;
        c.edit([piece = m_piece, delta](World& w) { model::translate(w, piece, delta); });
    }
    void release(ToolContext& c, const Pointer& p) override {
        if (!m_active) return;
        move(c, p);
        c.edit(m_hold.release(m_piece));
        c.edit([piece = m_piece](World& w) { model::weldSeam(w, piece); });
        c.endStroke();
        m_active = false;
    }
    bool dragging() const override { return m_active; }
    void cancel(ToolContext& c) override {
        if (m_active) c.cancelStroke();   // the pins go with the rest of the stroke
        m_active = false;
    }

private:
    /// Where the pointer carries the grabbed particle: a flat piece slides in
    /// its own plane (through the grabbed particle, normal to the mean of
    /// its normals) to the surface it is welded to; carried in the view
    /// plane instead, from the orbited view a sheet's piece rose out of the
    /// sheet's plane and was welded on 0.55 to 1.1 r0 above it. A curved
    /// piece (a cap cut off a sphere) moves in the view plane at the grabbed
    /// depth, and so does a flat one seen nearly edge on (onPlane).
    Vec3 carriedTo(ToolContext& c, const Pointer& p) const {
        return m_flat ? onPlane(c, p, m_plane) : c.pointAtDepth(p.x, p.y, c.depthOf(m_plane.point));
    }
    static constexpr double kFlat = 0.9;   // the mean of unit normals within about 25 degrees

    bool m_active = false, m_flat = false;
    TangentPlane m_plane;   // through the grabbed particle, normal to the piece's mean normal
    Vec3 m_last = Vec3::Zero();
    std::vector<model::ParticleId> m_piece;
    /// While carried the piece has no forces with the rest (ParticleFlag::
    /// Carried): pinned and pushed into another surface, it ploughed it up
    /// (two sheets 3 r0 apart, one carried 4 or 5.5 r0 towards the other,
    /// were left in 4 to 16 pieces). Let go, where it overlaps the other
    /// surface it gives way (weldSeam), and the forces join the two.
    Hold m_hold{model::ParticleFlag::Fixed | model::ParticleFlag::Carried};
};

}  // namespace

void addShapingTools(std::vector<std::unique_ptr<Tool>>& t) {
    t.push_back(std::make_unique<SolidTool>());
    t.push_back(std::make_unique<WeldTool>());
    t.push_back(makeCutTool());
    t.push_back(makeCreaseTool());
    t.push_back(makeStretchTool());
    t.push_back(makeHeatTool());
}

}  // namespace surfel::tools
