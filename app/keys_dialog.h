// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Help > Keys and Mouse: every shortcut of the window, read from its
/// actions so that the list cannot go stale, and the view's mouse bindings.

#include <QString>

class QDialog;
class QMainWindow;

namespace surfel::app {

/// The list as HTML tables: the keys by menu (actions outside the menus
/// last), then the mouse.
QString keysAndMouseHtml(const QMainWindow& window);
/// Shows the list in a dialog that does not block the editor (object name
/// "keysDialog"); a second call raises the one already open.
QDialog* showKeysAndMouse(QMainWindow& window);

}  // namespace surfel::app
