// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// The tool interface: small classes that turn pointer input into model
/// edits. A tool sees the scene through its context (picking and depth in
/// view pixels, the newest snapshot, the selection and an edit sink); it
/// never sees widgets, events, cameras or GL, so tools are driven the same
/// way by the editor and by tests.

#include "model/solver_host.h"

#include <QString>
#include <QStringList>
#include <algorithm>
#include <cstdint>
#include <memory>
#include <optional>
#include <set>

namespace surfel::tools {

using model::ParticleId;
using model::Vec3;

/// A pointer position in view pixels (origin top-left) and its modifiers.
struct Pointer {
    double x = 0, y = 0;
    bool shift = false, ctrl = false;
};

/// What a tool may use and do.
class ToolContext {
public:
    virtual ~ToolContext() = default;
    // The scene as the view shows it, in view pixels (origin top-left).
    /// The particle of `s` drawn under (x, y), or -1.
    virtual int pickParticle(const model::Snapshot& s, double x, double y) const = 0;
    /// The particles of `s` drawn inside the rectangle with corners (x0, y0), (x1, y1).
    virtual std::vector<int> particlesInRect(const model::Snapshot& s, double x0, double y0, double x1, double y1) const = 0;
    /// The point under (x, y) at the depth of the particles drawn near it
    /// (at the view's focus when there are none, or no snapshot).
    virtual Vec3 surfacePoint(const model::Snapshot* s, double x, double y) const = 0;
    /// The point of the surface drawn under (x, y), within r0 of a
    /// particle; none when the pointer is off the surface.
    virtual std::optional<Vec3> surfaceUnder(const model::Snapshot& s, double x, double y) const = 0;
    /// The view depth of a point, and the point under (x, y) at a depth.
    virtual double depthOf(const Vec3& p) const = 0;
    virtual Vec3 pointAtDepth(double x, double y, double depth) const = 0;
    /// The direction the view looks in (unit).
    virtual Vec3 viewDirection() const = 0;
    /// The pick ray under (x, y): origin + t direction for t in [nearT, farT].
    struct Ray {
        Vec3 origin, direction;
        double nearT = 0, farT = 0;
    };
    virtual Ray ray(double x, double y) const = 0;
    virtual model::SnapshotPtr snapshot() const = 0;
    virtual std::set<ParticleId>& selection() = 0;
    virtual void selectionChanged() = 0;
    /// An undoable stroke: undo restores the world as it was at begin.
    /// Edits between begin and end are shown live and fold into one step.
    virtual void beginStroke(const QString& name) = 0;
    virtual void edit(model::Edit e) = 0;
    virtual void endStroke() = 0;
    /// Drops the open stroke: the world goes back to how it was at begin,
    /// and no undo step is made.
    virtual void cancelStroke() = 0;
    /// A one-edit stroke.
    void commit(const QString& name, model::Edit e) {
        beginStroke(name);
        edit(std::move(e));
        endStroke();
    }
};

/// A setting of a tool shown in the properties dock: a number in [lo, hi],
/// or, with choices, the index of one of them.
struct ToolParam {
    QString key, label;
    double value = 0, lo = 0, hi = 1, step = 0.1;
    QStringList choices;
};

class Tool {
public:
    virtual ~Tool() = default;
    /// The tool's settings (empty when it has none); the dock edits them in place.
    std::vector<ToolParam>& params() { return m_params; }
    /// Value of a setting by key (0 when unknown).
    double param(const QString& key) const {
        for (const ToolParam& p : m_params)
            if (p.key == key) return p.value;
        return 0;
    }
    bool setParam(const QString& key, double value) {
        for (ToolParam& p : m_params)
            if (p.key == key) {
                p.value = std::clamp(value, p.lo, p.hi);
                return true;
            }
        return false;
    }
    virtual QString name() const = 0;     ///< also the name tests and scripts trigger it by
    virtual QString label() const = 0;
    virtual void press(ToolContext&, const Pointer&) {}
    virtual void move(ToolContext&, const Pointer&) {}
    virtual void release(ToolContext&, const Pointer&) {}
    /// True while a drag is in progress (the view then sends moves).
    virtual bool dragging() const { return false; }
    /// Esc during a drag: the drag ends as if it had not begun (its stroke
    /// cancelled); no release follows.
    virtual void cancel(ToolContext&) {}
    /// Whether the tool chooses solids (the dock then shows the chosen one's
    /// pose and size and edits them).
    virtual bool choosesSolids() const { return false; }
    /// The solid last placed, moved, turned, resized or clicked, or 0. A
    /// placed solid's id is set by the placing edit: read it after the
    /// pending edits are applied.
    virtual std::uint32_t chosenSolid() const { return 0; }
    /// Chooses a solid by id (0: none), e.g. when another scene is opened.
    virtual void chooseSolid(std::uint32_t) {}

protected:
    std::vector<ToolParam> m_params;
};

/// Every tool of the palette, in palette order.
std::vector<std::unique_ptr<Tool>> makeTools();
/// The shaping tools (solids, weld, cut, crease, stretch, heat), appended by makeTools.
void addShapingTools(std::vector<std::unique_ptr<Tool>>& out);

}  // namespace surfel::tools
