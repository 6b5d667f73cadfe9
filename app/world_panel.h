// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// The World dock: the world's parameters (spacing, potentials, damping, the
/// step, gravity, the integrator and the solver's rules) as editable boxes,
/// one per docked entry of the parameter table (model/param_table.h).
/// Each box is named param.<key> (tests and scripts find them by name).

#include "model/params.h"

#include <QWidget>
#include <functional>
#include <vector>

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QFormLayout;
class QSpinBox;

namespace surfel::model {
struct ParamDef;
}

namespace surfel::app {

class WorldPanel : public QWidget {
    Q_OBJECT
public:
    /// `current` gives the world's parameters as they are when the user edits
    /// a box: the edit applies to them, not to those last loaded (a fit or a
    /// timeline may have changed them since).
    using Source = std::function<model::Params()>;
    explicit WorldPanel(Source current, QWidget* parent = nullptr);

    /// Shows `p` without reporting it as an edit.
    void load(const model::Params& p);
    /// Stops reporting edits (the window is going, and with it the parameters'
    /// source: a box losing focus then still finishes its editing).
    void detach() { m_current = {}; }

signals:
    /// After the user changed a box: the parameters with that change, not yet
    /// checked (the receiver validates and applies them, or loads the old ones back).
    void edited(const model::Params& p);

private:
    void addBox(QFormLayout* form, const model::ParamDef& d);
    void addDynamics(QFormLayout* form);
    QDoubleSpinBox* addNumber(QFormLayout* form, const QString& name, const QString& label, double step,
                              int decimals);
    QCheckBox* addSwitch(QFormLayout* form, const QString& name, const QString& label, const QString& text);
    QSpinBox* addSteps(QFormLayout* form, const QString& name, const QString& label);
    void report();

    /// A box and the parameter it shows.
    struct Box {
        const model::ParamDef* def;
        QWidget* widget;
    };
    Source m_current;
    bool m_loading = false;
    std::vector<Box> m_boxes;
    QComboBox* m_integrator = nullptr;
    QDoubleSpinBox* m_gravityZ = nullptr;
};

}  // namespace surfel::app
