// SPDX-License-Identifier: GPL-3.0-or-later
#include "solid_panel.h"

#include <Eigen/Geometry>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QKeyEvent>
#include <QHBoxLayout>
#include <QLabel>
#include <QSignalBlocker>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace surfel::app {

using model::Quat;
using model::Solid;
using model::SolidShape;
using model::Vec3;
using model::World;

namespace {

constexpr double kDegree = std::numbers::pi / 180;
constexpr double kPositionLimit = 1e5, kSizeLimit = 1e5, kLeastSize = 0.001;
const char* const kAxes[] = {"x", "y", "z"};

/// What each of a shape's size fields sets (model/solids.h says what size is).
struct SizeField {
    QString label, tip;
    int index;              ///< the component of size it shows
    bool degrees = false;   ///< shown in degrees, held in radians
};

std::vector<SizeField> sizeFields(SolidShape shape) {
    switch (shape) {
    case SolidShape::Sphere: return {{"radius", "The sphere's radius, in model units.", 0}};
    case SolidShape::Cylinder:
        return {{"radius", "The cylinder's radius, in model units.", 0},
                {"half length", "Half the cylinder's length, from its centre to an end, along its local z axis, in model units.", 2}};
    case SolidShape::Box:
        return {{"half width x", "Half the box's extent along its local x axis (centre to face), in model units.", 0},
                {"half width y", "Half the box's extent along its local y axis (centre to face), in model units.", 1},
                {"half width z", "Half the box's extent along its local z axis (centre to face), in model units.", 2}};
    case SolidShape::Torus:
        return {{"centre radius", "The radius of the circle the tube's centre follows (about the local z axis), in model units.", 0},
                {"tube radius", "The radius of the tube, in model units.", 1},
                {"sweep (°)", "The arc the ring sweeps from its local x axis, in degrees (360: a whole ring).", 2, true}};
    case SolidShape::Mesh: return {{"scale", "The scale of the imported polyhedron (1: as imported).", 0}};
    case SolidShape::Plane: return {};
    }
    return {};
}

/// The size a field's new value gives (a sphere is round, a cylinder's
/// cross-section is too, as the palette makes them).
Vec3 withField(SolidShape shape, Vec3 size, const SizeField& f, double value) {
    const double v = f.degrees ? value * std::numbers::pi / 180 : value;   // as the palette's sweep
    if (shape == SolidShape::Sphere) return Vec3::Constant(v);
    if (shape == SolidShape::Cylinder && f.index == 0) size.x() = size.y() = v;
    else size[f.index] = v;
    return size;
}

/// No "-0.000" for what is zero but for rounding.
double clean(double v) { return std::abs(v) < 5e-10 ? 0.0 : v; }

/// Shows a value; the box remembers it as shown (rounded to its decimals).
void setBox(QDoubleSpinBox* box, double v, bool skipFocused) {
    if (skipFocused && box->hasFocus()) return;
    const QSignalBlocker quiet(box);
    box->setValue(clean(v));
    box->setProperty("shown", box->value());
}

/// Enter, or leaving the box, reports its value even when it was not
/// edited: only a value other than the one shown is a change (the shown one
/// is rounded, and committing it would move the solid).
bool edited(const QObject* box, double value) { return value != box->property("shown").toDouble(); }

}  // namespace

