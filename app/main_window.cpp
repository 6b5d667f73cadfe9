// SPDX-License-Identifier: GPL-3.0-or-later
#include "main_window.h"

#include "jobs.h"
#include "keys_dialog.h"
#include "solid_panel.h"
#include "solver_panel.h"
#include "tool_panel.h"
#include "window_settings.h"
#include "world_panel.h"

#include "model/io/scene_file.h"

#include <QCloseEvent>
#include <QDateTime>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QMenuBar>
#include <QMessageBox>
#include <QScrollArea>
#include <QScrollBar>
#include <QSettings>
#include <QStatusBar>
#include <QToolBar>
#include <QVBoxLayout>

namespace surfel::app {

using namespace surfel::model;

namespace {

const QString kDefaultScene = ":/scenes/default.surfel";
/// The embedded examples of File > Open Example: the paper's figures, each with a timeline.
const char* const kExamples[] = {"weld", "cut", "crease", "stretch", "handle", "sphere-to-torus", "drape"};

/// Palette shortcuts: single keys, clear of the render modes (1-6), F (frame
/// selected), Space (run) and the Ctrl combinations of the menus.
const std::map<QString, QString>& toolKeys() {
    static const std::map<QString, QString> keys = {
        {"select", "S"}, {"add", "A"},  {"move", "G"},  {"orient", "R"},  {"delete", "X"}, {"solid", "O"},
        {"weld", "W"},   {"cut", "C"},  {"crease", "E"}, {"stretch", "T"}, {"heat", "H"},
    };
    return keys;
}

/// A dock's contents in a scroll area: on a short screen a long panel
/// scrolls instead of pushing the window's minimum size past the screen.
QScrollArea* scrolled(QWidget* content, QWidget* parent) {
    auto* area = new QScrollArea(parent);
    area->setWidgetResizable(true);
    area->setFrameShape(QFrame::NoFrame);
    area->setWidget(content);
    return area;
}

/// Wide enough for the contents, so that only the height scrolls.
void fitWidth(QScrollArea* area) {
    area->setMinimumWidth(area->widget()->minimumSizeHint().width() + area->verticalScrollBar()->sizeHint().width());
}

}  // namespace

MainWindow::MainWindow(const QString& path, QWidget* parent) : QMainWindow(parent), m_tools(tools::makeTools()) {
    m_jobs = new Jobs({[this] { return m_doc.get(); }, this,
                       [this](const QString& message, int ms) { statusBar()->showMessage(message, ms); },
                       [this](const QString& message) { showError(message); }},
                      this);
    m_view = views::createSceneView(this);
    setCentralWidget(m_view->widget());
    buildMenus();
    buildPalette();
    buildToolPanel();
    buildProperties();
    buildSolverPanel();
    // the long World dock and the Solver's plots share the space below the
    // Tool dock, which gets about what the longest tool's settings need
    auto* tool = findChild<QDockWidget*>("toolProperties");
    auto* world = findChild<QDockWidget*>("properties");
    tabifyDockWidget(world, findChild<QDockWidget*>("solver"));
    world->raise();
    resizeDocks({tool, world}, {250, 450}, Qt::Vertical);   // shares: the window is sized to the screen after
    buildWindowMenus();
    m_countLabel = new QLabel(this);
    m_rateLabel = new QLabel(this);
    m_energyLabel = new QLabel(this);
    m_timelineLabel = new QLabel(this);
    statusBar()->addPermanentWidget(m_timelineLabel);
    statusBar()->addPermanentWidget(m_countLabel);
    statusBar()->addPermanentWidget(m_rateLabel);
    statusBar()->addPermanentWidget(m_energyLabel);
    connect(&m_statusTimer, &QTimer::timeout, this, &MainWindow::updateStatus);
    m_statusTimer.start(500);
    m_autosave = std::make_unique<Autosaver>();
    connect(&m_autosaveTimer, &QTimer::timeout, this, &MainWindow::autosaveNow);
    m_autosaveTimer.start(Autosaver::defaultIntervalMs());
    resize(1200, 800);
    if (const QString mode = window_settings::restore(*this, m_tools); !mode.isEmpty())
        if (QAction* a = action("view." + mode)) a->trigger();
    if (path.isEmpty() || !openScene(path))
        if (!openScene(kDefaultScene)) setDocument(std::make_unique<Document>(World()));   // never without a document
    selectTool("select");
}

MainWindow::~MainWindow() {
    m_solidPanel->setDocument(nullptr);   // the document's undo stack signals as it goes
    m_worldPanel->detach();               // a focused box reports as the window closes
    m_input.reset();
    m_view->setSource({});
}

QAction* MainWindow::action(const QString& name) const { return findChild<QAction*>(name); }

void MainWindow::buildMenus() {
    auto add = [this](QMenu* menu, const QString& name, const QString& text, QKeySequence key, auto slot) {
        QAction* a = menu->addAction(text);
        a->setObjectName(name);
        if (!key.isEmpty()) a->setShortcut(key);
        connect(a, &QAction::triggered, this, slot);
        return a;
    };
    QMenu* file = menuBar()->addMenu("&File");
    add(file, "file.new", "&New", QKeySequence::New, [this] {
        if (maybeSave()) openScene(kDefaultScene);
    });
    add(file, "file.open", "&Open…", QKeySequence::Open, [this] {
        if (!maybeSave()) return;
        const QString p = QFileDialog::getOpenFileName(this, "Open scene", {}, "Surfel scenes (*.surfel *.json)");
        if (!p.isEmpty()) openScene(p);
    });
    m_recentMenu = file->addMenu("Open &Recent");
    // the paper's figures, each with a timeline (Simulation > Play Timeline)
    QMenu* examples = file->addMenu("Open E&xample");
    for (const char* name : kExamples)
        add(examples, QString("file.example.") + name, name, QKeySequence(), [this, name] {
            if (maybeSave()) openScene(QString(":/scenes/%1.surfel").arg(name));
        });
    add(file, "file.save", "&Save", QKeySequence::Save, [this] {
        if (m_doc->path().isEmpty() || m_doc->path().startsWith(":")) action("file.saveAs")->trigger();
        else saveTo(m_doc->path());
    });
    add(file, "file.saveAs", "Save &As…", QKeySequence::SaveAs, [this] {
        // beside the scene open (a resource or an untitled scene: the working folder)
        const QString here = m_doc->path().startsWith(":") ? QString() : m_doc->path();
        const QString p = QFileDialog::getSaveFileName(this, "Save scene", here, "Surfel scenes (*.surfel)");
        if (!p.isEmpty()) saveTo(p);
    });
    file->addSeparator();
    add(file, "file.importPoints", "Import &Points…", QKeySequence(), [this] { m_jobs->importPoints(); });
    add(file, "file.importSolid", "Import &Solid…", QKeySequence(), [this] { m_jobs->importSolid(); });
    add(file, "file.exportMesh", "&Export Mesh…", QKeySequence("Ctrl+E"), [this] { m_jobs->exportMesh(); });
    QMenu* surface = menuBar()->addMenu("S&urface");
    add(surface, "surface.fit", "&Fit to Points", QKeySequence("Ctrl+Shift+F"), [this] { m_jobs->fitPoints(); });
    add(surface, "surface.releaseHolds", "&Release Holds", QKeySequence(), [this] { releaseHolds(); });
    file->addSeparator();
    add(file, "file.quit", "&Quit", QKeySequence::Quit, [this] { close(); });
    rebuildRecentMenu();

    QMenu* edit = menuBar()->addMenu("&Edit");
    QAction* undo = edit->addAction("&Undo");
    undo->setObjectName("edit.undo");
    undo->setShortcut(QKeySequence::Undo);
    // the World dock shows what undo and redo restored (a parameter change)
    connect(undo, &QAction::triggered, this, [this] { m_doc->undo(); loadPropertiesFromWorld(); });
    QAction* redo = edit->addAction("&Redo");
    redo->setObjectName("edit.redo");
    redo->setShortcut(QKeySequence::Redo);
    connect(redo, &QAction::triggered, this, [this] { m_doc->redo(); loadPropertiesFromWorld(); });
    edit->addSeparator();
    add(edit, "edit.selectAll", "Select &All", QKeySequence::SelectAll, [this] {
        const SnapshotPtr s = m_view->currentSnapshot();
        if (!s) return;
        m_doc->selection() = std::set<ParticleId>(s->id.begin(), s->id.end());
        m_view->setSelection(m_doc->selection());
    });
    add(edit, "edit.delete", "&Delete", QKeySequence::Delete, [this] { deleteSelection(); });
    add(edit, "edit.cancelStroke", "&Cancel Stroke", QKeySequence(Qt::Key_Escape), [this] {
        if (m_input) m_input->cancelDrag();
    });

    QMenu* view = m_viewMenu = menuBar()->addMenu("&View");
    m_modeGroup = new QActionGroup(this);
    const char* labels[] = {"&Points", "&Axes", "&Discs", "&Wireframe", "&Flat", "&Smooth"};
    for (int m = 0; m < 6; ++m) {
        QAction* a = view->addAction(labels[m]);
        a->setObjectName(QString("view.") + render::toString(render::RenderMode(m)));
        a->setCheckable(true);
        a->setShortcut(QKeySequence(QString::number(m + 1)));
        m_modeGroup->addAction(a);
        connect(a, &QAction::triggered, this, [this, m] { m_view->setMode(render::RenderMode(m)); });
    }
    action("view.smooth")->setChecked(true);
    view->addSeparator();
    add(view, "view.frameAll", "Frame &All", QKeySequence(Qt::Key_Home), [this] { m_view->frameAll(); });
    add(view, "view.frameSelected", "Frame Se&lected", QKeySequence(Qt::Key_F), [this] {
        const SnapshotPtr s = m_view->currentSnapshot();
        if (!s || m_doc->selection().empty()) return m_view->frameAll();
        Vec3 lo = Vec3::Constant(INFINITY), hi = -lo;
        for (int i = 0; i < s->size(); ++i)
            if (m_doc->selection().count(s->id[i])) {
                lo = lo.cwiseMin(s->p[i]);
                hi = hi.cwiseMax(s->p[i]);
            }
        if (lo.allFinite()) m_view->camera().frame(lo - Vec3::Constant(s->params.r0), hi + Vec3::Constant(s->params.r0));
        m_view->refresh();
    });
    auto preset = [this, view](const QString& name, const QString& text, QKeySequence key, double yaw, double pitch) {
        QAction* a = view->addAction(text);
        a->setObjectName(name);
        a->setShortcut(key);
        connect(a, &QAction::triggered, this, [this, yaw, pitch] {
            m_view->camera().yaw = yaw;
            m_view->camera().pitch = pitch;
            m_view->refresh();
        });
    };
    preset("view.front", "Front", QKeySequence("Ctrl+1"), -M_PI / 2, 0);
    preset("view.side", "Side", QKeySequence("Ctrl+3"), 0, 0);
    preset("view.top", "Top", QKeySequence("Ctrl+7"), -M_PI / 2, 1.55);

    QMenu* sim = menuBar()->addMenu("&Simulation");
    QAction* run = add(sim, "sim.run", "&Run", QKeySequence(Qt::Key_Space), [this](bool on) {
        m_doc->host().setRunning(on);
    });
    run->setCheckable(true);
    run->setChecked(true);   // the editor starts with the simulation running
    add(sim, "sim.step", "S&tep", QKeySequence("Ctrl+T"), [this] { m_doc->host().stepOnce(); });
    QAction* play = add(sim, "sim.playTimeline", "&Play Timeline", QKeySequence("Ctrl+P"), [this](bool on) {
        m_doc->edit([on](World& w) {
            if (on && w.timelineDone()) w.setTimelineClock(0);   // played out: from the start again
            w.setPlaying(on && !w.timeline().empty());
        });
        if (on) {   // a timeline plays in simulated time: the solver must run
            action("sim.run")->setChecked(true);
            m_doc->host().setRunning(true);
        }
    });
    play->setCheckable(true);
    add(sim, "sim.reset", "Reset to &Last Saved", QKeySequence(), [this] {
        const QString p = !m_doc->path().isEmpty() ? m_doc->path()
                          : !m_example.isEmpty()   ? ":/scenes/" + m_example + ".surfel"
                                                   : kDefaultScene;
        openScene(p);
    });
}

void MainWindow::buildPalette() {
    QToolBar* bar = addToolBar("Tools");
    bar->setObjectName("tools");
    bar->setToolButtonStyle(Qt::ToolButtonTextUnderIcon);
    bar->setIconSize(QSize(32, 32));
    m_toolGroup = new QActionGroup(this);
    QMenu* menu = menuBar()->addMenu("&Tools");   // the same actions: the keys work with the bar hidden
    for (const auto& t : m_tools) {
        QAction* a = bar->addAction(QIcon(":/icons/" + t->name() + ".png"), t->label());
        a->setObjectName("tool." + t->name());
        a->setCheckable(true);
        const auto key = toolKeys().find(t->name());
        if (key != toolKeys().end()) a->setShortcut(QKeySequence(key->second));
        a->setToolTip(t->label() + " tool" +
                      (a->shortcut().isEmpty() ? QString() : " (" + a->shortcut().toString(QKeySequence::NativeText) + ")"));
        menu->addAction(a);
        m_toolGroup->addAction(a);
        connect(a, &QAction::triggered, this, [this, name = t->name()] { selectTool(name); });
    }
}

bool MainWindow::selectTool(const QString& name) {
    for (const auto& t : m_tools)
        if (t->name() == name) {
            if (m_input) m_input->setTool(t.get());
            if (QAction* a = action("tool." + name)) a->setChecked(true);
            showToolParams(t.get());
            return true;
        }
    return false;
}

void MainWindow::buildToolPanel() {
    auto* dock = new QDockWidget("Tool", this);
    dock->setObjectName("toolProperties");
    auto* content = new QWidget(dock);
    auto* layout = new QVBoxLayout(content);
    layout->setContentsMargins(0, 0, 0, 0);
    m_toolPanel = new ToolPanel(content);
    m_solidPanel = new SolidPanel(content);
    connect(m_solidPanel, &SolidPanel::rowsChanged, this, &MainWindow::fitToolDock);
    connect(m_solidPanel, &SolidPanel::refused, this, [this](const QString& why) { statusBar()->showMessage(why, 8000); });
    layout->addWidget(m_toolPanel);
    layout->addWidget(m_solidPanel);
    layout->addStretch();
    m_toolArea = scrolled(content, dock);
    dock->setWidget(m_toolArea);
    addDockWidget(Qt::RightDockWidgetArea, dock);
}

void MainWindow::showToolParams(tools::Tool* tool) {
    if (!m_toolPanel) return;
    m_toolPanel->setTool(tool);
    m_solidPanel->setTool(tool);
    fitToolDock();
}

void MainWindow::fitToolDock() {
    fitWidth(m_toolArea);   // each tool's rows want their own width
    QTimer::singleShot(0, this, &MainWindow::growToolDock);   // once the rows are laid out
}

void MainWindow::growToolDock() {
    // the dock grows (never shrinks, so a height the user chose for it
    // stays) until its rows need no scrolling, up to two thirds of the
    // window's height, taken from the World and Solver docks below it
    auto* dock = findChild<QDockWidget*>("toolProperties");
    if (!dock || !dock->isVisible() || dock->isFloating() || dockWidgetArea(dock) != Qt::RightDockWidgetArea) return;
    QWidget* content = m_toolArea->widget();
    const int want = content->sizeHint().height() + dock->height() - m_toolArea->viewport()->height();
    const int most = 2 * height() / 3;
    // both docks named, so the World dock gives exactly what the Tool dock takes
    if (dock->height() >= want || dock->height() >= most) return;
    const int to = std::min(want, most);
    QDockWidget* below = findChild<QDockWidget*>("properties");
    if (below && !below->isFloating() && dockWidgetArea(below) == Qt::RightDockWidgetArea)
        resizeDocks({dock, below}, {to, dock->height() + below->height() - to}, Qt::Vertical);
    else
        resizeDocks({dock}, {to}, Qt::Vertical);
}

void MainWindow::buildWindowMenus() {
    // every dock and tool bar can be hidden and shown again, even when
    // closed from its title bar
    QMenu* panels = m_viewMenu->addMenu("&Panels");
    auto addPanel = [panels](QAction* toggle, const QString& name) {
        toggle->setObjectName("view.panel." + name);
        panels->addAction(toggle);
    };
    for (QDockWidget* d : findChildren<QDockWidget*>()) addPanel(d->toggleViewAction(), d->objectName());
    for (QToolBar* b : findChildren<QToolBar*>()) addPanel(b->toggleViewAction(), b->objectName());
    QMenu* help = menuBar()->addMenu("&Help");
    QAction* keys = help->addAction("&Keys and Mouse…");
    keys->setObjectName("help.keys");
    keys->setShortcut(QKeySequence::HelpContents);
    connect(keys, &QAction::triggered, this, [this] { showKeysAndMouse(*this); });
}

tools::Tool* MainWindow::currentTool() const { return m_input ? m_input->tool() : nullptr; }

void MainWindow::buildProperties() {
    auto* dock = new QDockWidget("World", this);
    dock->setObjectName("properties");
    m_worldPanel = new WorldPanel([this] { return m_doc ? m_doc->paramsNow() : Params(); }, dock);
    connect(m_worldPanel, &WorldPanel::edited, this, &MainWindow::applyProperties);
    QScrollArea* area = scrolled(m_worldPanel, dock);
    fitWidth(area);
    dock->setWidget(area);
    addDockWidget(Qt::RightDockWidgetArea, dock);
}

void MainWindow::buildSolverPanel() {
    auto* dock = new QDockWidget("Solver", this);
    dock->setObjectName("solver");
    m_solverPanel = new SolverPanel([this] { return m_doc ? m_doc->host().snapshot() : nullptr; }, dock);
    dock->setWidget(scrolled(m_solverPanel, dock));
    addDockWidget(Qt::RightDockWidgetArea, dock);
    connect(&m_solverTimer, &QTimer::timeout, m_solverPanel, &SolverPanel::sample);
    m_solverTimer.start(100);
}

void MainWindow::loadPropertiesFromWorld() { m_worldPanel->load(m_doc->paramsNow()); }

void MainWindow::applyProperties(const Params& p) {
    if (!m_doc || p == m_doc->paramsNow()) return;   // Enter on an unchanged box is no edit
    const auto problems = p.problems();
    if (!problems.empty()) {   // rejected where it is set, with the reason
        loadPropertiesFromWorld();   // first: the dialog below waits, and the box must not show the refused value
        showError("Parameters not applied: " + QString::fromStdString(problems.front()));
        return;
    }
    m_doc->commit("Change parameters", [p](World& w) { w.setParams(p); }, true);   // undo restores them
}

void MainWindow::setDocument(std::unique_ptr<Document> doc, const QString& example) {
    m_example = example;
    if (m_solidPanel) m_solidPanel->setDocument(nullptr);   // before the old document goes
    for (const auto& t : m_tools) t->chooseSolid(0);           // its ids name nothing in the new one
    m_input.reset();
    m_view->setSource({});
    m_doc = std::move(doc);
    Document* d = m_doc.get();
    m_view->setSource([d] { return d->host().snapshot(); });
    m_view->setSelection({});
    m_view->frameAll();
    tools::Tool* tool = nullptr;
    if (QAction* checked = m_toolGroup ? m_toolGroup->checkedAction() : nullptr)
        for (const auto& t : m_tools)
            if ("tool." + t->name() == checked->objectName()) tool = t.get();
    m_input = std::make_unique<ViewInput>(*d, *m_view);
    m_input->setTool(tool);
    connect(d, &Document::changed, this, &MainWindow::updateTitle);
    // strokes, undo and redo change the chosen solid; a click may choose another
    connect(d, &Document::changed, m_solidPanel, &SolidPanel::refresh);
    connect(m_input.get(), &ViewInput::toolReleased, m_solidPanel, &SolidPanel::refresh);
    m_solidPanel->setDocument(d);
    d->host().setRunning(action("sim.run")->isChecked());   // the run state carries over
    loadPropertiesFromWorld();
    if (m_solverPanel) m_solverPanel->clear();
    updateTitle();
}

bool MainWindow::openScene(const QString& name) {
    // ":weld" is short for the embedded ":/scenes/weld.surfel"
    const QString path = name.startsWith(':') && !name.startsWith(":/") ? ":/scenes/" + name.mid(1) + ".surfel" : name;
    try {
        World w = io::loadScene(path);
        // an example keeps no path (saving it asks for one) but is titled by its name
        const bool example = path.startsWith(":/scenes/") && path != kDefaultScene;
        setDocument(std::make_unique<Document>(std::move(w), path.startsWith(":") ? QString() : path),
                    example ? QFileInfo(path).completeBaseName() : QString());
        if (!path.startsWith(":")) rememberRecent(path);
        return true;
    } catch (const io::SceneError& e) {
        showError(QString::fromStdString(e.what()));
        return false;
    }
}

bool MainWindow::saveTo(const QString& path) {
    try {
        m_doc->save(path);
        rememberRecent(path);
        // saved, the recovery file is stale: a session killed before the
        // next autosave would offer the changes just saved, under the name
        // the scene had before a Save As
        autosaveNow();
        statusBar()->showMessage("Saved " + path, 3000);
        return true;
    } catch (const io::SceneError& e) {
        showError(QString::fromStdString(e.what()));
        return false;
    }
}

void MainWindow::showError(const QString& message) {
    m_lastError = message;
    statusBar()->showMessage(message, 8000);
    if (isVisible() && m_askBeforeClosing) QMessageBox::warning(this, "Surfel", message);
}

void MainWindow::updateTitle() {
    const QString name = !m_doc->path().isEmpty() ? QFileInfo(m_doc->path()).fileName()
                         : !m_example.isEmpty()   ? m_example + " (example)"
                                                  : QString("untitled");
    setWindowTitle(name + "[*] — Surfel");
    setWindowModified(m_doc->modified());
}

void MainWindow::updateStatus() {
    const SnapshotPtr s = m_view->currentSnapshot();
    if (!s) return;
    int asleep = 0;
    for (std::uint8_t f : s->flags) asleep += (f & ParticleFlag::Asleep) != 0;
    const qint64 now = QDateTime::currentMSecsSinceEpoch();
    const std::uint64_t steps = m_doc->host().steps();
    const double rate = m_lastStatusMs ? 1000.0 * double(steps - m_lastSteps) / std::max<qint64>(1, now - m_lastStatusMs) : 0;
    m_lastSteps = steps;
    m_lastStatusMs = now;
    m_countLabel->setText(QString("%1 particles, %2 awake").arg(s->size()).arg(s->size() - asleep));
    m_rateLabel->setText(QString("%1 steps/s, frame %2 ms").arg(rate, 0, 'f', 0).arg(m_view->frameMs(), 0, 'f', 1));
    m_solidPanel->follow(s);   // a timeline moving the chosen solid
    m_energyLabel->setText(QString("energy %1").arg(s->potential + s->kinetic, 0, 'g', 6));
    m_timelineLabel->setText(s->timelineEnd > 0 ? QString("timeline %1 / %2%3").arg(std::min(s->timelineClock, s->timelineEnd + 1))
                                                       .arg(s->timelineEnd + 1).arg(s->playing ? " playing" : "")
                                                 : QString());
    if (QAction* play = action("sim.playTimeline"); play && play->isChecked() != s->playing) play->setChecked(s->playing);
    const std::string err = m_doc->host().lastError();
    if (!err.empty()) statusBar()->showMessage(QString::fromStdString(err));
}

void MainWindow::deleteSelection() {
    const std::set<ParticleId> ids = m_doc->selection();
    if (ids.empty()) return;
    m_doc->selection().clear();
    m_view->setSelection({});
    m_doc->commit(QString("Delete %1 particles").arg(ids.size()), [ids](World& w) {
        for (ParticleId id : ids) w.remove(id);
    });
}

// What Stretch let go of stays held by springs (saved with the scene); this
// lets the selection's go, or every one when nothing is selected, as one
// undo step.
void MainWindow::releaseHolds() {
    const std::vector<ParticleId> ids(m_doc->selection().begin(), m_doc->selection().end());
    const World now = m_doc->worldNow();
    int held = 0;
    for (const model::Spring& sp : now.springs())
        held += ids.empty() || m_doc->selection().count(sp.id);
    if (!held) {
        statusBar()->showMessage(ids.empty() ? "Nothing is held" : "No selected particle is held", 4000);
        return;
    }
    m_doc->commit(QString("Release %1 holds").arg(held), [ids](World& w) { w.releaseSprings(ids); });
    statusBar()->showMessage(QString("Released %1 holds").arg(held), 4000);
}

void MainWindow::rememberRecent(const QString& path) {
    QSettings settings;
    QStringList recent = settings.value("recentFiles").toStringList();
    recent.removeAll(QFileInfo(path).absoluteFilePath());
    recent.prepend(QFileInfo(path).absoluteFilePath());
    while (recent.size() > 10) recent.removeLast();
    settings.setValue("recentFiles", recent);
    rebuildRecentMenu();
}

void MainWindow::rebuildRecentMenu() {
    if (!m_recentMenu) return;
    m_recentMenu->clear();
    for (const QString& p : QSettings().value("recentFiles").toStringList())
        connect(m_recentMenu->addAction(p), &QAction::triggered, this, [this, p] {
            if (maybeSave()) openScene(p);
        });
    m_recentMenu->setEnabled(!m_recentMenu->isEmpty());
}

bool MainWindow::maybeSave() {
    if (!m_doc || !m_doc->modified() || !m_askBeforeClosing) return true;
    const auto answer = QMessageBox::question(this, "Surfel", "The scene has unsaved changes. Save them?",
                                              QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel);
    if (answer == QMessageBox::Cancel) return false;
    if (answer == QMessageBox::Save) {
        action("file.save")->trigger();
        return !m_doc->modified();
    }
    return true;
}

void MainWindow::autosaveNow() {
    if (!m_doc) return;
    if (m_doc->modified()) m_autosave->save(m_doc->worldForFile(), m_doc->path());
    else m_autosave->discard();
}

bool MainWindow::recover(const Recovery& r) {
    try {
        World w = io::loadScene(r.scenePath);
        setDocument(std::make_unique<Document>(std::move(w), r.originalPath));
        m_doc->markRecovered();
        Autosaver::remove(r);
        autosaveNow();   // the recovered work is this session's to keep safe now
        statusBar()->showMessage("Recovered the scene autosaved at " + r.saved.toLocalTime().toString(), 8000);
        return true;
    } catch (const io::SceneError& e) {
        showError(QString::fromStdString(e.what()));
        return false;
    }
}

void MainWindow::offerRecovery() {
    for (const Recovery& r : recoverableSessions()) {
        const QString name = r.originalPath.isEmpty() ? QString("an untitled scene") : QFileInfo(r.originalPath).fileName();
        const auto answer = QMessageBox::question(
            this, "Surfel",
            QString("Surfel did not close cleanly. Recover the unsaved changes to %1, autosaved at %2?")
                .arg(name, r.saved.toLocalTime().toString()),
            QMessageBox::Yes | QMessageBox::Discard | QMessageBox::Ignore, QMessageBox::Yes);
        if (answer == QMessageBox::Yes) {
            if (!maybeSave()) return;
            if (recover(r)) return;   // one document at a time; the others are offered next start
        } else if (answer == QMessageBox::Discard) {
            Autosaver::remove(r);
        }
    }
}

void MainWindow::closeEvent(QCloseEvent* e) {
    if (!maybeSave()) return e->ignore();
    window_settings::save(*this, render::toString(m_view->mode()), m_tools);
    e->accept();
}

}  // namespace surfel::app
