// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Triangulates the newest snapshot on a worker thread, so the shaded and
/// wireframe views stay interactive while the solver runs. One pending slot:
/// a newer snapshot replaces an older one that was not started yet, so the
/// queue never grows. Readers take the latest finished mesh without waiting.

#include "model/snapshot.h"
#include "model/triangulate.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>

namespace surfel::views {

/// The triangulation of a snapshot's particles (normals from their frames,
/// crease particles marked).
model::Mesh triangulateSnapshot(const model::Snapshot& s);

struct SurfaceMesh {
    model::Mesh mesh;
    std::uint64_t revision = 0;   ///< of the snapshot it was built from
    std::vector<std::uint8_t> flags;
};

class MeshWorker {
public:
    MeshWorker();
    ~MeshWorker();
    MeshWorker(const MeshWorker&) = delete;
    MeshWorker& operator=(const MeshWorker&) = delete;

    /// Asks for the mesh of this snapshot (ignored if not newer than the last).
    void submit(model::SnapshotPtr snapshot);
    /// Forgets the meshes of the current source (a new document's revisions
    /// count from 1 again): drops the latest mesh and the pending snapshot,
    /// and discards the result of a triangulation still running.
    void reset();
    std::shared_ptr<const SurfaceMesh> latest() const;
    /// Blocks until the mesh of `revision` (or a newer one) is ready (tests).
    void waitFor(std::uint64_t revision) const;
    /// How many triangulations have finished since construction (tests: the rate).
    std::uint64_t triangulations() const { return m_triangulations.load(); }

    static constexpr std::chrono::milliseconds kMinInterval{50};

private:
    void loop();

    mutable std::mutex m_mutex;
    mutable std::condition_variable m_wake, m_done;
    model::SnapshotPtr m_pending;
    std::uint64_t m_submitted = 0;
    std::shared_ptr<const SurfaceMesh> m_latest;
    std::uint64_t m_generation = 0;   ///< counts resets
    bool m_exit = false;
    std::atomic<std::uint64_t> m_triangulations{0};
    std::thread m_thread;
};

}  // namespace surfel::views
