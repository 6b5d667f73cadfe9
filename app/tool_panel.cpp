// SPDX-License-Identifier: GPL-3.0-or-later
#include "tool_panel.h"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QLabel>

namespace surfel::app {

ToolPanel::ToolPanel(QWidget* parent) : QWidget(parent), m_form(new QFormLayout(this)) {}

void ToolPanel::setTool(tools::Tool* tool) {
    while (m_form->rowCount() > 0) m_form->removeRow(0);
    if (!tool) return;
    if (tool->params().empty()) m_form->addRow(new QLabel(tool->label() + " has no settings.", this));
    for (const tools::ToolParam& p : tool->params()) {
        const QString name = "tool." + tool->name() + "." + p.key;
        if (!p.choices.isEmpty()) addChoice(tool, p, name);
        else addNumber(tool, p, name);
    }
}

void ToolPanel::addChoice(tools::Tool* tool, const tools::ToolParam& p, const QString& name) {
    auto* box = new QComboBox(this);
    box->setObjectName(name);
    box->addItems(p.choices);
    box->setCurrentIndex(int(p.value));
    connect(box, &QComboBox::currentIndexChanged, this, [tool, key = p.key](int i) { tool->setParam(key, i); });
    m_form->addRow(p.label, box);
}

void ToolPanel::addNumber(tools::Tool* tool, const tools::ToolParam& p, const QString& name) {
    auto* box = new QDoubleSpinBox(this);
    box->setObjectName(name);
    box->setRange(p.lo, p.hi);
    box->setSingleStep(p.step);
    box->setDecimals(3);
    box->setValue(p.value);
    connect(box, &QDoubleSpinBox::valueChanged, this, [tool, key = p.key](double v) { tool->setParam(key, v); });
    m_form->addRow(p.label, box);
}

}  // namespace surfel::app
