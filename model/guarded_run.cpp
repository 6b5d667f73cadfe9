// SPDX-License-Identifier: GPL-3.0-or-later
#include "guarded_run.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace surfel::model {

GuardSettings headlessGuard() {
    GuardSettings g;
    g.capAtLimit = true;
    g.adaptive = false;
    return g;
}

RunReport runGuarded(World& w, long long steps, const GuardSettings& settings,
                     const std::function<bool(long long)>& progress) {
    GuardedStepper guard(settings);
    guard.setAdaptive(w, w.params().adaptiveDt);
    RunReport rep;
    rep.smallestDt = std::numeric_limits<double>::infinity();
    while (steps < 0 ? w.playing() : rep.steps < steps) {
        const std::uint64_t at = w.stepCount() + 1;
        const StepResult r = guard.step(w);
        ++rep.steps;
        rep.smallestDt = std::min(rep.smallestDt, w.effectiveDt());
        if (guard.failed()) {
            rep.failed = true;
            rep.error = "step " + std::to_string(at) + ": " + r.error;
            break;
        }
        if (progress && rep.steps % 100 == 0 && !progress(rep.steps)) break;
    }
    // a run cut short while the guard was still halving ends on its last
    // checkpoint; if even that is not finite (a force overflows at any
    // step), the run has nothing to give
    if (!rep.failed && rep.steps > 0 && !std::isfinite(w.potentialEnergy())) {
        rep.failed = true;
        rep.error = "step " + std::to_string(w.stepCount() + 1) + ": the energy is not finite at any step tried";
    }
    rep.rollbacks = guard.rollbacks();
    rep.dt = w.effectiveDt();
    if (!std::isfinite(rep.smallestDt)) rep.smallestDt = rep.dt;
    if (guard.estimates() > 0) rep.margin = guard.stability().margin(rep.dt);
    return rep;
}

}  // namespace surfel::model
