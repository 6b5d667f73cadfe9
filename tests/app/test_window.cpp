// SPDX-License-Identifier: GPL-3.0-or-later
// The editor's window as a whole, offscreen: it fits a small screen, every
// panel can be hidden and shown, what it remembers comes back at the next
// start, Esc cancels a stroke, and the menus and Help list every key.
#include "app/keys_dialog.h"
#include "app/main_window.h"
#include "editor_harness.h"

#include <QComboBox>
#include <QDialog>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QMenu>
#include <QScrollArea>
#include <QMenuBar>
#include <QSettings>
#include <QStatusBar>
#include <QTemporaryDir>
#include <QTextBrowser>
#include <QTimer>
#include <QToolBar>
#include <QtTest>

using namespace surfel;
using namespace surfel::model;
using namespace surfel::test;

class TestWindow : public QObject {
    Q_OBJECT
private slots:
    void initTestCase();
    void init();
    void cleanup();
    void fitsASmallScreen();
    void everyPanelCanBeHiddenAndShown();
    void chosenSolidFitsTheToolDock();
    void settingsSurviveARestart();
    void escCancelsAStroke();
    void toolShortcutsAreShownAndUnique();
    void keysDialogListsEveryShortcut();
    void examplesIncludeTheHandleAndAreTitledByName();

private:
    std::unique_ptr<app::MainWindow> open();
    QPointF pixelOf(int index) const;
    std::unique_ptr<app::MainWindow> m_window;
    QTemporaryDir m_settings;
};

void TestWindow::initTestCase() {
    // a scratch settings file: the tests neither read nor change the user's
    QVERIFY(m_settings.isValid());
    QCoreApplication::setOrganizationName("SurfelTest");
    QCoreApplication::setApplicationName("test_window");
    QSettings::setPath(QSettings::NativeFormat, QSettings::UserScope, m_settings.path());
    QSettings::setPath(QSettings::NativeFormat, QSettings::SystemScope, m_settings.path() + "/system");
}

std::unique_ptr<app::MainWindow> TestWindow::open() {
    auto w = std::make_unique<app::MainWindow>();
    w->setAskBeforeClosing(false);
    w->show();
    if (!QTest::qWaitForWindowExposed(w.get())) qWarning("the window was not exposed");
    return w;
}

void TestWindow::init() {
    QSettings().clear();   // each test starts as a first start
    m_window = open();
    // pause: the world changes only by what the test does, so it can be compared exactly
    m_window->action("sim.run")->trigger();
    QVERIFY(!m_window->document().host().running());
    settle(*m_window);
}

void TestWindow::cleanup() { m_window.reset(); }

QPointF TestWindow::pixelOf(int index) const {
    const Vec3 s = m_window->view().camera().project(m_window->view().currentSnapshot()->p[index]);
    return QPointF(s.x(), s.y()) / m_window->view().widget()->devicePixelRatioF();
}

void TestWindow::fitsASmallScreen() {
    const QList<QDockWidget*> docks = m_window->findChildren<QDockWidget*>();
    QCOMPARE(docks.size(), 3);
    for (QDockWidget* d : docks) QVERIFY2(d->isVisible() || m_window->tabifiedDockWidgets(d).size() > 0, qPrintable(d->objectName()));
    const QSize hint = m_window->minimumSizeHint(), least = m_window->minimumSize();
    qInfo("minimum size hint %dx%d, minimum size %dx%d", hint.width(), hint.height(), least.width(), least.height());
    QVERIFY(hint.width() <= 1024 && hint.height() <= 700);
    QVERIFY(least.width() <= 1024 && least.height() <= 700);
    // at that size the status bar is inside the window and no two docks overlap
    m_window->resize(1024, 700);
    QTRY_COMPARE(m_window->size(), QSize(1024, 700));
    QVERIFY(m_window->rect().contains(m_window->statusBar()->geometry()));
    // (a dock behind another's tab is moved out of the window, not hidden)
    auto shown = [](QDockWidget* d) { return d->isVisible() && !d->visibleRegion().isEmpty(); };
    QCOMPARE(std::count_if(docks.begin(), docks.end(), shown), 2);
    for (QDockWidget* a : docks) {
        if (!shown(a)) continue;
        const QRect g = a->geometry();
        QVERIFY2(m_window->rect().contains(g), qPrintable(QString("%1 at %2,%3 %4x%5").arg(a->objectName()).arg(g.x()).arg(g.y()).arg(g.width()).arg(g.height())));
        for (QDockWidget* b : docks)
            if (a != b && shown(b)) QVERIFY2(!a->geometry().intersects(b->geometry()), qPrintable(a->objectName() + " " + b->objectName()));
    }
}

