// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// The editor window: the 3-D view in the centre, the tool palette, the
/// world's properties, menus with the usual shortcuts and a status bar.

#include "app/autosave.h"
#include "app/document.h"
#include "app/view_input.h"
#include "tools/tool.h"
#include "views/scene_view.h"

#include <QActionGroup>
#include <QLabel>
#include <QMainWindow>
#include <QTimer>
#include <map>
#include <memory>

class QScrollArea;

namespace surfel::app {

class Jobs;
class SolidPanel;
class ToolPanel;
class WorldPanel;

class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    /// The Solver dock (tests read it).
    class SolverPanel* solverPanel() const { return m_solverPanel; }
    /// Opens `path`, or the embedded default scene when empty.
    explicit MainWindow(const QString& path = {}, QWidget* parent = nullptr);
    ~MainWindow() override;

    Document& document() { return *m_doc; }
    views::SceneView& view() { return *m_view; }
    /// Finds an action by its object name (tests and scripts trigger menus by name).
    QAction* action(const QString& name) const;
    /// Chooses a tool of the palette by name ("select", "add", ...).
    bool selectTool(const QString& name);
    tools::Tool* currentTool() const;
    /// Opens a scene, replacing the current one; false (with a message) on error.
    bool openScene(const QString& path);
    bool saveTo(const QString& path);
    /// Tests answer the unsaved-changes question themselves.
    void setAskBeforeClosing(bool ask) { m_askBeforeClosing = ask; }
    QString lastError() const { return m_lastError; }
    /// Export, Import Points, Fit to Points and Import Solid (tests run them directly).
    Jobs& jobs() { return *m_jobs; }
    /// Writes the recovery file now when the scene has unsaved changes, or
    /// removes it when it has none (the autosave timer calls this).
    void autosaveNow();
    Autosaver& autosaver() { return *m_autosave; }
    /// Scenes autosaved by editor sessions that did not end cleanly.
    std::vector<Recovery> recoverableSessions() const { return Autosaver::orphans(m_autosave->dir()); }
    /// Opens an autosaved scene as an unsaved document of its original file.
    bool recover(const Recovery& r);
    /// Asks about each recoverable session (at start, when interactive).
    void offerRecovery();

protected:
    void closeEvent(QCloseEvent* e) override;

private:
    void buildMenus();
    void buildPalette();
    void buildProperties();
    void buildToolPanel();
    void buildSolverPanel();
    /// View > Panels, the Help menu: after the docks, which they list.
    void buildWindowMenus();
    void showToolParams(tools::Tool* tool);
    /// Fits the Tool dock to its rows (wider always; taller, within limits).
    void fitToolDock();
    void growToolDock();
    /// `example`: the name of the embedded example it was opened from, if any.
    void setDocument(std::unique_ptr<Document> doc, const QString& example = {});
    void updateTitle();
    void updateStatus();
    void loadPropertiesFromWorld();
    /// Validates the World dock's edit and commits it, or shows why not.
    void applyProperties(const model::Params& p);
    void showError(const QString& message);
    void rememberRecent(const QString& path);
    void rebuildRecentMenu();
    bool maybeSave();
    void deleteSelection();
    void releaseHolds();

    std::unique_ptr<Document> m_doc;
    views::SceneView* m_view = nullptr;
    std::unique_ptr<ViewInput> m_input;
    std::vector<std::unique_ptr<tools::Tool>> m_tools;
    QActionGroup* m_toolGroup = nullptr;
    QActionGroup* m_modeGroup = nullptr;
    QMenu* m_recentMenu = nullptr;
    QTimer m_statusTimer, m_autosaveTimer;
    std::unique_ptr<Autosaver> m_autosave;
    QLabel *m_countLabel, *m_rateLabel, *m_energyLabel, *m_timelineLabel;
    class SolverPanel* m_solverPanel = nullptr;
    WorldPanel* m_worldPanel = nullptr;
    Jobs* m_jobs = nullptr;   ///< a child: its dialogs and futures end with the window
    QTimer m_solverTimer;
    ToolPanel* m_toolPanel = nullptr;
    SolidPanel* m_solidPanel = nullptr;   ///< below the tool's settings: the chosen solid's numbers
    QScrollArea* m_toolArea = nullptr;
    QMenu* m_viewMenu = nullptr;
    std::uint64_t m_lastSteps = 0;
    qint64 m_lastStatusMs = 0;
    bool m_askBeforeClosing = true;
    QString m_lastError;
    QString m_example;   ///< the open embedded example's name (title, Reset), else empty
};

}  // namespace surfel::app
