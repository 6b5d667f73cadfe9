// SPDX-License-Identifier: GPL-3.0-or-later
// The particle tools of paper section 6.1: select, add, move, orient, delete.
#include "tool.h"

#include "hold.h"
#include "model/sculpt.h"

#include <cmath>

namespace surfel::tools {

namespace {

using model::Quat;
using model::Vec3;
using model::World;

/// A click picks a particle (Shift toggles it in the selection); a drag of
/// 3 pixels or more, wherever it starts, selects what its rubber band holds
/// (Shift adds). A drag that had to start in empty space could never start
/// over a surface, where every pixel is a particle's.
class SelectTool final : public Tool {
public:
    QString name() const override { return "select"; }
    QString label() const override { return "Select"; }
    void press(ToolContext& c, const Pointer& p) override {
        const model::SnapshotPtr s = c.snapshot();
        if (!s) return;
        m_band = true;
        m_x0 = p.x;
        m_y0 = p.y;
        m_before = c.selection();
        const int i = c.pickParticle(*s, p.x, p.y);
        auto& sel = c.selection();
        if (!p.shift) sel.clear();
        if (i >= 0) {
            if (p.shift && sel.count(s->id[i])) sel.erase(s->id[i]);
            else sel.insert(s->id[i]);
        }
        c.selectionChanged();
    }
    void release(ToolContext& c, const Pointer& p) override {
        if (!m_band) return;
        m_band = false;
        const model::SnapshotPtr s = c.snapshot();
        if (!s || std::hypot(p.x - m_x0, p.y - m_y0) < 3) return;   // a click: done at the press
        auto& sel = c.selection();
        sel = p.shift ? m_before : std::set<ParticleId>{};
        for (int i : c.particlesInRect(*s, m_x0, m_y0, p.x, p.y)) sel.insert(s->id[i]);
        c.selectionChanged();
    }
    bool dragging() const override { return m_band; }
    void cancel(ToolContext& c) override {
        if (m_band) {
            c.selection() = m_before;
            c.selectionChanged();
        }
        m_band = false;
    }

private:
    bool m_band = false;
    double m_x0 = 0, m_y0 = 0;
    std::set<ParticleId> m_before;   ///< the selection at the press
};

/// A click adds a particle at the inferred depth, framed like its nearest
/// neighbour (or facing the camera when alone).
class AddTool final : public Tool {
public:
    QString name() const override { return "add"; }
    QString label() const override { return "Add"; }
    void press(ToolContext& c, const Pointer& p) override {
        const model::SnapshotPtr s = c.snapshot();
        const Vec3 at = c.surfacePoint(s.get(), p.x, p.y);
        Quat frame = model::frameFromNormal(-c.viewDirection());
        const double r0 = s ? s->params.r0 : 1.0;
        if (s) {
            int best = -1;
            double bestD = 3 * r0;
            for (int i = 0; i < s->size(); ++i)
                if ((s->p[i] - at).norm() < bestD) {
                    bestD = (s->p[i] - at).norm();
                    best = i;
                }
            if (best >= 0) frame = s->q[best];
        }
        c.commit("Add particle", [at, frame](World& w) {
            model::ParticleInit init;
            init.p = at;
            init.q = frame;
            init.mass = w.params().mass;
            init.inertia = w.params().inertia;
            const ParticleId id = w.add(init);
            (void)id;
        });
    }
};

/// Drags the selection in the view plane through the grabbed particle while
/// the simulation runs; the dragged particles are pinned during the stroke.
class MoveTool final : public Tool {
public:
    QString name() const override { return "move"; }
    QString label() const override { return "Move"; }
    void press(ToolContext& c, const Pointer& p) override {
        const model::SnapshotPtr s = c.snapshot();
        if (!s) return;
        const int i = c.pickParticle(*s, p.x, p.y);
        if (i < 0) return;
        if (!c.selection().count(s->id[i])) {
            c.selection() = {s->id[i]};
            c.selectionChanged();
        }
        m_depth = c.depthOf(s->p[i]);
        m_last = c.pointAtDepth(p.x, p.y, m_depth);
        m_ids = c.selection();
        m_active = true;
        c.beginStroke("Move");
        c.edit(m_hold.pin(m_ids));
    }
    void move(ToolContext& c, const Pointer& p) override {
        if (!m_active) return;
        const Vec3 now = c.pointAtDepth(p.x, p.y, m_depth), delta = now - m_last;
        m_last = now;
        // a moved particle's spring goes with it (model::translate)
        c.edit([ids = std::vector<ParticleId>(m_ids.begin(), m_ids.end()), delta](World& w) {
            model::translate(w, ids, delta);
        });
    }
    void release(ToolContext& c, const Pointer& p) override {
        if (!m_active) return;
        move(c, p);
        c.edit(m_hold.release(m_ids));
        c.endStroke();
        m_active = false;
    }
    bool dragging() const override { return m_active; }
    void cancel(ToolContext& c) override {
        if (m_active) c.cancelStroke();   // the pins go with the rest of the stroke
        m_active = false;
    }

private:
    bool m_active = false;
    double m_depth = 0;
    Vec3 m_last = Vec3::Zero();
    std::set<ParticleId> m_ids;
    Hold m_hold;
};

/// Turns the selection's frames: horizontal drags about the view's up axis,
/// vertical drags about its right axis.
class OrientTool final : public Tool {
public:
    QString name() const override { return "orient"; }
    QString label() const override { return "Orient"; }
    void press(ToolContext& c, const Pointer& p) override {
        if (c.selection().empty()) {
            const model::SnapshotPtr s = c.snapshot();
            const int i = s ? c.pickParticle(*s, p.x, p.y) : -1;
            if (i < 0) return;
            c.selection() = {s->id[i]};
            c.selectionChanged();
        }
        m_x = p.x;
        m_y = p.y;
        m_active = true;
        c.beginStroke("Orient");
    }
    void move(ToolContext& c, const Pointer& p) override {
        if (!m_active) return;
        const Vec3 f = c.viewDirection();
        const Vec3 right = f.cross(std::abs(f.z()) > 0.999 ? Vec3::UnitY() : Vec3::UnitZ()).normalized();
        const Vec3 up = right.cross(f);
        const Vec3 w = 0.01 * ((p.x - m_x) * up + (p.y - m_y) * right);
        m_x = p.x;
        m_y = p.y;
        c.edit([ids = c.selection(), w](World& world) {
            for (ParticleId id : ids) {
                const int k = world.particles().indexOf(id);
                if (k >= 0) world.particles().q[k] = model::rotateBy(world.particles().q[k], w);
            }
            world.touch();
        });
    }
    void release(ToolContext& c, const Pointer& p) override {
        if (!m_active) return;
        move(c, p);
        c.endStroke();
        m_active = false;
    }
    bool dragging() const override { return m_active; }
    void cancel(ToolContext& c) override {
        if (m_active) c.cancelStroke();
        m_active = false;
    }

private:
    bool m_active = false;
    double m_x = 0, m_y = 0;
};

class DeleteTool final : public Tool {
public:
    QString name() const override { return "delete"; }
    QString label() const override { return "Delete"; }
    void press(ToolContext& c, const Pointer& p) override {
        const model::SnapshotPtr s = c.snapshot();
        const int i = s ? c.pickParticle(*s, p.x, p.y) : -1;
        if (i < 0) return;
        const ParticleId id = s->id[i];
        c.selection().erase(id);
        c.selectionChanged();
        c.commit("Delete particle", [id](World& w) { w.remove(id); });
    }
};

}  // namespace

std::vector<std::unique_ptr<Tool>> makeTools() {
    std::vector<std::unique_ptr<Tool>> t;
    t.push_back(std::make_unique<SelectTool>());
    t.push_back(std::make_unique<AddTool>());
    t.push_back(std::make_unique<MoveTool>());
    t.push_back(std::make_unique<OrientTool>());
    t.push_back(std::make_unique<DeleteTool>());
    addShapingTools(t);
    return t;
}

}  // namespace surfel::tools
