// SPDX-License-Identifier: GPL-3.0-or-later
#include "param_table.h"

#include <cmath>

namespace surfel::model {

namespace {

using T = ParamDef::Type;

// One accessor per field. A captureless lambda converts to the table's
// function pointer, which reaches the rules' nested fields too (a pointer to
// member cannot).
ParamDef number(const char* key, double& (*ref)(Params&)) { return {key, T::Number, ref}; }
ParamDef integer(const char* key, int& (*ref)(Params&)) { return {key, T::Integer, nullptr, ref}; }
ParamDef flag(const char* key, bool& (*ref)(Params&)) { return {key, T::Switch, nullptr, nullptr, ref}; }

ParamDef docked(ParamDef d, const char* label, double step = 0, int decimals = 4) {
    d.label = label;
    d.step = step;
    d.decimals = decimals;
    return d;
}

ParamDef docked(ParamDef d, const char* label, const char* text, const char* tip) {
    d.label = label;
    d.text = text;
    d.tip = tip;
    return d;
}

ParamDef summary(ParamDef d) {
    d.summary = true;
    return d;
}

std::vector<ParamDef> makeTable() {
    return {
        // spacing potential
        summary(docked(number("r0", [](Params& p) -> double& { return p.r0; }), "r0 (spacing)", 0.1, 9)),
        number("epsilon", [](Params& p) -> double& { return p.epsilon; }),
        integer("lj_n", [](Params& p) -> int& { return p.ljN; }),
        integer("lj_m", [](Params& p) -> int& { return p.ljM; }),
        number("morse_alpha", [](Params& p) -> double& { return p.morseAlpha; }),
        number("lj_cap", [](Params& p) -> double& { return p.ljCap; }),
        // psi and the weights of eq. 8
        summary(docked(number("psi_a", [](Params& p) -> double& { return p.psiA; }), "psi a (r0)", 0.05)),
        summary(docked(number("psi_b", [](Params& p) -> double& { return p.psiB; }), "psi b (r0)", 0.05)),
        number("psi_k", [](Params& p) -> double& { return p.psiK; }),
        flag("anisotropic", [](Params& p) -> bool& { return p.anisotropic; }),
        summary(docked(number("alpha_lj", [](Params& p) -> double& { return p.alphaLJ; }), "alpha spacing", 0.1)),
        summary(docked(number("alpha_p", [](Params& p) -> double& { return p.alphaP; }), "alpha co-planarity", 0.1)),
        summary(docked(number("alpha_n", [](Params& p) -> double& { return p.alphaN; }), "alpha co-normality", 0.1)),
        summary(docked(number("alpha_c", [](Params& p) -> double& { return p.alphaC; }), "alpha co-circularity", 0.1)),
        // range
        summary(number("cutoff", [](Params& p) -> double& { return p.cutoff; })),
        number("cutoff_start", [](Params& p) -> double& { return p.cutoffStart; }),
        number("orient_cutoff", [](Params& p) -> double& { return p.orientCutoff; }),
        number("skin", [](Params& p) -> double& { return p.skin; }),
        flag("float_kernel", [](Params& p) -> bool& { return p.floatKernel; }),
        // dynamics
        docked(number("damping_v", [](Params& p) -> double& { return p.dampingV; }), "damping (linear, m / tau)", 0.1),
        docked(number("damping_w", [](Params& p) -> double& { return p.dampingW; }),
               "damping (angular, m r0^2 / tau)", 0.1),
        summary(docked(number("dt", [](Params& p) -> double& { return p.dt; }), "time step (tau)", 0.001)),
        docked(flag("adaptive_dt", [](Params& p) -> bool& { return p.adaptiveDt; }), "adaptive step",
               "follow the stability limit",
               "the step becomes 0.85 of the estimated stable step (implicit: grows while calm)"),
        number("mass", [](Params& p) -> double& { return p.mass; }),
        number("inertia", [](Params& p) -> double& { return p.inertia; }),
        number("max_step", [](Params& p) -> double& { return p.maxStep; }),
        integer("threads", [](Params& p) -> int& { return p.threads; }),
        // heat
        docked(number("heat_decay", [](Params& p) -> double& { return p.heatDecay; }),
               "heat decay time (tau; 0: none)", 0.5),
        docked(flag("heat_gating", [](Params& p) -> bool& { return p.heatGating; }), "heat gating",
               "only hot particles move", nullptr),
        number("cold_below", [](Params& p) -> double& { return p.coldBelow; }),
        number("melt_from", [](Params& p) -> double& { return p.meltFrom; }),
        number("melt_full", [](Params& p) -> double& { return p.meltFull; }),
        // sleeping
        docked(flag("sleeping", [](Params& p) -> bool& { return p.sleeping; }), "sleeping", "skip settled particles",
               "particles at rest sleep until something near them moves"),
        number("sleep_speed", [](Params& p) -> double& { return p.sleepSpeed; }),
        number("sleep_force", [](Params& p) -> double& { return p.sleepForce; }),
        integer("sleep_steps", [](Params& p) -> int& { return p.sleepSteps; }),
        number("wake_speed", [](Params& p) -> double& { return p.wakeSpeed; }),
        // curvature-adaptive spacing
        docked(flag("adaptive_spacing", [](Params& p) -> bool& { return p.adaptiveSpacing; }), "adaptive spacing",
               "spacing follows curvature",
               "each particle's r0 follows the local curvature within the bounds below: "
               "flat regions get fewer particles for the same geometric error"),
        docked(number("spacing_min_scale", [](Params& p) -> double& { return p.spacingRule.minScale; }),
               "finest spacing (r0)", 0.05, 3),
        docked(number("spacing_max_scale", [](Params& p) -> double& { return p.spacingRule.maxScale; }),
               "coarsest spacing (r0)", 0.05, 3),
        docked(number("spacing_tolerance", [](Params& p) -> double& { return p.spacingRule.tolerance; }),
               "chord tolerance (r0)", 0.005, 3),
        number("spacing_grading", [](Params& p) -> double& { return p.spacingRule.grading; }),
        number("spacing_rate", [](Params& p) -> double& { return p.spacingRule.rate; }),
        integer("spacing_every", [](Params& p) -> int& { return p.spacingRule.every; }),
        number("spacing_crowd", [](Params& p) -> double& { return p.spacingRule.crowd; }),
        number("spacing_grow_gap", [](Params& p) -> double& { return p.spacingRule.growGap; }),
        // creation and removal (paper section 7); a docked count is steps, 0 off
        docked(integer("stretch_every", [](Params& p) -> int& { return p.stretchEvery; }),
               "stretch rule every (steps)"),
        number("stretch_d_min", [](Params& p) -> double& { return p.stretchRule.dMin; }),
        number("stretch_d_max", [](Params& p) -> double& { return p.stretchRule.dMax; }),
        number("stretch_r_empty", [](Params& p) -> double& { return p.stretchRule.rEmpty; }),
        number("stretch_min_normal_cos", [](Params& p) -> double& { return p.stretchRule.minNormalCos; }),
        number("stretch_max_chord_cos", [](Params& p) -> double& { return p.stretchRule.maxChordCos; }),
        integer("grow_every", [](Params& p) -> int& { return p.growEvery; }),
        integer("grow_n_min", [](Params& p) -> int& { return p.growRule.nMin; }),
        integer("grow_n_max", [](Params& p) -> int& { return p.growRule.nMax; }),
        number("grow_theta_min", [](Params& p) -> double& { return p.growRule.thetaMin; }),
        number("grow_theta_max", [](Params& p) -> double& { return p.growRule.thetaMax; }),
        number("grow_immediate", [](Params& p) -> double& { return p.growRule.immediate; }),
        number("grow_r_empty", [](Params& p) -> double& { return p.growRule.rEmpty; }),
        docked(integer("crowd_every", [](Params& p) -> int& { return p.crowdEvery; }),
               "merge crowded every (steps)"),
        number("crowd_fraction", [](Params& p) -> double& { return p.crowdFraction; }),
    };
}

}  // namespace

double ParamDef::get(const Params& p) const {
    Params& q = const_cast<Params&>(p);   // the accessors only read here
    switch (type) {
    case T::Number: return number(q);
    case T::Integer: return integer(q);
    case T::Switch: return flag(q) ? 1 : 0;
    }
    return 0;
}

void ParamDef::set(Params& p, double v) const {
    switch (type) {
    case T::Number: number(p) = v; break;
    case T::Integer: integer(p) = int(std::lround(v)); break;
    case T::Switch: flag(p) = v != 0; break;
    }
}

const std::vector<ParamDef>& paramTable() {
    static const std::vector<ParamDef> table = makeTable();
    return table;
}

const ParamDef* findParam(std::string_view key) {
    for (const ParamDef& d : paramTable())
        if (key == d.key) return &d;
    return nullptr;
}

}  // namespace surfel::model
