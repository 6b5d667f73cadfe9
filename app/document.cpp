// SPDX-License-Identifier: GPL-3.0-or-later
#include "document.h"

#include "model/io/scene_file.h"
#include "undo_state.h"

#include <QUndoCommand>
#include <algorithm>
#include <atomic>
#include <thread>

namespace surfel::app {

namespace {

/// One stroke: the world before it, whole, and after it, as what differs.
/// The first redo is skipped: the stroke was applied live while it happened.
/// The states can be dropped to keep the history within its budget; the step
/// then stays in the stack (QUndoStack removes only from its far end) but
/// cannot be undone.
class StrokeCommand final : public QUndoCommand {
public:
    StrokeCommand(const QString& name, model::SolverHost& host, std::shared_ptr<WorldBefore> before,
                  std::shared_ptr<WorldAfter> after)
        : QUndoCommand(name), m_host(host), m_states(std::make_shared<States>(States{std::move(before), std::move(after)})) {}
    void undo() override {
        apply([before = m_states->before](model::World& w) { before->restore(w); });
    }
    void redo() override {
        if (m_first) {
            m_first = false;
            return;
        }
        apply([s = *m_states](model::World& w) { s.after->restore(*s.before, w); });
    }
    bool released() const { return !m_states->before; }
    std::size_t bytes() const { return released() ? 0 : m_states->before->bytes + m_states->after->bytes; }
    /// The stack hands out const commands; what is dropped is behind a pointer.
    void release() const { *m_states = {}; }

private:
    struct States {
        std::shared_ptr<WorldBefore> before;
        std::shared_ptr<WorldAfter> after;
    };
    void apply(model::Edit restore) {
        if (released()) return;   // Document::undo never gets here
        // the bounded queue refuses only when thousands of edits are pending
        while (!m_host.post(restore)) m_host.sync();
    }
    model::SolverHost& m_host;
    std::shared_ptr<States> m_states;
    bool m_first = true;
};

const StrokeCommand* strokeAt(const QUndoStack& stack, int index) {
    return static_cast<const StrokeCommand*>(stack.command(index));
}

}  // namespace

Document::Document(model::World world, QString path, QObject* parent)
    : QObject(parent), m_path(std::move(path)) {
    m_undo.setUndoLimit(1000);   // steps; their bytes are capped by enforceUndoBudget
    // Keep one core for the interface and the views: a parallel step whose
    // second thread is preempted by rendering waits at every barrier
    // (measured: 100 instead of 700 steps/s on two cores).
    m_fileThreads = world.params().threads;
    if (world.params().threads == 0) {
        model::Params p = world.params();
        p.threads = std::max(1, int(std::thread::hardware_concurrency()) - 1);
        world.setParams(p);
    }
    m_host = std::make_unique<model::SolverHost>(std::move(world));
    m_host->start();
    connect(&m_undo, &QUndoStack::indexChanged, this, &Document::changed);
    connect(&m_undo, &QUndoStack::cleanChanged, this, &Document::changed);
}

Document::~Document() { m_host->shutdown(); }

void Document::beginStroke(const QString& name, bool withParams) {
    m_strokeName = name;
    m_strokeParams = withParams;
    auto before = std::make_shared<WorldBefore>();
    before->withParams = withParams;
    m_strokeBefore = before;
    edit([before](model::World& w) { before->capture(w); });
}

void Document::edit(model::Edit e) {
    while (!m_host->post(e)) m_host->sync();
}

void Document::endStroke() {
    if (!m_strokeBefore) return;
    auto after = std::make_shared<WorldAfter>();
    after->withParams = m_strokeParams;
    // The states are captured on the solver thread, and the budget needs
    // their sizes: it is enforced back on this thread once the capture has
    // landed. Enforced here, with the newest step's size still unknown, the
    // history held one step past the budget (18.9 MB under 16 MiB in
    // test_editor); waiting here for the capture held the interface for the
    // solver's step in flight at every stroke's end.
    edit([this, before = m_strokeBefore, after](model::World& w) {
        after->capture(*before, w);
        QMetaObject::invokeMethod(this, &Document::enforceUndoBudget, Qt::QueuedConnection);
    });
    m_undo.push(new StrokeCommand(m_strokeName, *m_host, std::move(m_strokeBefore), std::move(after)));
    m_strokeBefore.reset();
}

void Document::cancelStroke() {
    if (!m_strokeBefore) return;
    // posted after the stroke's edits, so it undoes all of them
    edit([before = std::move(m_strokeBefore)](model::World& w) { before->restore(w); });
    m_strokeBefore.reset();
}

void Document::enforceUndoBudget() {
    // newest first: the newest step is always kept, then as many as fit
    std::size_t total = 0;
    for (int i = m_undo.count() - 1; i >= 0; --i) {
        const StrokeCommand* c = strokeAt(m_undo, i);
        if (c->released()) break;   // older ones were released before
        total += c->bytes();
        if (total > m_undoBudget && i < m_undo.count() - 1) c->release();
    }
}

std::size_t Document::undoBytes() const {
    std::size_t total = 0;
    for (int i = 0; i < m_undo.count(); ++i) total += strokeAt(m_undo, i)->bytes();
    return total;
}

bool Document::canUndo() const { return m_undo.index() > 0 && !strokeAt(m_undo, m_undo.index() - 1)->released(); }

void Document::undo() {
    if (canUndo()) m_undo.undo();
}

void Document::redo() { m_undo.redo(); }

model::World Document::worldNow() {
    auto copy = std::make_shared<model::World>();
    edit([copy](model::World& w) { *copy = w; });
    sync();
    return *copy;
}

model::Params Document::paramsNow() {
    sync();
    return m_host->snapshot()->params;
}

std::vector<model::Solid> Document::solidsNow() {
    auto copy = std::make_shared<std::vector<model::Solid>>();
    edit([copy](model::World& w) { *copy = w.solids(); });
    sync();
    return *copy;
}

model::World Document::worldForFile() {
    model::World w = worldNow();
    model::Params p = w.params();
    p.threads = m_fileThreads;   // the editor's own thread choice is not the scene's
    w.setParams(p);
    return w;
}

void Document::save(const QString& path) {
    model::io::saveScene(worldForFile(), path);
    m_path = path;
    m_recovered = false;
    m_undo.setClean();
    emit changed();
}

}  // namespace surfel::app
