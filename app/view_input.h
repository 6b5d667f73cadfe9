// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Turns the view's mouse and keyboard events into camera moves (Blender's
/// defaults: middle drag orbits, Shift+middle pans, the wheel zooms towards
/// the cursor; Alt+left orbits and Alt+Shift+left pans for trackpads) and
/// into calls of the active tool, for which it is the ToolContext.

#include "app/document.h"
#include "tools/tool.h"
#include "views/scene_view.h"

#include <QObject>
#include <QPointF>

namespace surfel::app {

class ViewInput : public QObject, public tools::ToolContext {
    Q_OBJECT
public:
    ViewInput(Document& doc, views::SceneView& view, QObject* parent = nullptr);
    void setTool(tools::Tool* tool) { m_tool = tool; }
    tools::Tool* tool() const { return m_tool; }

    // tools::ToolContext
    int pickParticle(const model::Snapshot& s, double x, double y) const override;
    std::vector<int> particlesInRect(const model::Snapshot& s, double x0, double y0, double x1, double y1) const override;
    model::Vec3 surfacePoint(const model::Snapshot* s, double x, double y) const override;
    std::optional<model::Vec3> surfaceUnder(const model::Snapshot& s, double x, double y) const override;
    double depthOf(const model::Vec3& p) const override { return m_view.camera().project(p).z(); }
    model::Vec3 pointAtDepth(double x, double y, double depth) const override;
    model::Vec3 viewDirection() const override { return m_view.camera().forward(); }
    Ray ray(double x, double y) const override;
    model::SnapshotPtr snapshot() const override { return m_view.currentSnapshot(); }
    std::set<model::ParticleId>& selection() override { return m_doc.selection(); }
    void selectionChanged() override;
    void beginStroke(const QString& name) override { m_doc.beginStroke(name); }
    void edit(model::Edit e) override { m_doc.edit(std::move(e)); }
    void endStroke() override { m_doc.endStroke(); }
    void cancelStroke() override { m_doc.cancelStroke(); }

    /// Ends the drag in progress as if it had not begun (Esc): a tool's
    /// stroke is cancelled, a camera drag just stops. False when none.
    bool cancelDrag();

    /// The mouse bindings, as (gesture, what it does), for Help > Keys and
    /// Mouse; kept here beside the code that implements them.
    static std::vector<std::pair<QString, QString>> mouseBindings();

signals:
    void selectionEdited();
    /// The mouse let go of a tool's press or drag (a click may have chosen something).
    void toolReleased();

protected:
    bool eventFilter(QObject* watched, QEvent* event) override;

private:
    enum class Drag { None, Orbit, Pan, Tool };
    tools::Pointer pointer(const QPointF& at, Qt::KeyboardModifiers mods) const;
    void pan(const QPointF& delta);
    void zoomAt(const QPointF& at, double factor);

    Document& m_doc;
    views::SceneView& m_view;
    tools::Tool* m_tool = nullptr;
    Drag m_drag = Drag::None;
    QPointF m_last;
};

}  // namespace surfel::app
