// SPDX-License-Identifier: GPL-3.0-or-later
#include "thread_governor.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <sched.h>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace surfel::model {

namespace {
// A window holds a neighbour-list rebuild (every ten steps or so) and a few
// of the scheduler's slices (milliseconds); the two counts differ by 1.8x
// quiet and 3x to 8x beside a busy process, far beyond a window's noise.
constexpr int kWindowSteps = 10;
constexpr double kWindowSeconds = 0.02;
// A probe is shorter: the other count is slower most of the time, and the
// difference it looks for is large. Its first step is not timed: the first
// step after a change of count is slower (idle threads wake, caches are
// cold: 66 against 32 ms at 100,000 particles).
constexpr int kProbeSteps = 4;
// How often the other count is tried: after a switch soon, then less often
// each time the choice holds, so a steady machine pays one slow probe in
// 16 s at most; and never more than a twentieth of the time, however long
// the probe's steps take.
constexpr double kFirstProbeSeconds = 0.5;
constexpr double kLatestProbeSeconds = 16.0;
constexpr double kProbeShare = 0.05;
// The other count must be this much faster to be taken: a switch on noise
// alone would only cost another probe, but this keeps the choice steady.
constexpr double kMargin = 0.9;
// Beside a busy process the first try of all threads costs most (waking a
// thread beside it took 72-76 ms at 10,000 particles, 20 steps' worth), and
// a short job pays it for nothing: fits of 2,000 points ran at 0.84x of one
// thread's speed. Started on a busy machine, the governor tries later.
constexpr double kBusyFirstProbeSeconds = 4.0;

/// How many of this process's threads are running or ready to run.
int ownRunningThreads() {
    int running = 0;
    std::error_code error;
    for (const auto& task : std::filesystem::directory_iterator("/proc/self/task", error)) {
        std::ifstream stat(task.path() / "stat");
        std::string line;
        if (!std::getline(stat, line)) continue;
        // "pid (name) S ...": the state follows the last parenthesis (a name may hold one)
        const std::size_t close = line.rfind(')');
        if (close != std::string::npos && close + 2 < line.size() && line[close + 2] == 'R') ++running;
    }
    return running;
}
}  // namespace

namespace {
/// Tasks running or ready to run on the whole machine; -1 where unknown.
int machineRunning() {
    std::ifstream stat("/proc/stat");
    std::string key;
    long value = 0;
    while (stat >> key) {
        if (key == "procs_running" && stat >> value) return int(value);
        stat.ignore(1 << 16, '\n');
    }
    return -1;
}
}  // namespace

int ThreadGovernor::othersRunningNow() {
    // The fewest of three looks a millisecond apart, each with this
    // process's running threads counted before and after the machine's (an
    // idle OpenMP thread stops spinning and sleeps at any moment): a lone
    // look took a thread of ours, or a passing process, for a busy core.
    int fewest = -1;
    for (int look = 0; look < 3; ++look) {
        if (look > 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
        const int before = ownRunningThreads(), all = machineRunning(), after = ownRunningThreads();
        if (all < 0) return 0;
        const int others = std::max(0, all - std::max(before, after));
        fewest = fewest < 0 ? others : std::min(fewest, others);
    }
    return fewest;
}

int ThreadGovernor::coresNow() {
    cpu_set_t set;
    if (sched_getaffinity(0, sizeof set, &set) == 0) return CPU_COUNT(&set);
    return int(std::max(1u, std::thread::hardware_concurrency()));
}

int ThreadGovernor::threadsAllowed() {
#ifdef _OPENMP
    // omp_get_max_threads, not the processor count: a user can lower it
    return omp_get_max_threads();
#else
    return 1;
#endif
}

int ThreadGovernor::threadsForShortWork() {
    return othersRunningNow() + threadsAllowed() > coresNow() ? 1 : 0;
}

// Starts on one thread and tries all after its first window: a busy machine
// then never pays for a slow start, a quiet one pays one window.
ThreadGovernor::ThreadGovernor(int most, int othersRunning, int cores)
    : m_most(most), m_current(1), m_sinceProbe(kFirstProbeSeconds), m_probeEvery(kFirstProbeSeconds) {
    if (cores > 0 && othersRunning + most > cores) {
        m_sinceProbe = 0;
        m_probeEvery = kBusyFirstProbeSeconds;
    }
}

void ThreadGovernor::reset(int most, int othersRunning, int cores) {
    *this = ThreadGovernor(most, othersRunning, cores);
}

void ThreadGovernor::stepTook(double seconds) {
    if (m_most <= 1) return;
    if (m_settling) {   // the first step on a changed count: counted in the probe's cost only
        m_settling = false;
        m_settleSeconds = seconds;
        return;
    }
    ++m_windowSteps;
    m_windowSeconds += seconds;
    const int steps = m_probing ? kProbeSteps : kWindowSteps;
    if (m_windowSteps >= steps && m_windowSeconds >= kWindowSeconds) endWindow();
}

void ThreadGovernor::endWindow() {
    const double perStep = m_windowSeconds / m_windowSteps;
    if (m_probing) {
        endProbe(perStep);
    } else if (m_confirming) {
        m_confirming = false;
        if (perStep > m_previousPerStep) {
            // the probe was lucky (the other process paused for it): back at
            // once, and try again later, as after a failed probe
            m_current = other();
            m_currentPerStep = m_previousPerStep;
            ++m_switches;
            m_settling = true;
            setProbeEvery(2 * m_probeEvery);
        } else {
            m_currentPerStep = perStep;
            setProbeEvery(kFirstProbeSeconds);   // the machine changed: look again soon
        }
        m_sinceProbe = 0;
    } else {
        m_currentPerStep = perStep;
        m_sinceProbe += m_windowSeconds;
        m_probing = m_sinceProbe >= m_probeEvery;
        m_settling = m_probing;
    }
    m_windowSteps = 0;
    m_windowSeconds = 0;
}

void ThreadGovernor::endProbe(double perStep) {
    m_probing = false;
    // waking the other threads beside a busy process took 72-76 ms at 10,000
    // particles, against 3.6 ms for a step: it is what a probe costs there
    m_lastProbeSeconds = m_settleSeconds + m_windowSeconds;
    if (m_currentPerStep > 0 && perStep < kMargin * m_currentPerStep) {
        m_previousPerStep = m_currentPerStep;
        m_current = other();
        m_currentPerStep = perStep;
        ++m_switches;
        m_confirming = true;   // the next window on it must hold
    } else {
        setProbeEvery(2 * m_probeEvery);
        m_settling = true;     // back on the current count
    }
    m_sinceProbe = 0;
}

void ThreadGovernor::setProbeEvery(double seconds) {
    m_probeEvery = std::max(std::min(seconds, kLatestProbeSeconds), m_lastProbeSeconds / kProbeShare);
}

}  // namespace surfel::model
