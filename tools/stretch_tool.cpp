// SPDX-License-Identifier: GPL-3.0-or-later
// The Stretch tool: grab a particle and pull the surface with a soft
// falloff; the stretching rule fills the openings as they appear (paper
// Figure 8), and what the pull moved stays where it is let go.
#include "stretch_tool.h"

#include "hold.h"
#include "tool_helpers.h"
#include "model/creation.h"
#include "model/sculpt.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <unordered_map>

namespace surfel::tools {

namespace {

using model::ParticleId;
using model::Vec3;
using model::World;
using namespace helpers;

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
        m_plane = dragPlane(c, *s, i, p);
        m_last = m_start = pointerAt(c, p);
        m_widest = param("radius") * r0Of(c);
        c.beginStroke("Stretch");
        // held under the pointer while the simulation runs; an earlier
        // stroke's ties, still fading (Cut's), go
        c.edit([pin = m_hold.pin(std::vector{m_id})](World& w) {
            w.clearTethers();
            pin(w);
        });
        m_from = s->p[i];
    }
    void move(ToolContext& c, const Pointer& p) override {
        if (!m_id) return;
        const Vec3 now = pointerAt(c, p), delta = now - m_last;
        m_last = now;
        // large pointer jumps are taken in steps of a third of r0, so the rule
        // sees each opening before it is wider than it can fill
        const double r0 = r0Of(c);
        const int pieces = std::max(1, int(std::ceil(delta.norm() / (r0 / 3))));
        const double r = falloffRadius(param("radius") * r0, (now - m_start).norm(), r0);
        m_widest = std::max(m_widest, r);
        c.edit([id = m_id, step = Vec3(delta / pieces), pieces, r, fill = param("fill")](World& w) {
            const model::StretchRule rule = pullRule(w, fill);
            std::vector<std::pair<ParticleId, Vec3>> moved;
            for (int k = 0; k < pieces; ++k) {
                moved.clear();
                model::pull(w, id, step, r, &moved);
                const model::Ball region = around(w, moved, rule.dMax * w.params().r0);
                for (ParticleId made : model::stretch(w, rule, -1, {}, model::kUnlimited, &region))
                    moved.push_back({made, Vec3::Zero()});
                tether(w, moved);
            }
        });
    }
    void release(ToolContext& c, const Pointer& p) override {
        if (!m_id) return;
        move(c, p);
        c.edit(m_hold.release(std::vector{m_id}));
        // Let go, the tent stays: the grabbed particle is tied where it is,
        // and the ties become the world's springs. Let go over a few hundred
        // steps instead, the sheet pulled up sank back with the particles
        // the pull had made and settled crumpled (2.2 to 3.8 r0 out of its
        // plane, its mesh genus 7 to 12, 1200 steps on).
        c.edit([id = m_id](World& w) {
            tether(w, {{id, Vec3::Zero()}});
            w.keepTethers();
        });
        // As it settles a rule keeps running there a while (settleRule).
        c.edit([id = m_id, from = m_from, reach = m_widest + r0Of(c)](World& w) {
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

    /// The plane the grabbed particle follows the pointer in: through it,
    /// holding the surface's normal there and facing the view as nearly as
    /// that allows, so a drag up the screen pulls the surface out along its
    /// normal. In the view plane instead, from an orbited view the pull
    /// slid the tent sideways as much as it raised it, and a sideways shift
    /// of 2 r0 under a falloff of radius 3 folds the sheet over itself (its
    /// mesh genus 7, 12 to 18 non-manifold vertices). Seen within 45 degrees
    /// of the normal (the top of a sheet) that plane is edge on, and the
    /// drag stays in the view plane: there it slides the surface in its plane.
    static std::optional<TangentPlane> dragPlane(ToolContext& c, const model::Snapshot& s, int i, const Pointer& p) {
        const Vec3 n = meanNormalNear(s, s.p[i], s.q[i] * Vec3::UnitZ());   // turned to the grabbed one's side
        const Vec3 view = c.ray(p.x, p.y).direction.normalized();
        const Vec3 facing = view - view.dot(n) * n;
        if (n.isZero() || facing.norm() < kEdgeOn) return std::nullopt;
        return TangentPlane{s.p[i], facing.normalized()};
    }
    Vec3 pointerAt(ToolContext& c, const Pointer& p) const {
        return m_plane ? onPlane(c, p, *m_plane) : c.pointAtDepth(p.x, p.y, m_depth);
    }
    static constexpr double kEdgeOn = 0.7;   // sin 45 degrees

    /// A ball holding every particle the pull moved, `margin` wider: the
    /// openings a pull makes are there (a pass of the rule over the world
    /// cost more than the solver's step on a 100,000-particle sheet, at
    /// every pointer event).
    static model::Ball around(const World& w, const std::vector<std::pair<ParticleId, Vec3>>& moved, double margin) {
        const model::ParticleSet& s = w.particles();
        Eigen::AlignedBox3d box;
        for (const auto& [pid, by] : moved)
            if (const int i = s.indexOf(pid); i >= 0) box.extend(s.p[i]);
        if (box.isEmpty()) return {};
        return {box.center(), 0.5 * box.diagonal().norm() + margin};
    }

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
    /// The falloff's radius for a pull of length `pull`: the tool's, widened
    /// where it would make the tent's tip (curvature 4 pull / radius^2)
    /// sharper than a radius of kTipRadius spacings. The particles cannot
    /// hold a sharper one: pulled 4.25 r0 out under the tool's radius of 3
    /// (a tip of 0.53 r0) the grabbed particle stood apart above its
    /// neighbours and the tent's mesh had 2 to 3 pieces and 5 to 6
    /// non-manifold vertices; at a tip of 1.5 r0 the frames on the steep
    /// wall still stayed level, the rule took chords across the tent for
    /// chords in the surface and made a particle inside it (genus 1 to 4);
    /// at 3 every case is clean. The pull's whole length counts, not only its
    /// rise: a pull at a slant shears the surface as well (a falloff folds the
    /// surface over itself once the shear passes radius / 1.54), and a lobe
    /// pulled aslant from a sphere had a hole at its tip.
    static double falloffRadius(double radius, double pull, double r0) {
        return std::max(radius, 2 * std::sqrt(kTipRadius * r0 * pull));
    }
    static constexpr double kTipRadius = 3;   // r0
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
    /// pull puts them: the world's tethers until the release, its springs after.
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
    std::optional<TangentPlane> m_plane;
    Vec3 m_start = Vec3::Zero(), m_last = Vec3::Zero(), m_from = Vec3::Zero();
    double m_widest = 0;   // the widest falloff radius the stroke used
    Hold m_hold;
};

}  // namespace

std::unique_ptr<Tool> makeStretchTool() { return std::make_unique<StretchTool>(); }

}  // namespace surfel::tools
