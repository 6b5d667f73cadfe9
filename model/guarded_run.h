// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Headless runs (the command line, tests, benchmarks): steps through the
/// divergence guard with its stability cap (on by default), so a scene at
/// any scale or with stiff parameters steps inside its limit without the
/// user touching dt, and a run that diverges anyway says at which step.

#include "step_guard.h"

#include <functional>
#include <string>

namespace surfel::model {

struct RunReport {
    long long steps = 0;          ///< steps taken (rollbacks count as steps)
    bool failed = false;          ///< diverged beyond what the guard can recover
    std::string error;            ///< "step N: why" when failed
    int rollbacks = 0;            ///< steps the guard rolled back and retook at half the step
    double dt = 0;                ///< the step in use at the end (tau)
    double margin = 0;            ///< the last estimate's limit over the step in use (0: none; infinite: implicit)
};

/// Steps `w` `steps` times, or while its timeline plays when steps < 0, and
/// stops at the first step that cannot be recovered. `onStep`, when given,
/// hears the number of steps taken after each one (progress displays).
RunReport runGuarded(World& w, long long steps, const GuardSettings& settings = {},
                     const std::function<void(long long)>& onStep = {});

}  // namespace surfel::model
