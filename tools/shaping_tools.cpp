// SPDX-License-Identifier: GPL-3.0-or-later
// The shaping tools of paper sections 6.2-7: solids placed and moved by
// direct manipulation, the weld and the stretch (the brush strokes, cut,
// crease and heat, are in stroke_tools.cpp). Each turns pointer input into
// edits of the model (model/sculpt.h); a stroke is one undo step.
#include "tool.h"

#include "hold.h"
#include "stroke_tools.h"
#include "tool_helpers.h"
#include "model/analysis.h"
#include "model/creation.h"
#include "model/sculpt.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <iterator>
#include <numbers>
#include <optional>
#include <unordered_map>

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

/// Pulls (or pushes) the surface with a soft falloff; the stretching rule
/// fills the openings as they appear (paper Figure 8).
class StretchTool final : public Tool {
public:
    StretchTool() {
        m_params = {number("radius", "radius (r0)", 3, 0.5, 50, 0.5),
                    number("fill", "fill openings from (r0)", 1.5, 1.2, 2.5, 0.1)};
    }
    QString name() const override { return "stretch"; }
    QString label() const override { return "Stretch"; }
    void press(ToolContext& c, const Pointer& p) override {
        const model::SnapshotPtr s = c.snapshot();
        const int i = s ? c.pickParticle(*s, p.x, p.y) : -1;
        if (i < 0) return;
        m_id = s->id[i];
        m_depth = c.depthOf(s->p[i]);
        m_last = c.pointAtDepth(p.x, p.y, m_depth);
        c.beginStroke("Stretch");
        c.edit(m_hold.pin(std::vector{m_id}));   // held under the pointer while the simulation runs
        m_from = s->p[i];
    }
    void move(ToolContext& c, const Pointer& p) override {
        if (!m_id) return;
        const Vec3 now = c.pointAtDepth(p.x, p.y, m_depth), delta = now - m_last;
        m_last = now;
        // large pointer jumps are taken in steps of a third of r0, so the rule
        // sees each opening before it is wider than it can fill
        const double r0 = r0Of(c);
        const int pieces = std::max(1, int(std::ceil(delta.norm() / (r0 / 3))));
        c.edit([id = m_id, step = Vec3(delta / pieces), pieces, r = param("radius") * r0, fill = param("fill")](World& w) {
            const model::StretchRule rule = pullRule(w, fill);
            std::vector<std::pair<ParticleId, Vec3>> moved;
            for (int k = 0; k < pieces; ++k) {
                moved.clear();
                model::pull(w, id, step, r, &moved);
                for (ParticleId made : model::stretch(w, rule)) moved.push_back({made, Vec3::Zero()});
                tether(w, moved);
            }
        });
    }
    void release(ToolContext& c, const Pointer& p) override {
        if (!m_id) return;
        move(c, p);
        c.edit(m_hold.release(std::vector{m_id}));
        // The tent is let go gradually: the grabbed particle is tied where it
        // is, and every tie fades out over kFadeSteps, so the tent sinks back
        // slowly enough for the rule below to keep its openings filled.
        c.edit([id = m_id](World& w) {
            tether(w, {{id, Vec3::Zero()}});
            w.fadeTethers(kFadeSteps);
        });
        // As it sinks back a rule keeps running there a while (settleRule).
        c.edit([id = m_id, from = m_from, reach = reachOf(c)](World& w) {
            const std::uint64_t now = w.stepCount();
            w.setLocalStretch({id, from, reach, settleRule(w), now + kSettleSteps, now + kLatestSteps});
        });
        c.endStroke();
        m_id = 0;
    }
    bool dragging() const override { return m_id != 0; }
    void cancel(ToolContext& c) override {
        if (m_id) c.cancelStroke();   // the pin goes with the rest of the stroke
        m_id = 0;
    }

private:
    /// Steps the rule runs on after the release, and longer while the region
    /// still moves, up to kLatestSteps: a sphere pulled and let go beside a
    /// busy process now and then opened a hole of 2.3 r0 200 steps after a
    /// rule of a fixed 1000 steps had stopped.
    static constexpr std::uint64_t kSettleSteps = 1000, kLatestSteps = 5000;
    /// Steps the ties take to fade after the release (within kSettleSteps).
    /// Let go at once (1 step), the sheet pulled up from the Front view tore
    /// within 400 steps (a second piece, a hole of 3 r0); over 200 or 400
    /// steps no case tore, with 0 to 300 solver steps between events.
    static constexpr std::uint64_t kFadeSteps = 400;

