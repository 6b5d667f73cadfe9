// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// How many threads a step uses when the scene leaves it to the solver: the
/// threads available, or one, whichever measures faster now.
///
/// Every step forks and joins its threads several times (the force pass's
/// two phases, the integrator's loops). When another process keeps a core
/// busy, the thread scheduled beside it runs in slices, and every join waits
/// for it: beside one CPU-bound process a 10,000-particle sheet relaxed at
/// 242 steps/s on one thread and 29.5 on two. So the governor times the steps
/// and, now and then, tries the other count for a few steps, keeping it if
/// it is faster and stays faster for a window after the switch. Results do
/// not depend on it: the solver's sums run in an order fixed by the
/// particles, not the threads (bitwise identical for any count).

namespace surfel::model {

class ThreadGovernor {
public:
    /// `most`: the threads the solver may use (from OMP_NUM_THREADS or the
    /// cores). `othersRunning`: other processes' threads running or ready to
    /// run now (othersRunningNow()); where they and `most` threads are more
    /// than the cores, one of ours would share a core, and the governor starts
    /// on one thread and first tries all later (kBusyFirstProbeSeconds).
    explicit ThreadGovernor(int most = 1, int othersRunning = 0, int cores = 0);

    /// Threads for the next step.
    int threads() const { return m_probing ? other() : m_current; }
    /// Records the wall time of a step run with threads().
    void stepTook(double seconds);
    /// Forgets what was measured (the count changed).
    void reset(int most, int othersRunning = 0, int cores = 0);
    /// Threads of other processes running or waiting for a core now (Linux's
    /// /proc/stat less this process's running threads); 0 where unknown.
    static int othersRunningNow();
    /// Cores this process may run on.
    static int coresNow();
    /// Threads a parallel loop may use: OpenMP's limit, which honours
    /// OMP_NUM_THREADS and the affinity mask; 1 without OpenMP.
    static int threadsAllowed();
    /// Threads for one run of parallel work too short to measure (a fit's
    /// fields, a triangulation), decided as it starts: 0 (all allowed) on a
    /// quiet machine, 1 where another process's thread would share a core
    /// with one of ours, and every join would wait for it.
    static int threadsForShortWork();
    int most() const { return m_most; }
    /// Switches so far between one and all threads, for reports and tests.
    int switches() const { return m_switches; }

private:
    int other() const { return m_current == 1 ? m_most : 1; }
    void endWindow();
    void endProbe(double perStep);
    void setProbeEvery(double seconds);

    int m_most, m_current;
    bool m_probing = false;
    bool m_settling = false;       ///< the next step is the first on a changed count: not timed
    bool m_confirming = false;     ///< just switched: the next window must be faster than before
    double m_previousPerStep = 0;  ///< the count switched from, s a step
    double m_lastProbeSeconds = 0; ///< how long the last probe took, its first step included
    double m_settleSeconds = 0;    ///< the last untimed first step on a changed count
    int m_windowSteps = 0;
    double m_windowSeconds = 0;
    double m_currentPerStep = 0;   ///< the last window at m_current, s a step
    double m_sinceProbe;           ///< seconds since the last probe ended
    double m_probeEvery;           ///< seconds between probes now
    int m_switches = 0;
};

}  // namespace surfel::model
