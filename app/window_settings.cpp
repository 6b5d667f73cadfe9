// SPDX-License-Identifier: GPL-3.0-or-later
#include "window_settings.h"

#include <QMainWindow>
#include <QSettings>

namespace surfel::app::window_settings {

namespace {
// bumped when the docks change so much that an old layout no longer fits
constexpr int kLayoutVersion = 1;
}  // namespace

void save(const QMainWindow& window, const QString& renderMode, const Tools& tools) {
    QSettings s;
    s.setValue("window/geometry", window.saveGeometry());
    s.setValue("window/state", window.saveState(kLayoutVersion));
    s.setValue("view/mode", renderMode);
    for (const auto& t : tools)
        for (const tools::ToolParam& p : t->params()) s.setValue("tools/" + t->name() + "/" + p.key, p.value);
}

QString restore(QMainWindow& window, const Tools& tools) {
    QSettings s;
    if (s.contains("window/geometry")) window.restoreGeometry(s.value("window/geometry").toByteArray());
    if (s.contains("window/state")) window.restoreState(s.value("window/state").toByteArray(), kLayoutVersion);
    for (const auto& t : tools)
        for (const tools::ToolParam& p : t->params()) {   // setParam changes values only
            bool ok = false;
            const double v = s.value("tools/" + t->name() + "/" + p.key).toDouble(&ok);
            if (ok) t->setParam(p.key, v);
        }
    return s.value("view/mode").toString();
}

}  // namespace surfel::app::window_settings
