// SPDX-License-Identifier: GPL-3.0-or-later
#include "keys_dialog.h"

#include "view_input.h"

#include <QAction>
#include <QDialog>
#include <QDialogButtonBox>
#include <QMainWindow>
#include <QMenu>
#include <QMenuBar>
#include <QSet>
#include <QTextBrowser>
#include <QVBoxLayout>

namespace surfel::app {

namespace {

QString plain(QString text) {
    return text.remove('&').remove(QChar(0x2026)).trimmed();   // mnemonics and the ellipsis of "Open…"
}

QString row(const QString& keys, const QString& what) {
    return "<tr><td><b>" + keys.toHtmlEscaped() + "</b></td><td>" + what.toHtmlEscaped() + "</td></tr>";
}

/// The actions with a shortcut in `menu` and its submenus, as table rows.
void addMenu(const QMenu* menu, const QString& path, QString& rows, QSet<const QAction*>& listed) {
    for (const QAction* a : menu->actions()) {
        if (const QMenu* sub = a->menu()) {
            addMenu(sub, path + " > " + plain(sub->title()), rows, listed);
            continue;
        }
        if (a->shortcut().isEmpty() || listed.contains(a)) continue;
        listed.insert(a);
        rows += row(a->shortcut().toString(QKeySequence::NativeText), path + ": " + plain(a->text()));
    }
}

}  // namespace

QString keysAndMouseHtml(const QMainWindow& window) {
    QString rows;
    QSet<const QAction*> listed;
    for (const QAction* a : window.menuBar()->actions())
        if (a->menu()) addMenu(a->menu(), plain(a->menu()->title()), rows, listed);
    for (const QAction* a : window.findChildren<QAction*>())   // shortcuts of no menu are keys all the same
        if (!a->shortcut().isEmpty() && !listed.contains(a)) {
            listed.insert(a);
            rows += row(a->shortcut().toString(QKeySequence::NativeText), plain(a->text()));
        }
    QString mouse;
    for (const auto& [gesture, what] : ViewInput::mouseBindings()) mouse += row(gesture, what);
    return "<h3>Keys</h3><table cellspacing=4>" + rows + "</table><h3>Mouse (in the view)</h3><table cellspacing=4>" +
           mouse + "</table>";
}

QDialog* showKeysAndMouse(QMainWindow& window) {
    auto* dialog = window.findChild<QDialog*>("keysDialog", Qt::FindDirectChildrenOnly);
    if (!dialog) {
        dialog = new QDialog(&window);
        dialog->setObjectName("keysDialog");
        dialog->setWindowTitle("Keys and Mouse — Surfel");
        auto* text = new QTextBrowser(dialog);
        text->setObjectName("keysText");
        auto* buttons = new QDialogButtonBox(QDialogButtonBox::Close, dialog);
        QObject::connect(buttons, &QDialogButtonBox::rejected, dialog, &QDialog::hide);
        auto* layout = new QVBoxLayout(dialog);
        layout->addWidget(text);
        layout->addWidget(buttons);
        dialog->resize(520, 600);
    }
    // built afresh each time: shortcuts may have changed since
    dialog->findChild<QTextBrowser*>("keysText")->setHtml(keysAndMouseHtml(window));
    dialog->show();
    dialog->raise();
    return dialog;
}

}  // namespace surfel::app
