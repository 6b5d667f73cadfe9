// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// What the editor remembers between sessions (QSettings, under the
/// application's organisation and name): the window's geometry and dock
/// layout, the view's render mode and every tool's settings.

#include "tools/tool.h"

#include <QString>
#include <memory>
#include <vector>

class QMainWindow;

namespace surfel::app::window_settings {

using Tools = std::vector<std::unique_ptr<tools::Tool>>;

/// Saves the layout (docks and tool bars by object name), the render mode's
/// name and each tool setting as tools/<tool>/<key>.
void save(const QMainWindow& window, const QString& renderMode, const Tools& tools);
/// Restores what save() kept (settings of tools or keys no longer known
/// are skipped, values are clamped to the setting's range); returns the
/// render mode's name, empty when none was saved.
QString restore(QMainWindow& window, const Tools& tools);

}  // namespace surfel::app::window_settings
