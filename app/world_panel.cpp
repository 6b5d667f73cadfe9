// SPDX-License-Identifier: GPL-3.0-or-later
#include "world_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QSpinBox>
#include <vector>

namespace surfel::app {

using namespace surfel::model;

namespace {

/// The numeric world properties in the dock: key, label, accessor, arrow
/// step. Which values are valid is Params::problems' to say.
struct Field {
    const char* key;
    const char* label;
    double Params::*member;
    double step;
    int decimals = 4;
};

const std::vector<Field>& fields() {
    static const std::vector<Field> f = {
        {"r0", "r0 (spacing)", &Params::r0, 0.1, 9},   // scenes of any scale
        {"psi_a", "psi a (r0)", &Params::psiA, 0.05},
        {"psi_b", "psi b (r0)", &Params::psiB, 0.05},
        {"alpha_lj", "alpha spacing", &Params::alphaLJ, 0.1},
        {"alpha_p", "alpha co-planarity", &Params::alphaP, 0.1},
        {"alpha_n", "alpha co-normality", &Params::alphaN, 0.1},
        {"alpha_c", "alpha co-circularity", &Params::alphaC, 0.1},
        {"damping_v", "damping (linear, m / tau)", &Params::dampingV, 0.1},
        {"damping_w", "damping (angular, m r0^2 / tau)", &Params::dampingW, 0.1},
        {"dt", "time step (tau)", &Params::dt, 0.001},
        {"heat_decay", "heat decay time (tau; 0: none)", &Params::heatDecay, 0.5},
    };
    // gravity is a vector; the dock edits its z component (down is negative)
    return f;
}

/// The parameter an edited box stands for: the box's value where the user
/// changed it, else the exact current value (a box shows it rounded, and
/// reading every box back would round r0 = 0.07705 to 0.0770).
double editedValue(const QDoubleSpinBox* box, double current) {
    return box->value() == box->valueFromText(box->textFromValue(current)) ? current : box->value();
}

/// The boxes take any number up to this size, so that no keystroke is dropped:
/// a box ranged [0, 100] kept out the "-" of "-1" and the "0" of "150", and
/// applied 1 and 15. What the world cannot use is refused where every
/// parameter is checked (Params::problems), with its reason.
constexpr double kTyped = 1e9;

/// A count of steps where 0 is shown as "off".
class StepsBox : public QSpinBox {
public:
    using QSpinBox::QSpinBox;

protected:
    QString textFromValue(int v) const override { return v == 0 ? QStringLiteral("off") : QSpinBox::textFromValue(v); }
    int valueFromText(const QString& text) const override {
        return text == QLatin1String("off") ? 0 : QSpinBox::valueFromText(text);
    }
    QValidator::State validate(QString& text, int& pos) const override {
        if (text == QLatin1String("off")) return QValidator::Acceptable;
        if (!text.isEmpty() && QStringLiteral("off").startsWith(text)) return QValidator::Intermediate;
        return QSpinBox::validate(text, pos);
    }
};

}  // namespace

WorldPanel::WorldPanel(Source current, QWidget* parent) : QWidget(parent), m_current(std::move(current)) {
    auto* form = new QFormLayout(this);
    addFields(form);
    addSwitches(form);
    addRules(form);
}

void WorldPanel::addFields(QFormLayout* form) {
    for (const Field& f : fields()) {
        m_fields[f.key] = addNumber(form, QString("param.") + f.key, f.label, f.step, f.decimals);
    }
    m_gravityZ = addNumber(form, "param.gravity_z", "gravity (z, r0 / tau^2)", 0.1, 3);
    m_integrator = new QComboBox(this);
    m_integrator->setObjectName("param.integrator");
    for (auto k : kIntegrators) m_integrator->addItem(toString(k));
    form->addRow("integrator", m_integrator);
    connect(m_integrator, &QComboBox::currentIndexChanged, this, &WorldPanel::report);
}

QDoubleSpinBox* WorldPanel::addNumber(QFormLayout* form, const QString& name, const QString& label, double step,
                                      int decimals) {
    auto* box = new QDoubleSpinBox(this);
    box->setObjectName(name);
    box->setRange(-kTyped, kTyped);
    box->setSingleStep(step);
    box->setDecimals(decimals);
    form->addRow(label, box);
    connect(box, &QDoubleSpinBox::editingFinished, this, &WorldPanel::report);
    return box;
}

QCheckBox* WorldPanel::addSwitch(QFormLayout* form, const char* name, const char* label, const char* text) {
    auto* box = new QCheckBox(text, this);
    box->setObjectName(name);
    form->addRow(label, box);
    connect(box, &QCheckBox::toggled, this, &WorldPanel::report);
    return box;
}

void WorldPanel::addSwitches(QFormLayout* form) {
    m_heatGating = addSwitch(form, "param.heat_gating", "heat gating", "only hot particles move");
    m_sleeping = addSwitch(form, "param.sleeping", "sleeping", "skip settled particles");
    m_sleeping->setToolTip("particles at rest sleep until something near them moves");
    m_adaptiveDt = addSwitch(form, "param.adaptive_dt", "adaptive step", "follow the stability limit");
    m_adaptiveDt->setToolTip("the step becomes 0.85 of the estimated stable step (implicit: grows while calm)");
    m_adaptiveSpacing = addSwitch(form, "param.adaptive_spacing", "adaptive spacing", "spacing follows curvature");
    m_adaptiveSpacing->setToolTip("each particle's r0 follows the local curvature within the bounds below: "
                                  "flat regions get fewer particles for the same geometric error");
}

// the adaptive spacing's bounds and the periodic rules' intervals
void WorldPanel::addRules(QFormLayout* form) {
    m_spacingMin = addNumber(form, "param.spacing_min_scale", "finest spacing (r0)", 0.05, 3);
    m_spacingMax = addNumber(form, "param.spacing_max_scale", "coarsest spacing (r0)", 0.05, 3);
    m_spacingTolerance = addNumber(form, "param.spacing_tolerance", "chord tolerance (r0)", 0.005, 3);
    auto steps = [&](const char* name, const char* label) {
        auto* box = new StepsBox(this);
        box->setObjectName(name);
        box->setRange(-int(kTyped), int(kTyped));
        form->addRow(label, box);
        connect(box, &QSpinBox::editingFinished, this, &WorldPanel::report);
        return box;
    };
    m_stretchEvery = steps("param.stretch_every", "stretch rule every (steps)");
    m_crowdEvery = steps("param.crowd_every", "merge crowded every (steps)");
}

void WorldPanel::load(const Params& p) {
    m_loading = true;   // setting a box reports it as a change: not an edit here
    for (const Field& f : fields()) m_fields[f.key]->setValue(p.*(f.member));
    m_integrator->setCurrentIndex(int(p.integrator));
    m_gravityZ->setValue(p.gravity.z());
    m_heatGating->setChecked(p.heatGating);
    m_sleeping->setChecked(p.sleeping);
    m_adaptiveDt->setChecked(p.adaptiveDt);
    m_adaptiveSpacing->setChecked(p.adaptiveSpacing);
    m_spacingMin->setValue(p.spacingRule.minScale);
    m_spacingMax->setValue(p.spacingRule.maxScale);
    m_spacingTolerance->setValue(p.spacingRule.tolerance);
    m_stretchEvery->setValue(p.stretchEvery);
    m_crowdEvery->setValue(p.crowdEvery);
    m_loading = false;
}

void WorldPanel::report() {
    if (m_loading || !m_current) return;
    Params p = m_current();
    for (const Field& f : fields()) p.*(f.member) = editedValue(m_fields[f.key], p.*(f.member));
    p.integrator = IntegratorKind(m_integrator->currentIndex());
    p.gravity.z() = editedValue(m_gravityZ, p.gravity.z());
    p.heatGating = m_heatGating->isChecked();
    p.sleeping = m_sleeping->isChecked();
    p.adaptiveDt = m_adaptiveDt->isChecked();
    p.adaptiveSpacing = m_adaptiveSpacing->isChecked();
    p.spacingRule.minScale = editedValue(m_spacingMin, p.spacingRule.minScale);
    p.spacingRule.maxScale = editedValue(m_spacingMax, p.spacingRule.maxScale);
    p.spacingRule.tolerance = editedValue(m_spacingTolerance, p.spacingRule.tolerance);
    p.stretchEvery = m_stretchEvery->value();
    p.crowdEvery = m_crowdEvery->value();
    emit edited(p);
}

}  // namespace surfel::app
