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

/// One stroke: the world before and after it (undo_state.h). The first
/// redo is skipped: the stroke was applied live while it happened. The
/// records can be dropped to keep the history within its budget; the step
/// then stays in the stack (QUndoStack removes only from its far end) but
/// cannot be undone.
class StrokeCommand final : public QUndoCommand {
public:
    StrokeCommand(const QString& name, model::SolverHost& host, std::shared_ptr<RecordCache> cache, WorldRecordPtr before,
                  WorldRecordPtr after, bool chained)
        : QUndoCommand(name), m_host(host), m_cache(std::move(cache)),
          m_records(std::make_shared<Records>(Records{std::move(before), std::move(after)})), m_chained(chained) {}
    void undo() override { apply(m_records->before); }
    void redo() override {
        if (m_first) {
            m_first = false;
            return;
        }
        apply(m_records->after);
    }
    const WorldRecordPtr& after() const { return m_records->after; }
    bool released() const { return !m_records->before; }
    std::size_t bytes() const {
        if (released()) return 0;
        const WorldRecord& b = *m_records->before;
        return (m_wholeBefore ? b.wholeBytes() : b.bytes()) + m_records->after->bytes();
    }
    /// What keeping this step costs beyond bytes() once the step below it is gone.
    std::size_t flattenCost() const {
        const WorldRecord& b = *m_records->before;
        return m_chained && !m_wholeBefore ? b.wholeBytes() - std::min(b.wholeBytes(), b.bytes()) : 0;
    }
    /// The stack hands out const commands; what is dropped is behind a pointer.
    void release() const { *m_records = {}; }
    /// Its world before, kept against the step below, is made whole: that
    /// step is going.
    void standAlone() const {
        if (!m_chained || m_wholeBefore) return;
        m_wholeBefore = true;
        post([before = m_records->before](model::World&) { before->flatten(); });
    }

private:
    struct Records {
        WorldRecordPtr before, after;
    };
    void apply(const WorldRecordPtr& record) {
        if (!record) return;   // released: Document::undo never gets here
        post([record, cache = m_cache](model::World& w) { record->restore(w, *cache); });
    }
    void post(const model::Edit& e) const {
        // the bounded queue refuses only when thousands of edits are pending
        while (!m_host.post(e)) m_host.sync();
    }
    model::SolverHost& m_host;
    std::shared_ptr<RecordCache> m_cache;
    std::shared_ptr<Records> m_records;
    bool m_chained;                     // its world before is kept against the step below's world after
    mutable bool m_wholeBefore = false;   // ... and is being made whole
    bool m_first = true;
};

const StrokeCommand* strokeAt(const QUndoStack& stack, int index) {
    return static_cast<const StrokeCommand*>(stack.command(index));
}

}  // namespace

Document::Document(model::World world, QString path, QObject* parent)
    : QObject(parent), m_path(std::move(path)), m_cache(std::make_shared<RecordCache>()) {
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
    // kept against the world after the step below the current one, which a
    // new step never deletes (the steps above it are, when it is pushed)
    const int below = m_undo.index() - 1;
    WorldRecordPtr base = below >= 0 && !strokeAt(m_undo, below)->released() ? strokeAt(m_undo, below)->after() : nullptr;
    m_strokeChained = base != nullptr;
    auto before = std::make_shared<WorldRecord>(std::move(base), withParams);
    m_strokeBefore = before;
    edit([before, cache = m_cache](model::World& w) { before->capture(w, *cache); });
}

void Document::edit(model::Edit e) {
    while (!m_host->post(e)) m_host->sync();
}

void Document::endStroke() {
    if (!m_strokeBefore) return;
    auto after = std::make_shared<WorldRecord>(m_strokeBefore, m_strokeParams);
    // The records are captured on the solver thread, and the budget needs
    // their sizes: it is enforced back on this thread once the capture has
    // landed. Enforced here, with the newest step's size still unknown, the
    // history held one step past the budget (18.9 MB under 16 MiB in
    // test_editor); waiting here for the capture held the interface for the
    // solver's step in flight at every stroke's end.
    edit([this, after, cache = m_cache](model::World& w) {
        after->capture(w, *cache);
        QMetaObject::invokeMethod(this, &Document::enforceUndoBudget, Qt::QueuedConnection);
    });
    m_undo.push(new StrokeCommand(m_strokeName, *m_host, m_cache, std::move(m_strokeBefore), std::move(after),
                                  m_strokeChained));
    m_strokeBefore.reset();
}

void Document::cancelStroke() {
    if (!m_strokeBefore) return;
    // posted after the stroke's edits, so it undoes all of them
    edit([before = std::move(m_strokeBefore), cache = m_cache](model::World& w) { before->restore(w, *cache); });
    m_strokeBefore.reset();
}

void Document::enforceUndoBudget() {
    // The newest step is always kept, then as many of the next newest as
    // fit. The oldest one kept may hold its world before against the step
    // below it: that record is made whole, and counted so.
    const int n = m_undo.count();
    int oldestKept = n;
    std::size_t total = 0;
    for (int i = n - 1; i >= 0; --i) {
        const StrokeCommand* c = strokeAt(m_undo, i);
        if (c->released()) break;   // older ones were released before
        total += c->bytes();
        if (total > m_undoBudget && i < n - 1) break;
        if (i == n - 1 || total + c->flattenCost() <= m_undoBudget) oldestKept = i;
    }
    if (oldestKept == n) return;
    for (int i = oldestKept - 1; i >= 0 && !strokeAt(m_undo, i)->released(); --i) strokeAt(m_undo, i)->release();
    // below it: released now or before, or gone past the stack's step limit
    strokeAt(m_undo, oldestKept)->standAlone();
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
