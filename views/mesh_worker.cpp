// SPDX-License-Identifier: GPL-3.0-or-later
#include "mesh_worker.h"

#include <chrono>

namespace surfel::views {

model::Mesh triangulateSnapshot(const model::Snapshot& s) {
    std::vector<Eigen::Vector3d> normals(s.size());
    std::vector<bool> oriented(s.size());
    for (int i = 0; i < s.size(); ++i) {
        normals[i] = s.q[i] * Eigen::Vector3d::UnitZ();
        oriented[i] = !(s.flags[i] & model::ParticleFlag::Unoriented);
    }
    model::TriangulationOptions opt;
    if (!s.scale.empty()) opt.scale = &s.scale;
    // the editor's solver has every core but one, the interface that one:
    // a mesh made beside them on more threads would take from both
    opt.threads = 1;
    return model::triangulate(s.p, normals, oriented, s.params.r0, opt);
}

MeshWorker::MeshWorker() : m_thread([this] { loop(); }) {}

MeshWorker::~MeshWorker() {
    {
        std::lock_guard lock(m_mutex);
        m_exit = true;
    }
    m_wake.notify_all();
    m_thread.join();
}

void MeshWorker::submit(model::SnapshotPtr snapshot) {
    if (!snapshot) return;
    {
        std::lock_guard lock(m_mutex);
        if (snapshot->revision <= m_submitted) return;
        m_submitted = snapshot->revision;
        m_pending = std::move(snapshot);
    }
    m_wake.notify_one();
}

void MeshWorker::reset() {
    std::lock_guard lock(m_mutex);
    m_pending.reset();
    m_latest.reset();
    m_submitted = 0;
    ++m_generation;
}

std::shared_ptr<const SurfaceMesh> MeshWorker::latest() const {
    std::lock_guard lock(m_mutex);
    return m_latest;
}

void MeshWorker::waitFor(std::uint64_t revision) const {
    std::unique_lock lock(m_mutex);
    m_done.wait(lock, [&] { return m_exit || (m_latest && m_latest->revision >= revision); });
}

void MeshWorker::loop() {
    using Clock = std::chrono::steady_clock;
    auto lastStart = Clock::now() - kMinInterval;
    for (;;) {
        model::SnapshotPtr job;
        std::uint64_t generation = 0;
        {
            std::unique_lock lock(m_mutex);
            m_wake.wait(lock, [&] { return m_exit || m_pending; });
            // at most ~20 meshes a second: the solver needs the cores more
            // than the eye needs a new triangulation every frame
            m_wake.wait_until(lock, lastStart + kMinInterval, [&] { return m_exit; });
            if (m_exit) return;
            if (!m_pending) continue;   // a reset while waiting took it
            job = std::move(m_pending);
            m_pending.reset();
            generation = m_generation;
        }
        lastStart = Clock::now();
        auto result = std::make_shared<SurfaceMesh>();
        result->mesh = triangulateSnapshot(*job);
        result->revision = job->revision;
        result->flags = job->flags;
        ++m_triangulations;
        {
            std::lock_guard lock(m_mutex);
            if (generation == m_generation) m_latest = std::move(result);   // else: of a source reset since
        }
        m_done.notify_all();
    }
}

}  // namespace surfel::views
