// SPDX-License-Identifier: GPL-3.0-or-later
#include "world_panel.h"

#include "model/param_table.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QSpinBox>
#include <string_view>

namespace surfel::app {

using namespace surfel::model;

namespace {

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
    for (const ParamDef& d : paramTable()) {
        if (!d.inDock()) continue;
        addBox(form, d);
        // the integrator and gravity, which are no plain numbers, go beside the step
        if (std::string_view(d.key) == "dt") addDynamics(form);
    }
}

void WorldPanel::addBox(QFormLayout* form, const ParamDef& d) {
    const QString name = QString("param.") + d.key;
    QWidget* box = nullptr;
    switch (d.type) {
    case ParamDef::Type::Number: box = addNumber(form, name, d.label, d.step, d.decimals); break;
    case ParamDef::Type::Integer: box = addSteps(form, name, d.label); break;
    case ParamDef::Type::Switch: box = addSwitch(form, name, d.label, d.text); break;
    }
    if (d.tip) box->setToolTip(d.tip);
    m_boxes.push_back({&d, box});
}

void WorldPanel::addDynamics(QFormLayout* form) {
    m_integrator = new QComboBox(this);
    m_integrator->setObjectName("param.integrator");
    for (auto k : kIntegrators) m_integrator->addItem(toString(k));
    form->addRow("integrator", m_integrator);
    connect(m_integrator, &QComboBox::currentIndexChanged, this, &WorldPanel::report);
    // gravity is a vector; the dock edits its z component (down is negative)
    m_gravityZ = addNumber(form, "param.gravity_z", "gravity (z, r0 / tau^2)", 0.1, 3);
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

QCheckBox* WorldPanel::addSwitch(QFormLayout* form, const QString& name, const QString& label,
                                 const QString& text) {
    auto* box = new QCheckBox(text, this);
    box->setObjectName(name);
    form->addRow(label, box);
    connect(box, &QCheckBox::toggled, this, &WorldPanel::report);
    return box;
}

// the dock's counts are intervals in steps, 0 shown as "off"
QSpinBox* WorldPanel::addSteps(QFormLayout* form, const QString& name, const QString& label) {
    auto* box = new StepsBox(this);
    box->setObjectName(name);
    box->setRange(-int(kTyped), int(kTyped));
    form->addRow(label, box);
    connect(box, &QSpinBox::editingFinished, this, &WorldPanel::report);
    return box;
}

void WorldPanel::load(const Params& p) {
    m_loading = true;   // setting a box reports it as a change: not an edit here
    for (const Box& b : m_boxes) {
        if (auto* n = qobject_cast<QDoubleSpinBox*>(b.widget)) n->setValue(b.def->get(p));
        else if (auto* i = qobject_cast<QSpinBox*>(b.widget)) i->setValue(int(b.def->get(p)));
        else if (auto* c = qobject_cast<QCheckBox*>(b.widget)) c->setChecked(b.def->get(p) != 0);
    }
    m_integrator->setCurrentIndex(int(p.integrator));
    m_gravityZ->setValue(p.gravity.z());
    m_loading = false;
}

void WorldPanel::report() {
    if (m_loading || !m_current) return;
    Params p = m_current();
    for (const Box& b : m_boxes) {
        if (auto* n = qobject_cast<QDoubleSpinBox*>(b.widget)) b.def->set(p, editedValue(n, b.def->get(p)));
        else if (auto* i = qobject_cast<QSpinBox*>(b.widget)) b.def->set(p, i->value());
        else if (auto* c = qobject_cast<QCheckBox*>(b.widget)) b.def->set(p, c->isChecked());
    }
    p.integrator = IntegratorKind(m_integrator->currentIndex());
    p.gravity.z() = editedValue(m_gravityZ, p.gravity.z());
    emit edited(p);
}

}  // namespace surfel::app