// On a 1366x768 screen the Tool dock grows (out of the World dock) to show
// the Solid tool's settings and the chosen solid's numbers without scrolling.
void TestWindow::chosenSolidFitsTheToolDock() {
    m_window->resize(1366, 768 - 40);   // a laptop screen less a panel
    QTRY_COMPARE(m_window->size(), QSize(1366, 728));
    QVERIFY(m_window->selectTool("solid"));
    m_window->findChild<QComboBox*>("tool.solid.shape")->setCurrentIndex(3);   // a box: three size rows
    QWidget* view = m_window->view().widget();
    settle(*m_window);
    click(view, QPointF(view->width() / 2.0, view->height() / 2.0));
    settle(*m_window);
    auto* last = m_window->findChild<QDoubleSpinBox*>("solid.size.2");
    QVERIFY(last && last->isVisible());
    auto* area = qobject_cast<QScrollArea*>(m_window->findChild<QDockWidget*>("toolProperties")->widget());
    QVERIFY(area);
    auto fits = [&] {
        const QRect shown = QRect(last->mapTo(area->viewport(), QPoint(0, 0)), last->size());
        return area->viewport()->rect().contains(shown);
    };
    QTRY_VERIFY(fits());   // the dock grows once the rows are laid out
    QVERIFY(m_window->findChild<QDockWidget*>("properties")->height() > 150);   // the World dock is left room
    const QSize least = m_window->minimumSize();
    QVERIFY(least.width() <= 1024 && least.height() <= 700);
}

void TestWindow::everyPanelCanBeHiddenAndShown() {
    QMenu* panels = nullptr;
    for (QMenu* m : m_window->menuBar()->findChildren<QMenu*>())
        if (m->title() == "&Panels") panels = m;
    QVERIFY(panels);
    QList<QWidget*> all;
    for (QDockWidget* d : m_window->findChildren<QDockWidget*>()) all << d;
    for (QToolBar* b : m_window->findChildren<QToolBar*>()) all << b;
    QCOMPARE(all.size(), 4);
    for (QWidget* w : all) {
        QAction* toggle = m_window->action("view.panel." + w->objectName());
        QVERIFY2(toggle && panels->actions().contains(toggle), qPrintable(w->objectName()));
        if (auto* d = qobject_cast<QDockWidget*>(w)) d->raise();   // a tabbed dock shows when raised
        QTRY_VERIFY(w->isVisible());
        QVERIFY(toggle->isChecked());
        toggle->trigger();
        QTRY_VERIFY(!w->isVisible());
        QVERIFY(!toggle->isChecked());
        toggle->trigger();
        if (auto* d = qobject_cast<QDockWidget*>(w)) d->raise();
        QTRY_VERIFY(w->isVisible());
        QVERIFY(toggle->isChecked());
    }
}

void TestWindow::settingsSurviveARestart() {
    app::MainWindow& w = *m_window;
    w.action("view.flat")->trigger();
    QVERIFY(w.selectTool("cut"));
    auto* width = w.findChild<QDoubleSpinBox*>("tool.cut.width");
    QVERIFY(width);
    width->setValue(2.5);   // through the Tool dock, as a person sets it
    auto* tool = w.findChild<QDockWidget*>("toolProperties");
    w.addDockWidget(Qt::LeftDockWidgetArea, tool);
    w.action("view.panel.solver")->trigger();   // hidden
    w.resize(780, 560);   // within the offscreen screen (800x600), which a restored geometry is fitted to
    QTRY_COMPARE(w.size(), QSize(780, 560));
    QVERIFY(w.close());
    m_window.reset();

    m_window = open();
    app::MainWindow& again = *m_window;
    QCOMPARE(again.view().mode(), render::RenderMode::Flat);
    QVERIFY(again.action("view.flat")->isChecked());
    QVERIFY(again.selectTool("cut"));
    QCOMPARE(again.currentTool()->param("width"), 2.5);
    QCOMPARE(again.findChild<QDoubleSpinBox*>("tool.cut.width")->value(), 2.5);
    QCOMPARE(again.dockWidgetArea(again.findChild<QDockWidget*>("toolProperties")), Qt::LeftDockWidgetArea);
    QVERIFY(!again.findChild<QDockWidget*>("solver")->isVisible());
    QVERIFY(!again.action("view.panel.solver")->isChecked());
    QCOMPARE(again.size(), QSize(780, 560));
}

void TestWindow::escCancelsAStroke() {
    QVERIFY(QTest::qWaitForWindowActive(m_window.get()));
    QWidget* view = m_window->view().widget();
    // a stroke that moves particles (Move) and one that adds them (Stretch)
    for (const char* name : {"move", "stretch"}) {
        const SnapshotPtr before = settle(*m_window);
        const int undoSteps = m_window->document().undoStack().count();
        QVERIFY(m_window->selectTool(name));
        const QPointF from = pixelOf(210), to = from + QPointF(60, -40);
        mouse(view, QEvent::MouseButtonPress, from, Qt::LeftButton, Qt::LeftButton);
        for (int k = 1; k <= 6; ++k)
            mouse(view, QEvent::MouseMove, from + (to - from) * (k / 6.0), Qt::NoButton, Qt::LeftButton);
        QVERIFY(m_window->currentTool()->dragging());
        const SnapshotPtr during = settle(*m_window);
        QVERIFY2(during->p != before->p, name);   // the stroke did something
        QTest::keyClick(view, Qt::Key_Escape);
        QVERIFY(!m_window->currentTool()->dragging());
        mouse(view, QEvent::MouseMove, to + QPointF(20, 0), Qt::NoButton, Qt::LeftButton);   // the rest of the drag does nothing
        mouse(view, QEvent::MouseButtonRelease, to + QPointF(20, 0), Qt::LeftButton, Qt::NoButton);
        const SnapshotPtr after = settle(*m_window);
        QCOMPARE(after->id, before->id);
        QCOMPARE(after->p, before->p);
        QCOMPARE(after->q, before->q);
        QCOMPARE(after->flags, before->flags);   // the stroke's pins are gone too
        QCOMPARE(m_window->document().undoStack().count(), undoSteps);   // and it left no undo step
    }
}

