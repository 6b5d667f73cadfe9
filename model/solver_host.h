// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Runs a World on its own thread.
///
/// The solver thread is the only one that touches the world. Other threads
/// post edits (applied between steps, in order) and read the newest
/// Snapshot: publication swaps one shared_ptr under a mutex held for a
/// pointer copy, so readers never wait for a step and the solver never
/// waits for a reader; old snapshots die with their last reader. The edit
/// queue is bounded: post() refuses when it is full.

#include "snapshot.h"
#include "step_guard.h"
#include "world.h"

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace surfel::model {

using Edit = std::function<void(World&)>;

class SolverHost {
public:
    explicit SolverHost(World world, std::size_t maxPendingEdits = 4096);
    ~SolverHost();
    SolverHost(const SolverHost&) = delete;
    SolverHost& operator=(const SolverHost&) = delete;

    void start();
    /// Stops the thread after the current step; pending edits are applied first.
    void shutdown();

    void setRunning(bool run);
    bool running() const { return m_running.load(); }
    /// Queues n single steps (works while paused).
    void stepOnce(int n = 1);
    /// Queues n single steps and blocks until they (and any queued before)
    /// are taken, or a step fails. A guarded step may advance the world's
    /// count by more than one (a halved step is taken twice), so waiting
    /// for the count to reach a target can return with steps still queued.
    void runSteps(int n);

    /// Queues an edit; false when the queue is full or the host is shut down.
    bool post(Edit e);
    /// Blocks until every edit posted before the call has been applied and
    /// the resulting snapshot published.
    void sync();

    SnapshotPtr snapshot() const;
    std::uint64_t steps() const { return m_steps.load(); }
    /// Divergence is caught by a GuardedStepper: the world goes back to its
    /// last checkpoint and the step is halved (dtScale() < 1 until it has
    /// been calm for a while). Only divergence at the smallest step pauses
    /// the run, with a report here; empty when none.
    std::string lastError() const;
    /// The time step in use over the scene's own (1 unless the guard lowered it).
    double dtScale() const { return m_dtScale.load(); }
    /// Minimum interval between publications while running continuously.
    void setPublishInterval(double seconds) { m_publishInterval = seconds; }

private:
    void loop();
    void publish();

    World m_world;
    GuardedStepper m_guard;
    std::size_t m_maxPending;
    std::thread m_thread;

    mutable std::mutex m_mutex;   // guards the queue, counters below and m_error
    std::condition_variable m_wake, m_done;
    std::deque<Edit> m_edits;
    int m_stepRequests = 0;
    std::uint64_t m_posted = 0, m_applied = 0, m_requested = 0, m_taken = 0;   // steps asked for and taken
    bool m_exit = false;
    std::string m_error;

    mutable std::mutex m_snapMutex;   // guards m_snapshot only
    SnapshotPtr m_snapshot;
    std::uint64_t m_revision = 0;

    std::atomic<bool> m_running{false};
    std::atomic<std::uint64_t> m_steps{0};
    std::atomic<double> m_publishInterval{1.0 / 120};
    std::atomic<double> m_dtScale{1};
};

}  // namespace surfel::model
