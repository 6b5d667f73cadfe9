// SPDX-License-Identifier: GPL-3.0-or-later
#include "thread_governor.h"

#include <algorithm>

namespace surfel::model {

namespace {
// A window holds a neighbour-list rebuild (every ten steps or so) and a few
// of the scheduler's slices (milliseconds); the two counts differ by 1.8x
// quiet and 3x to 8x beside a busy process, far beyond a window's noise.
constexpr int kWindowSteps = 10;
constexpr double kWindowSeconds = 0.02;
// How often the other count is tried: after a switch soon, then less often
// each time the choice holds, so a steady machine pays one slow window in
// 16 s at most.
constexpr double kFirstProbeSeconds = 0.5;
constexpr double kLatestProbeSeconds = 16.0;
// The other count must be this much faster to be taken: a switch on noise
// alone would only cost another probe, but this keeps the choice steady.
constexpr double kMargin = 0.9;
}  // namespace

// Starts on one thread and tries all after its first window: a busy machine
// then never pays for a slow start, a quiet one pays one window.
ThreadGovernor::ThreadGovernor(int most)
    : m_most(most), m_current(1), m_sinceProbe(kFirstProbeSeconds), m_probeEvery(kFirstProbeSeconds) {}

void ThreadGovernor::reset(int most) {
    *this = ThreadGovernor(most);
}

void ThreadGovernor::stepTook(double seconds) {
    if (m_most <= 1) return;
    ++m_windowSteps;
    m_windowSeconds += seconds;
    if (m_windowSteps >= kWindowSteps && m_windowSeconds >= kWindowSeconds) endWindow();
}

void ThreadGovernor::endWindow() {
    const double perStep = m_windowSeconds / m_windowSteps;
    if (m_probing) {
        m_probing = false;
        if (m_currentPerStep > 0 && perStep < kMargin * m_currentPerStep) {
            m_current = other();
            m_currentPerStep = perStep;
            ++m_switches;
            m_probeEvery = kFirstProbeSeconds;
        } else {
            m_probeEvery = std::min(2 * m_probeEvery, kLatestProbeSeconds);
        }
        m_sinceProbe = 0;
    } else {
        m_currentPerStep = perStep;
        m_sinceProbe += m_windowSeconds;
        m_probing = m_sinceProbe >= m_probeEvery;
    }
    m_windowSteps = 0;
    m_windowSeconds = 0;
}

}  // namespace surfel::model
