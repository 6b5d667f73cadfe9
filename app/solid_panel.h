// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// The chosen solid in the Tool dock: its shape and role, and its position,
/// rotation and size as numbers. A committed value is one undo step, made
/// through the document's strokes as the tool's own drags are; the fields
/// follow the solid when the mouse or undo changes it. The boxes are named
/// solid.position.x|y|z, solid.rotation.x|y|z and solid.size.0|1|2.

#include "app/document.h"
#include "tools/tool.h"

#include <QGroupBox>
#include <array>

class QDoubleSpinBox;
class QFormLayout;
class QLabel;

namespace surfel::app {

/// Euler angles in degrees about the fixed world axes, X first, then Y, then
/// Z: frame = Rz * Ry * Rx (Blender's "XYZ Euler", roll-pitch-yaw).
model::Quat frameFromEuler(const model::Vec3& degrees);
/// The angles of a frame in that convention, y in [-90, 90] and x, z in
/// (-180, 180]; at y = +-90 (gimbal lock) x is 0.
model::Vec3 eulerOf(const model::Quat& frame);

class SolidPanel : public QGroupBox {
    Q_OBJECT
public:
    explicit SolidPanel(QWidget* parent = nullptr);

    /// The document whose solids it shows and edits (null: none).
    void setDocument(Document* doc);
    /// Shown only for a tool that chooses solids.
    void setTool(tools::Tool* tool);
    /// Shows the chosen solid as the world has it now (waits for pending
    /// edits); after strokes, undo and redo.
    void refresh();
    /// Shows the chosen solid as `s` has it (a timeline or a drag moving it),
    /// leaving a field that has the keyboard alone.
    void follow(const model::SnapshotPtr& s);
    /// The id of the solid shown, or 0.
    std::uint32_t shownSolid() const { return m_shown; }

protected:
    /// Ctrl+Z in a box whose value is committed undoes the document's last
    /// step (the box's own text undo is only for a value being typed).
    bool eventFilter(QObject* watched, QEvent* event) override;

signals:
    /// A value was not applied, and why.
    void refused(const QString& why);
    /// Rows were shown or hidden (another solid or shape, or none).
    void rowsChanged();

private:
    void show(const model::Solid* so, bool skipFocused);
    /// The chosen solid as the world has it now, or false.
    bool current(model::Solid& out);
    model::Vec3 anglesOf(const model::Solid& so) const;
    void commitPosition(int axis, double value);
    void commitRotation(int axis, double degrees);
    void commitSize(int field, double value);
    QDoubleSpinBox* number(const QString& name, double lo, double hi, const QString& tip);

    Document* m_doc = nullptr;
    tools::Tool* m_tool = nullptr;
    QLabel* m_what;
    QWidget* m_fields;
    QFormLayout* m_form;
    std::array<QDoubleSpinBox*, 3> m_position{}, m_rotation{}, m_size{};
    std::array<QLabel*, 3> m_sizeLabel{};
    std::uint32_t m_shown = 0;
    model::SolidShape m_shape = model::SolidShape::Sphere;
    /// The angles last typed for a solid and the frame they made: while the
    /// solid keeps that frame they are shown as typed, not as recomputed.
    struct Typed {
        std::uint32_t id = 0;
        model::Vec3 degrees = model::Vec3::Zero();
        model::Quat frame = model::Quat::Identity();
    } m_typed;
};

}  // namespace surfel::app