Quat frameFromEuler(const Vec3& degrees) {
    const Vec3 r = degrees * kDegree;
    return Quat(Eigen::AngleAxisd(r.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(r.y(), Vec3::UnitY()) *
                Eigen::AngleAxisd(r.x(), Vec3::UnitX()));
}

Vec3 eulerOf(const Quat& frame) {
    // R = Rz Ry Rx: R20 = -sin y, (R21, R22) = cos y (sin x, cos x), (R00, R10)
    // = cos y (cos z, sin z). y from atan2, not asin (exact near +-90); z from
    // what x leaves (R Rx(-x) = Rz Ry), so the angles give back the frame even
    // near gimbal lock (M. Day, "Extracting Euler angles from a rotation matrix").
    const Eigen::Matrix3d R = frame.normalized().toRotationMatrix();
    const double cy = std::hypot(R(0, 0), R(1, 0));
    const double x = cy < 1e-12 ? 0.0 : std::atan2(R(2, 1), R(2, 2));   // at y = +-90 only x -+ z is defined
    const double y = std::atan2(-R(2, 0), cy);
    const double sx = std::sin(x), cx = std::cos(x);
    const double z = std::atan2(sx * R(0, 2) - cx * R(0, 1), cx * R(1, 1) - sx * R(1, 2));
    return Vec3(x, y, z) / kDegree;
}

SolidPanel::SolidPanel(QWidget* parent) : QGroupBox("Chosen solid", parent) {
    setObjectName("solid.panel");
    auto* layout = new QVBoxLayout(this);
    m_what = new QLabel(this);
    m_what->setObjectName("solid.what");
    m_what->setWordWrap(true);
    layout->addWidget(m_what);
    m_fields = new QWidget(this);
    m_form = new QFormLayout(m_fields);
    m_form->setContentsMargins(0, 0, 0, 0);
    layout->addWidget(m_fields);

    auto triple = [this](const QString& label, const QString& tip, std::array<QDoubleSpinBox*, 3>& boxes, const QString& key,
                         double limit, auto commit) {
        auto* row = new QWidget(m_fields);
        auto* h = new QHBoxLayout(row);
        h->setContentsMargins(0, 0, 0, 0);
        h->setSpacing(2);
        for (int a = 0; a < 3; ++a) {
            boxes[a] = number(QString("solid.%1.%2").arg(key, kAxes[a]), -limit, limit, tip + QString(" (%1)").arg(kAxes[a]));
            boxes[a]->setButtonSymbols(QAbstractSpinBox::NoButtons);   // three to a row; the arrow keys and wheel still step
            connect(boxes[a], &QDoubleSpinBox::valueChanged, this, [this, a, commit](double v) { (this->*commit)(a, v); });
            h->addWidget(boxes[a]);
        }
        auto* name = new QLabel(label, m_fields);
        name->setToolTip(tip);
        m_form->addRow(name, row);
    };
    triple("position", "Where the solid's centre is, in model units, world x, y and z", m_position, "position",
           kPositionLimit, &SolidPanel::commitPosition);
    triple("rotation (°)",
           "The solid's rotation as Euler angles in degrees about the fixed world axes, applied X first, then Y, "
           "then Z (R = Rz·Ry·Rx, Blender's XYZ Euler); the solid's own z axis is a cylinder's or torus's axis "
           "and a plane's normal",
           m_rotation, "rotation", 360, &SolidPanel::commitRotation);
    for (int f = 0; f < 3; ++f) {   // labelled per shape when shown
        m_size[f] = number(QString("solid.size.%1").arg(f), kLeastSize, kSizeLimit, {});
        connect(m_size[f], &QDoubleSpinBox::valueChanged, this, [this, f](double v) { commitSize(f, v); });
        m_sizeLabel[f] = new QLabel(m_fields);
        m_form->addRow(m_sizeLabel[f], m_size[f]);
    }
    setVisible(false);
    show(nullptr, false);
}

QDoubleSpinBox* SolidPanel::number(const QString& name, double lo, double hi, const QString& tip) {
    auto* box = new QDoubleSpinBox(m_fields);
    box->setObjectName(name);
    box->setDecimals(3);
    box->setRange(lo, hi);   // out of range (a size of 0 or less) cannot be typed: the box keeps its value
    box->setKeyboardTracking(false);   // a value is committed by Enter, leaving the box, or a step
    box->setCorrectionMode(QAbstractSpinBox::CorrectToPreviousValue);
    box->setToolTip(tip);
    box->installEventFilter(this);   // the box, not its line edit, has the keyboard focus
    return box;
}

bool SolidPanel::eventFilter(QObject* watched, QEvent* event) {
    if (event->type() != QEvent::ShortcutOverride) return false;
    auto* key = static_cast<QKeyEvent*>(event);
    if (!key->matches(QKeySequence::Undo) && !key->matches(QKeySequence::Redo)) return false;
    auto* box = qobject_cast<QDoubleSpinBox*>(watched);
    if (!box || box->text() != box->textFromValue(box->property("shown").toDouble())) return false;
    return true;   // not taken by the box: the Edit menu's shortcut has it
}

void SolidPanel::setDocument(Document* doc) {
    m_doc = doc;
    m_typed = {};
    refresh();
}

void SolidPanel::setTool(tools::Tool* tool) {
    m_tool = tool;
    setVisible(tool && tool->choosesSolids());
    refresh();
}

bool SolidPanel::current(Solid& out) {
    if (!m_doc || !m_tool || !m_tool->choosesSolids()) return false;
    const std::vector<Solid> solids = m_doc->solidsNow();   // first: a placing edit sets the tool's choice
    const std::uint32_t id = m_tool->chosenSolid();
    for (const Solid& so : solids)
        if (id && so.id == id) {
            out = so;
            return true;
        }
    return false;
}

void SolidPanel::refresh() {
    if (!m_doc || !m_tool || !m_tool->choosesSolids()) return;
    Solid so;
    const bool found = current(so);
    show(found ? &so : nullptr, false);
}

void SolidPanel::follow(const model::SnapshotPtr& s) {
    if (!s || !m_shown || !m_tool || m_tool->chosenSolid() != m_shown) return;
    for (const Solid& so : s->solids)
        if (so.id == m_shown && so.shape == m_shape) show(&so, true);
}

Vec3 SolidPanel::anglesOf(const Solid& so) const {
    const bool typed = m_typed.id == so.id && m_typed.frame.coeffs() == so.frame.coeffs();
    return typed ? m_typed.degrees : eulerOf(so.frame);
}

void SolidPanel::show(const Solid* so, bool skipFocused) {
    if (!so) {
        const bool hid = !m_fields->isHidden();
        m_shown = 0;
        m_what->setText("No solid chosen: place one, or click one to choose it.");
        m_fields->setVisible(false);
        if (hid) emit rowsChanged();
        return;
    }
    const bool shapeChanged = m_shown != so->id || m_shape != so->shape || m_fields->isHidden();
    m_shown = so->id;
    m_shape = so->shape;
    m_what->setText(QString("%1: %2, %3").arg(QString::fromStdString(so->name), model::toString(so->shape),
                                             model::toString(so->role)));
    m_fields->setVisible(true);
    const Vec3 angles = anglesOf(*so);
    for (int a = 0; a < 3; ++a) {
        setBox(m_position[a], so->position[a], skipFocused);
        setBox(m_rotation[a], angles[a], skipFocused);
    }
    const std::vector<SizeField> fields = sizeFields(so->shape);
    for (int f = 0; f < 3; ++f) {
        const bool used = f < int(fields.size());
        m_form->setRowVisible(m_size[f], used);
        if (!used) continue;
        if (shapeChanged) {
            m_sizeLabel[f]->setText(fields[f].label);
            m_sizeLabel[f]->setToolTip(fields[f].tip);
            m_size[f]->setToolTip(fields[f].tip);
            m_size[f]->setRange(kLeastSize, fields[f].degrees ? 360.0 : kSizeLimit);
        }
        const double v = so->size[fields[f].index];
        setBox(m_size[f], fields[f].degrees ? v / kDegree : v, skipFocused);
    }
    if (shapeChanged) emit rowsChanged();
}

void SolidPanel::commitPosition(int axis, double value) {
    if (!edited(m_position[axis], value)) return;
    Solid so;
    if (!std::isfinite(value) || !current(so)) return refresh();
    Vec3 at = so.position;
    at[axis] = value;
    if (at == so.position) return;
    // placeSolid stores the frame normalized: the typed angles still name it
    if (m_typed.id == so.id && m_typed.frame.coeffs() == so.frame.coeffs()) m_typed.frame = so.frame.normalized();
    m_doc->commit("Move solid", [id = so.id, at, frame = so.frame](World& w) {
        w.placeSolid(id, at, frame);   // a mover carries what is inside, as a drag does
        w.releaseSolid(id);
    });
}

void SolidPanel::commitRotation(int axis, double degrees) {
    if (!edited(m_rotation[axis], degrees)) return;
    Solid so;
    if (!std::isfinite(degrees) || !current(so)) return refresh();
    Vec3 angles = anglesOf(so);
    if (angles[axis] == degrees) return;
    angles[axis] = degrees;
    const Quat frame = frameFromEuler(angles);
    m_typed = {so.id, angles, frame.normalized()};   // as placeSolid stores it
    m_doc->commit("Turn solid", [id = so.id, at = so.position, frame](World& w) {
        w.placeSolid(id, at, frame);
        w.releaseSolid(id);
    });
}

void SolidPanel::commitSize(int field, double value) {
    if (!edited(m_size[field], value)) return;
    Solid so;
    if (!current(so)) return refresh();
    const std::vector<SizeField> fields = sizeFields(so.shape);
    if (field >= int(fields.size())) return;
    Solid resized = so;
    resized.size = withField(so.shape, so.size, fields[field], value);
    if (!(value > 0) || !resized.problems().empty()) {
        emit refused(!(value > 0) ? QString("A size must be positive.")
                                  : "Not applied: " + QString::fromStdString(resized.problems().front()));
        return refresh();
    }
    if (resized.size == so.size) return;
    m_doc->commit("Resize solid", [id = so.id, size = resized.size](World& w) {
        if (Solid* s = w.solid(id)) s->size = size;
    });
}

}  // namespace surfel::app
