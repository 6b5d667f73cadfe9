// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// An open scene in the editor: the solver thread running its world, the
/// undo stack, the selection and the file it came from. Edits are posted to
/// the solver as commands; undo steps hold what each stroke changed and what
/// changed between strokes (undo_state.h), and undo and redo restore the
/// world exactly (ids included).

#include "model/solver_host.h"

#include <QObject>
#include <QString>
#include <QUndoStack>
#include <memory>
#include <set>

namespace surfel::app {

class WorldRecord;
struct RecordCache;

class Document : public QObject {
    Q_OBJECT
public:
    explicit Document(model::World world, QString path = {}, QObject* parent = nullptr);
    ~Document() override;

    model::SolverHost& host() { return *m_host; }
    QUndoStack& undoStack() { return m_undo; }
    QString path() const { return m_path; }
    bool modified() const { return !m_undo.isClean() || m_recovered; }
    /// A document recovered from an autosave has changes no file holds.
    void markRecovered() {
        m_recovered = true;
        emit changed();
    }
    std::set<model::ParticleId>& selection() { return m_selection; }

    /// Saves atomically; throws model::io::SceneError.
    void save(const QString& path);
    /// The world as it is now (waits for pending edits).
    model::World worldNow();
    /// The world's parameters as they are now (waits for pending edits; read
    /// from the snapshot, so no particle is copied).
    model::Params paramsNow();
    /// The world's solids as they are now (waits for pending edits; cheaper
    /// than worldNow: no particles are copied).
    std::vector<model::Solid> solidsNow();
    /// The world as a file should hold it (the scene's own thread count,
    /// not the editor's).
    model::World worldForFile();

    // strokes (see tools::ToolContext)
    /// A stroke `withParams` restores the world's parameters on undo too.
    void beginStroke(const QString& name, bool withParams = false);
    void edit(model::Edit e);
    void endStroke();
    /// Puts the world back as it was at beginStroke and drops the stroke
    /// (Esc during a drag); no undo step is made.
    void cancelStroke();
    /// A one-edit stroke.
    void commit(const QString& name, model::Edit e, bool withParams = false) {
        beginStroke(name, withParams);
        edit(std::move(e));
        endStroke();
    }
    /// Blocks until every posted edit is applied and the step in flight (if
    /// any) has finished, so the next snapshot is the world as it is.
    void sync() {
        edit([](model::World&) {});
        m_host->sync();
    }

    /// Undo and redo within the history's budget (use these, not the stack's:
    /// steps whose states were dropped to stay within it cannot be undone).
    void undo();
    void redo();
    bool canUndo() const;

    /// Bytes the undo history may hold. When a new step takes it past the
    /// budget, the oldest steps drop their states (the newest is always kept),
    /// however the scene has grown since the document was opened.
    static constexpr std::size_t kUndoBudget = std::size_t(512) << 20;
    void setUndoBudget(std::size_t bytes) { m_undoBudget = bytes; }
    std::size_t undoBudget() const { return m_undoBudget; }
    /// Bytes the states of the history hold now, as far as captured: a
    /// stroke's end is captured on the solver thread, and the budget is
    /// enforced on this one when it lands.
    std::size_t undoBytes() const;

signals:
    void changed();

private:
    std::unique_ptr<model::SolverHost> m_host;
    QUndoStack m_undo;
    QString m_path;
    std::set<model::ParticleId> m_selection;
    std::shared_ptr<RecordCache> m_cache;   // solver thread only
    std::shared_ptr<WorldRecord> m_strokeBefore;
    bool m_strokeChained = false;
    QString m_strokeName;
    bool m_strokeParams = false;
    int m_fileThreads = 0;
    bool m_recovered = false;
    std::size_t m_undoBudget = kUndoBudget;
    void enforceUndoBudget();
};

}  // namespace surfel::app
