// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// The tool interface: small classes that turn pointer input into model
/// edits. A tool sees the camera, the newest snapshot, the selection and an
/// edit sink; it never sees widgets, events or GL, so tools are driven the
/// same way by the editor and by tests.

#include "model/solver_host.h"
#include "views/camera.h"

#include <QString>
#include <QStringList>
#include <algorithm>
#include <memory>
#include <set>

namespace surfel::tools {

using model::ParticleId;

/// A pointer position in view pixels (origin top-left) and its modifiers.
struct Pointer {
    double x = 0, y = 0;
    bool shift = false, ctrl = false;
};

/// What a tool may use and do.
class ToolContext {
public:
    virtual ~ToolContext() = default;
    virtual const views::Camera& camera() const = 0;
    virtual model::SnapshotPtr snapshot() const = 0;
    virtual std::set<ParticleId>& selection() = 0;
    virtual void selectionChanged() = 0;
    /// An undoable stroke: undo restores the world as it was at begin.
    /// Edits between begin and end are shown live and fold into one step.
    virtual void beginStroke(const QString& name) = 0;
    virtual void edit(model::Edit e) = 0;
    virtual void endStroke() = 0;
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

protected:
    std::vector<ToolParam> m_params;
};

/// Every tool of the palette, in palette order.
std::vector<std::unique_ptr<Tool>> makeTools();
/// The shaping tools (solids, weld, cut, crease, stretch, heat), appended by makeTools.
void addShapingTools(std::vector<std::unique_ptr<Tool>>& out);

}  // namespace surfel::tools
