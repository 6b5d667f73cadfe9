// SPDX-License-Identifier: GPL-3.0-or-later
#include "guarded_run.h"

#include <cmath>

namespace surfel::model {

RunReport runGuarded(World& w, long long steps, const GuardSettings& settings, const std::function<void(long long)>& onStep) {
    GuardedStepper guard(settings);
    guard.setAdaptive(w, w.params().adaptiveDt);
    RunReport rep;
    while (steps < 0 ? w.playing() : rep.steps < steps) {
        const std::uint64_t at = w.stepCount() + 1;
        const StepResult r = guard.step(w);
        ++rep.steps;
        if (guard.failed()) {
            rep.failed = true;
            rep.error = "step " + std::to_string(at) + ": " + r.error;
            break;
        }
        if (onStep) onStep(rep.steps);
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
    if (guard.estimates() > 0) rep.margin = guard.stability().margin(rep.dt);
    return rep;
}

}  // namespace surfel::model
