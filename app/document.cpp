// SPDX-License-Identifier: GPL-3.0-or-later
#include "document.h"

#include "model/io/scene_file.h"

#include <QUndoCommand>
#include <algorithm>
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
    }
    void restore(model::World& w) const {
        if (withParams) w.setParams(params);
        w.particles() = particles;
        w.springs() = springs;
        w.setSolids(solids);
        w.touch();
    }
    std::size_t bytes() const { return std::size_t(particles.size()) * 160 + springs.size() * 48; }
};

namespace {

/// One stroke: the world before and after it. The first redo is skipped:
/// the stroke was applied live while it happened.
class StrokeCommand final : public QUndoCommand {
public:
    StrokeCommand(const QString& name, model::SolverHost& host, std::shared_ptr<const void> before,
                  std::shared_ptr<const void> after, std::function<void(model::World&, const void*)> restore)
        : QUndoCommand(name), m_host(host), m_before(std::move(before)), m_after(std::move(after)),
          m_restore(std::move(restore)) {}
    void undo() override { apply(m_before); }
    void redo() override {
        if (m_first) {
            m_first = false;
            return;
        }
        apply(m_after);
    }

private:
    void apply(const std::shared_ptr<const void>& state) {
        // the bounded queue refuses only when thousands of edits are pending
        while (!m_host.post([state, restore = m_restore](model::World& w) { restore(w, state.get()); })) m_host.sync();
    }
    model::SolverHost& m_host;
    std::shared_ptr<const void> m_before, m_after;
    std::function<void(model::World&, const void*)> m_restore;
    bool m_first = true;
};

}  // namespace

Document::Document(model::World world, QString path, QObject* parent)
    : QObject(parent), m_path(std::move(path)) {
    const std::size_t perStep = 2 * (std::size_t(world.particles().size()) * 160 + 1024);
    m_undo.setUndoLimit(int(std::clamp<std::size_t>(kUndoBudget / perStep, 8, 1000)));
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
    edit([after](model::World& w) { after->capture(w); });
    auto restore = [](model::World& w, const void* s) { static_cast<const WorldState*>(s)->restore(w); };
    m_undo.push(new StrokeCommand(m_strokeName, *m_host, std::static_pointer_cast<const void>(m_strokeBefore),
                                  std::static_pointer_cast<const void>(after), restore));
    m_strokeBefore.reset();
}

model::World Document::worldNow() {
    auto copy = std::make_shared<model::World>();
    edit([copy](model::World& w) { *copy = w; });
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
