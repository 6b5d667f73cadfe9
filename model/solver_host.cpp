// SPDX-License-Identifier: GPL-3.0-or-later
#include "solver_host.h"

#include <chrono>

namespace surfel::model {

namespace {

// The editor shows the stability margin: an estimate every 250 steps, 12
// force evaluations each (under 5% of the steps' work).
GuardSettings editorGuard() {
    GuardSettings g;
    g.estimateEvery = 250;
    return g;
}

}  // namespace

SolverHost::SolverHost(World world, std::size_t maxPendingEdits)
    : m_world(std::move(world)), m_guard(editorGuard()), m_maxPending(maxPendingEdits) {
    publish();
}

SolverHost::~SolverHost() { shutdown(); }

void SolverHost::start() {
    if (m_thread.joinable()) return;
    m_thread = std::thread([this] { loop(); });
}

void SolverHost::shutdown() {
    {
        std::lock_guard lock(m_mutex);
        m_exit = true;
    }
    m_wake.notify_all();
    if (m_thread.joinable()) m_thread.join();
    m_done.notify_all();
}

void SolverHost::setRunning(bool run) {
    {
        // under the mutex: the loop tests m_running and then waits, and a
        // change between the two would be a lost wake-up
        std::lock_guard lock(m_mutex);
        m_running = run;
    }
    m_wake.notify_all();
}

void SolverHost::stepOnce(int n) {
    {
        std::lock_guard lock(m_mutex);
        m_stepRequests += n;
        m_requested += std::uint64_t(std::max(n, 0));
    }
    m_wake.notify_all();
}

void SolverHost::runSteps(int n) {
    stepOnce(n);
    std::unique_lock lock(m_mutex);
    if (!m_thread.joinable()) return;
    m_done.wait(lock, [&] { return m_taken >= m_requested || m_exit; });
}

bool SolverHost::post(Edit e) {
    {
        std::lock_guard lock(m_mutex);
        if (m_exit || m_edits.size() >= m_maxPending) return false;
        m_edits.push_back(std::move(e));
        ++m_posted;
    }
    m_wake.notify_all();
    return true;
}

void SolverHost::sync() {
    std::unique_lock lock(m_mutex);
    const std::uint64_t target = m_posted;
    if (!m_thread.joinable()) return;
    m_done.wait(lock, [&] { return m_applied >= target || m_exit; });
}

SnapshotPtr SolverHost::snapshot() const {
    std::lock_guard lock(m_snapMutex);
    return m_snapshot;
}

std::string SolverHost::lastError() const {
    std::lock_guard lock(m_mutex);
    return m_error;
}

void SolverHost::publish() {
    SolverStatus status;
    status.rollbacks = m_guard.rollbacks();
    status.limitKnown = m_guard.estimates() > 0;
    status.stepLimit = m_guard.stability().stepLimit;
    status.implicit = m_world.params().integrator == IntegratorKind::ImplicitEuler;
    auto snap = Snapshot::of(m_world, ++m_revision, status);
    std::lock_guard lock(m_snapMutex);
    m_snapshot = std::move(snap);
}

void SolverHost::loop() {
    using Clock = std::chrono::steady_clock;
    auto lastPublish = Clock::now();
    StepResult last;
    for (;;) {
        std::deque<Edit> edits;
        bool doStep = false, requested = false;
        {
            std::unique_lock lock(m_mutex);
            m_wake.wait(lock, [&] {
                return m_exit || !m_edits.empty() || m_stepRequests > 0 || m_running.load();
            });
            edits.swap(m_edits);
            if (m_stepRequests > 0) {
                --m_stepRequests;
                requested = true;
                doStep = true;
            } else {
                doStep = m_running.load() && !m_exit;
            }
            if (m_exit && edits.empty()) break;
        }
        for (Edit& e : edits) {
            e(m_world);
            m_world.touch();
        }
        if (!edits.empty()) m_guard.edited();   // a rollback never goes back past an edit
        bool mustPublish = !edits.empty();
        if (doStep) {
            m_guard.setAdaptive(m_world, m_world.params().adaptiveDt);
            last = m_guard.step(m_world);
            m_dtScale = m_world.dtScale();
            m_steps = m_world.stepCount();
            if (!last.ok) {
                m_running = false;
                std::lock_guard lock(m_mutex);
                m_error = last.error;
                m_taken += std::uint64_t(m_stepRequests);   // dropped: the run stopped
                m_stepRequests = 0;
            }
            const double since = std::chrono::duration<double>(Clock::now() - lastPublish).count();
            mustPublish = mustPublish || !m_running.load() || since >= m_publishInterval.load();
        }
        if (mustPublish) {
            publish();
            lastPublish = Clock::now();
        }
        if (!edits.empty() || requested) {
            std::lock_guard lock(m_mutex);
            m_applied += edits.size();
            m_taken += requested;   // counted once it has run and been published
        }
        m_done.notify_all();
    }
    publish();
    std::lock_guard lock(m_mutex);
    m_applied = m_posted;
}

}  // namespace surfel::model
