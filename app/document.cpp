// SPDX-License-Identifier: GPL-3.0-or-later
#include "document.h"

#include "model/io/scene_file.h"

#include <QUndoCommand>
#include <algorithm>
#include <atomic>
#include <thread>

namespace surfel::app {

struct Document::WorldState {
    model::ParticleSet particles;
    std::vector<model::Spring> springs;
    std::vector<model::Solid> solids;   // meshes shared, not copied
    bool withParams = false;            // strokes that change the spacing (a fit) restore it
    model::Params params;
    void capture(const model::World& w) {
        particles = w.particles();
        springs = w.springs();
        solids = w.solids();
        if (withParams) params = w.params();
        measure();
    }
    void restore(model::World& w) const {
        if (withParams) w.setParams(params);
        w.particles() = particles;
        w.springs() = springs;
        w.setSolids(solids);
        w.touch();
    }
    // set by the solver thread after capture, read by the interface thread
    std::atomic<std::size_t> bytes{0};
    void measure() {
        bytes = std::size_t(particles.size()) * (sizeof(model::Vec3) * 3 + sizeof(model::Quat) + 4 * sizeof(double) + 8) +
                springs.size() * sizeof(model::Spring) + solids.size() * sizeof(model::Solid) + sizeof(*this);
    }
};

namespace {

/// One stroke: the world before and after it. The first redo is skipped:
/// the stroke was applied live while it happened. The states can be
/// dropped to keep the history within its budget; the step then stays in
/// the stack (QUndoStack removes only from its far end) but cannot be undone.
class StrokeCommand final : public QUndoCommand {
public:
    using State = Document::WorldStatePtr;
    StrokeCommand(const QString& name, model::SolverHost& host, State before, State after)
        : QUndoCommand(name), m_host(host), m_states(std::make_shared<States>(States{std::move(before), std::move(after)})) {}
    void undo() override { apply(m_states->before); }
    void redo() override {
        if (m_first) {
            m_first = false;
            return;
        }
        apply(m_states->after);
    }
    bool released() const { return !m_states->before; }
    std::size_t bytes() const {
        return released() ? 0 : Document::stateBytes(m_states->before) + Document::stateBytes(m_states->after);
    }
    /// The stack hands out const commands; what is dropped is behind a pointer.
    void release() const { *m_states = {}; }

private:
    struct States {
        State before, after;
    };
    void apply(const State& state) {
        if (!state) return;   // released: Document::undo never gets here
        // the bounded queue refuses only when thousands of edits are pending
        while (!m_host.post([state](model::World& w) { Document::restoreState(*state, w); })) m_host.sync();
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
    auto before = std::make_shared<WorldState>();
    before->withParams = withParams;
    m_strokeBefore = before;
    edit([before](model::World& w) { before->capture(w); });
}

void Document::edit(model::Edit e) {
    while (!m_host->post(e)) m_host->sync();
}

void Document::endStroke() {
    if (!m_strokeBefore) return;
    auto after = std::make_shared<WorldState>();
    after->withParams = m_strokeParams;
    // The states are captured on the solver thread, and the budget needs
    // their sizes: it is enforced back on this thread once the capture has
    // landed. Enforced here, with the newest step's size still unknown, the
    // history held one step past the budget (18.9 MB under 16 MiB in
    // test_editor); waiting here for the capture held the interface for the
    // solver's step in flight at every stroke's end.
    edit([this, after](model::World& w) {
        after->capture(w);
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

void Document::restoreState(const WorldState& s, model::World& w) { s.restore(w); }
std::size_t Document::stateBytes(const WorldStatePtr& s) { return s ? s->bytes.load() : 0; }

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