    /// The world's stretching rule with the tool's opening threshold: a pull
    /// stretches smoothly, so openings are filled before they reach 2 r0.
    static model::StretchRule pullRule(const World& w, double fill) {
        model::StretchRule rule = w.params().stretchRule;
        rule.dMin = fill;
        rule.rEmpty = fill / 2;   // a child lands at least fill/2 from everyone, parents included
        rule.dMax = std::max(rule.dMax, fill);
        // A pulled tent is steep where its held top meets its wall, and the
        // world's one-sheet test (chords within 30 degrees of the tangent
        // plane) turned down the chords there: with 50 or more steps between
        // events the top came away from the wall. Within the tool's radius
        // there is one sheet, so chords within 44 degrees are let through.
        rule.maxChordCos = std::max(rule.maxChordCos, kChordCos);
        return rule;
    }
    /// How far from the pull the rule runs: the falloff's radius and a spacing.
    double reachOf(ToolContext& c) const { return (param("radius") + 1) * r0Of(c); }
    /// The rule left running after the release: the world's, filling pairs
    /// from 1.8 r0 (not 2: a triangle of 2 r0 sides leaves a hole of 2.3 r0)
    /// with the tool's chord test and normals within 60 degrees (the sinking
    /// tent's frames are disturbed; at 45 degrees a sphere pulled beside a
    /// busy process was left with a hole of 2.3 r0). Not the tool's 1.5: run
    /// every few steps on a moving lattice it fires on second neighbours
    /// (1.73 r0) and made thousands of particles.
    static model::StretchRule settleRule(const World& w) {
        model::StretchRule rule = w.params().stretchRule;
        rule.dMin = std::min(rule.dMin, 1.8);
        rule.rEmpty = std::min(rule.rEmpty, rule.dMin / 2);
        rule.dMax = std::max(rule.dMax, rule.dMin);
        rule.maxChordCos = std::max(rule.maxChordCos, kChordCos);
        rule.minNormalCos = std::min(rule.minNormalCos, 0.5);
        return rule;
    }

    /// Ties what the pull moved (by how much) and the rule made to where the
    /// pull puts them, until the release: the world's tethers.
    ///
    /// Held only at the pointer, the tent sank between two events (the
    /// solver flattens what is free), and with a hundred steps or more
    /// between events, as in the editor, the pulled particle came loose from
    /// its neighbours: the sheet pulled up from Front or the orbit was in two
    /// pieces at the release, the sphere had holes of 2.4 r0. Pinned instead
    /// of tied, the tent could not ease what the pull crowded (pairs 0.45 r0
    /// apart on the sphere), and let go it burst into 3 to 16 pieces. A tie's
    /// anchor moves with the pull, not to where the particle has eased to
    /// (re-anchored there, the sag under the sheet's pull added up event by
    /// event, and a cap broke off the tent).
    static void tether(World& w, const std::vector<std::pair<ParticleId, Vec3>>& moved) {
        std::vector<model::Spring>& ties = w.tethers();
        std::unordered_map<ParticleId, std::size_t> tie;
        for (std::size_t t = 0; t < ties.size(); ++t) tie[ties[t].id] = t;
        for (const auto& [id, by] : moved) {
            const int k = w.particles().indexOf(id);
            if (k < 0 || w.particles().has(k, model::ParticleFlag::Fixed)) continue;   // the grabbed one is pinned
            if (const auto t = tie.find(id); t != tie.end()) {
                ties[t->second].anchor += by;
                continue;
            }
            tie[id] = ties.size();
            ties.push_back({id, w.particles().p[k], kTetherStiffness});
        }
    }
    /// (epsilon / r0^2): several times the spacing bond's stiffness (about 57
    /// at r0), and below the step's limit (omega dt = 0.57 at dt = 0.04).
    static constexpr double kTetherStiffness = 200;
    /// |n . chord| below this passes the one-sheet test (chords within 44
    /// degrees of the tangent plane; the world's 0.5 is 30).
    static constexpr double kChordCos = 0.7;

    model::ParticleId m_id = 0;
    double m_depth = 0;
    Vec3 m_last = Vec3::Zero(), m_from = Vec3::Zero();
    Hold m_hold;
};

}  // namespace

void addShapingTools(std::vector<std::unique_ptr<Tool>>& t) {
    t.push_back(std::make_unique<SolidTool>());
    t.push_back(std::make_unique<WeldTool>());
    t.push_back(makeCutTool());
    t.push_back(makeCreaseTool());
    t.push_back(std::make_unique<StretchTool>());
    t.push_back(makeHeatTool());
}

}  // namespace surfel::tools
