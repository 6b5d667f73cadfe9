// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// The Tool dock: the current tool's settings, edited in place (the tool
/// reads them at its next stroke). Each box is named tool.<tool>.<key>
/// (tests and scripts find them by name).

#include "tools/tool.h"

#include <QWidget>

class QFormLayout;

namespace surfel::app {

class ToolPanel : public QWidget {
    Q_OBJECT
public:
    explicit ToolPanel(QWidget* parent = nullptr);

    /// Replaces the rows with `tool`'s settings (none for null).
    void setTool(tools::Tool* tool);

private:
    void addChoice(tools::Tool* tool, const tools::ToolParam& p, const QString& name);
    void addNumber(tools::Tool* tool, const tools::ToolParam& p, const QString& name);

    QFormLayout* m_form;
};

}  // namespace surfel::app