void TestWindow::toolShortcutsAreShownAndUnique() {
    QMenu* tools = nullptr;
    for (QAction* a : m_window->menuBar()->actions())
        if (a->menu() && a->menu()->title() == "&Tools") tools = a->menu();
    QVERIFY(tools);
    const QList<QAction*> palette = m_window->findChild<QToolBar*>("tools")->actions();
    QCOMPARE(palette.size(), 11);
    for (QAction* a : palette) {
        QVERIFY2(!a->shortcut().isEmpty(), qPrintable(a->objectName()));
        QVERIFY(a->toolTip().contains("(" + a->shortcut().toString(QKeySequence::NativeText) + ")"));
        QVERIFY(tools->actions().contains(a));
    }
    // no key does two things
    QMap<QKeySequence, QString> owner;
    for (QAction* a : m_window->findChildren<QAction*>()) {
        if (a->shortcut().isEmpty()) continue;
        QVERIFY2(!owner.contains(a->shortcut()), qPrintable(a->objectName() + " and " + owner.value(a->shortcut())));
        owner[a->shortcut()] = a->objectName();
    }
    // the key chooses the tool
    QVERIFY(QTest::qWaitForWindowActive(m_window.get()));
    QTest::keyClick(m_window->view().widget(), Qt::Key_C);
    QCOMPARE(m_window->currentTool()->name(), QString("cut"));
}

void TestWindow::keysDialogListsEveryShortcut() {
    m_window->action("help.keys")->trigger();
    auto* dialog = m_window->findChild<QDialog*>("keysDialog");
    QVERIFY(dialog);
    QTRY_VERIFY(dialog->isVisible());
    QVERIFY(dialog->findChild<QTextBrowser*>("keysText")->toPlainText().contains("Mouse (in the view)"));
    // each action with a shortcut has a row: its key, then its menu and name
    const QString html = app::keysAndMouseHtml(*m_window);
    int keys = 0;
    for (QAction* a : m_window->findChildren<QAction*>()) {
        if (a->shortcut().isEmpty()) continue;
        ++keys;
        const QString label = QString(a->text()).remove('&').remove(QChar(0x2026)).trimmed();
        const QString key = a->shortcut().toString(QKeySequence::NativeText).toHtmlEscaped();
        const QRegularExpression row("<b>" + QRegularExpression::escape(key) + "</b></td><td>[^<]*" +
                                     QRegularExpression::escape(label.toHtmlEscaped()) + "</td>");
        QVERIFY2(html.contains(row), qPrintable(a->objectName()));
    }
    QVERIFY(keys >= 30);
    for (const char* gesture : {"orbit", "pan", "zoom", "cancel"}) QVERIFY2(html.contains(gesture), gesture);
}

void TestWindow::examplesIncludeTheHandleAndAreTitledByName() {
    QVERIFY(QFile::exists(":/scenes/handle.surfel"));
    QAction* handle = m_window->action("file.example.handle");
    QVERIFY(handle);
    handle->trigger();
    QVERIFY(m_window->lastError().isEmpty());
    QCOMPARE(m_window->windowTitle(), QString("handle (example)[*] — Surfel"));
    QVERIFY(settle(*m_window)->size() > 0);
    m_window->action("file.example.weld")->trigger();
    QCOMPARE(m_window->windowTitle(), QString("weld (example)[*] — Surfel"));
    const int weldSize = settle(*m_window)->size();
    m_window->action("sim.reset")->trigger();   // back to the example's start, not to File > New's sheet
    QCOMPARE(m_window->windowTitle(), QString("weld (example)[*] — Surfel"));
    QCOMPARE(settle(*m_window)->size(), weldSize);
    // saving an example asks where to: it is not written back into the program
    QString asked;
    QTimer::singleShot(0, this, [&] {
        QTRY_VERIFY(QApplication::activeModalWidget());
        asked = QApplication::activeModalWidget()->metaObject()->className();
        qobject_cast<QDialog*>(QApplication::activeModalWidget())->reject();
    });
    m_window->action("file.save")->trigger();
    QCOMPARE(asked, QString("QFileDialog"));
    QVERIFY(m_window->document().path().isEmpty());
    QCOMPARE(m_window->windowTitle(), QString("weld (example)[*] — Surfel"));
    // File > New is untitled again
    m_window->action("file.new")->trigger();
    QCOMPARE(m_window->windowTitle(), QString("untitled[*] — Surfel"));
}

QTEST_MAIN(TestWindow)
#include "test_window.moc"
