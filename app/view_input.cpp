// SPDX-License-Identifier: GPL-3.0-or-later
#include "view_input.h"

#include "views/picking.h"

#include <QMouseEvent>
#include <QWheelEvent>
#include <cmath>

namespace surfel::app {

int ViewInput::pickParticle(const model::Snapshot& s, double x, double y) const {
    return views::pickParticle(s, m_view.camera(), x, y);
}

std::vector<int> ViewInput::particlesInRect(const model::Snapshot& s, double x0, double y0, double x1, double y1) const {
    return views::particlesInRect(s, m_view.camera(), x0, y0, x1, y1);
}

model::Vec3 ViewInput::surfacePoint(const model::Snapshot* s, double x, double y) const {
    const views::Camera& cam = m_view.camera();
    return views::pointAtDepth(cam, x, y, s ? views::inferDepth(*s, cam, x, y) : cam.distance);
}

std::optional<model::Vec3> ViewInput::surfaceUnder(const model::Snapshot& s, double x, double y) const {
    return views::surfaceUnder(s, m_view.camera(), x, y);
}

model::Vec3 ViewInput::pointAtDepth(double x, double y, double depth) const {
    return views::pointAtDepth(m_view.camera(), x, y, depth);
}

tools::ToolContext::Ray ViewInput::ray(double x, double y) const {
    const views::Camera& cam = m_view.camera();
    Ray r;
    cam.ray(x, y, r.origin, r.direction);
    r.nearT = cam.nearPlane();
    r.farT = cam.farPlane();
    return r;
}

ViewInput::ViewInput(Document& doc, views::SceneView& view, QObject* parent)
    : QObject(parent), m_doc(doc), m_view(view) {
    view.widget()->installEventFilter(this);
    view.widget()->setMouseTracking(false);
}

void ViewInput::selectionChanged() {
    m_view.setSelection(m_doc.selection());
    emit selectionEdited();
}

tools::Pointer ViewInput::pointer(const QPointF& at, Qt::KeyboardModifiers mods) const {
    // event positions are in logical pixels; the camera counts device pixels
    const double scale = m_view.widget()->devicePixelRatioF();
    return {at.x() * scale, at.y() * scale, bool(mods & Qt::ShiftModifier), bool(mods & Qt::ControlModifier)};
}

void ViewInput::pan(const QPointF& delta) {
    views::Camera& c = m_view.camera();
    const views::Vec3 f = c.forward();
    const views::Vec3 right = f.cross(std::abs(f.z()) > 0.999 ? views::Vec3::UnitY() : views::Vec3::UnitZ()).normalized();
    const views::Vec3 up = right.cross(f);
    const double perPixel = 2 * c.distance * std::tan(0.5 * c.fovY) / std::max(1, c.height) *
                            m_view.widget()->devicePixelRatioF();
    c.target += perPixel * (-delta.x() * right + delta.y() * up);
}

void ViewInput::zoomAt(const QPointF& at, double factor) {
    views::Camera& c = m_view.camera();
    const tools::Pointer p = pointer(at, {});
    const views::Vec3 under = views::pointAtDepth(c, p.x, p.y, c.distance);
    c.target += (1 - factor) * (under - c.target);   // the point under the cursor stays put
    c.zoom(factor);
}

bool ViewInput::cancelDrag() {
    if (m_drag == Drag::None) return false;
    if (m_drag == Drag::Tool && m_tool) m_tool->cancel(*this);
    m_drag = Drag::None;   // the rest of the drag, release included, is ignored
    m_view.refresh();
    return true;
}

std::vector<std::pair<QString, QString>> ViewInput::mouseBindings() {
    // the modifiers the tools read from their Pointer are listed with them
    return {{"Left drag / click", "the current tool"},
            {"Shift+click or Shift+drag (Select)", "add to the selection, or toggle a particle in it"},
            {"Shift+stroke (Crease)", "unmark the crease"},
            {"Ctrl+click a solid (Solid)", "remove it"},
            {"Middle drag, or Alt+left drag", "orbit"},
            {"Shift+middle drag, or Alt+Shift+left drag", "pan"},
            {"Wheel", "zoom towards the cursor"},
            {"Esc during a drag", "cancel it: the world is as before the stroke"}};
}

bool ViewInput::eventFilter(QObject* watched, QEvent* event) {
    if (watched != m_view.widget()) return false;
    switch (event->type()) {
    case QEvent::MouseButtonPress: {
        auto* e = static_cast<QMouseEvent*>(event);
        m_last = e->position();
        const bool alt = e->modifiers() & Qt::AltModifier, shift = e->modifiers() & Qt::ShiftModifier;
        if (e->button() == Qt::MiddleButton || (e->button() == Qt::LeftButton && alt))
            m_drag = shift ? Drag::Pan : Drag::Orbit;
        else if (e->button() == Qt::LeftButton && m_tool) {
            m_drag = Drag::Tool;
            m_tool->press(*this, pointer(e->position(), e->modifiers()));
        }
        return true;
    }
    case QEvent::MouseMove: {
        auto* e = static_cast<QMouseEvent*>(event);
        const QPointF d = e->position() - m_last;
        m_last = e->position();
        if (m_drag == Drag::Orbit) m_view.camera().orbit(-0.008 * d.x(), 0.008 * d.y());
        else if (m_drag == Drag::Pan) pan(d);
        else if (m_drag == Drag::Tool && m_tool) m_tool->move(*this, pointer(e->position(), e->modifiers()));
        if (m_drag != Drag::None) m_view.refresh();
        return true;
    }
    case QEvent::MouseButtonRelease: {
        auto* e = static_cast<QMouseEvent*>(event);
        const bool tool = m_drag == Drag::Tool && m_tool;
        if (tool) m_tool->release(*this, pointer(e->position(), e->modifiers()));
        m_drag = Drag::None;
        m_view.refresh();
        if (tool) emit toolReleased();
        return true;
    }
    case QEvent::Wheel: {
        auto* e = static_cast<QWheelEvent*>(event);
        zoomAt(e->position(), std::pow(0.999, e->angleDelta().y()));
        m_view.refresh();
        return true;
    }
    default:
        return false;
    }
}

}  // namespace surfel::app
