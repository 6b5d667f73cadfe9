// SPDX-License-Identifier: GPL-3.0-or-later
#include "integrators.h"

#include <cmath>

namespace surfel::model {

Quat rotateBy(const Quat& q, const Vec3& w) {
    const double t2 = w.squaredNorm();
    double c, k;   // cos(theta/2) and sin(theta/2)/theta
    if (t2 < 0.01) {
        // series to theta^8 (error < 1e-14 for theta < 0.1): per-step rotations are
        // small, and avoiding libm here keeps the step loop free of calls
        c = 1 - t2 / 8 * (1 - t2 / 48 * (1 - t2 / 120 * (1 - t2 / 224)));
        k = 0.5 * (1 - t2 / 24 * (1 - t2 / 80 * (1 - t2 / 168 * (1 - t2 / 288))));
    } else {
        const double theta = std::sqrt(t2);
        c = std::cos(0.5 * theta);
        k = std::sin(0.5 * theta) / theta;
    }
    const Quat dq(c, k * w.x(), k * w.y(), k * w.z());
    return (dq * q).normalized();
}

namespace {

ConfigView view(const ParticleSet& s) { return {s.p, s.q, s.flags}; }

bool pinned(const ParticleSet& s, int i) { return s.flags[i] & (ParticleFlag::Fixed | ParticleFlag::Frozen); }

/// Limits a displacement to maxStep; returns true when it had to.
bool clampStep(Vec3& dp, double maxStep) {
    const double len2 = dp.squaredNorm();
    if (len2 <= maxStep * maxStep) return false;
    dp *= maxStep / std::sqrt(len2);
    return true;
}

void keep(const ParticleSet& s, Motion& next, int i) {
    next.p[i] = s.p[i];
    next.q[i] = s.q[i];
    next.v[i].setZero();
    next.omega[i].setZero();
}

/// The paper's method: forward Euler with explicit damping forces.
class ExplicitEuler final : public Integrator {
public:
    int advance(const ParticleSet& s, Motion& next, const ForceSource& forces,
                const StepSettings& st, ForceResult& f) override {
        forces(view(s), f);
        next.resize(s.size());
        int clamped = 0;
#pragma omp parallel for reduction(+ : clamped) schedule(static) num_threads(st.threads) if (st.threads > 1)
        for (int i = 0; i < s.size(); ++i) {
            if (pinned(s, i)) { keep(s, next, i); continue; }
            Vec3 dp = st.dt * s.v[i];
            clamped += clampStep(dp, st.maxStep);
            next.p[i] = s.p[i] + dp;
            next.q[i] = rotateBy(s.q[i], st.dt * s.omega[i]);
            next.v[i] = s.v[i] + st.dt * (f.f[i] - st.dampingV * s.v[i]) / s.mass[i];
            next.omega[i] = s.omega[i] + st.dt * (f.t[i] - st.dampingW * s.omega[i]) / s.inertia[i];
        }
        return clamped;
    }
};

/// Semi-implicit (symplectic) Euler with implicit damping (note 4.1).
class SymplecticEuler final : public Integrator {
public:
    int advance(const ParticleSet& s, Motion& next, const ForceSource& forces,
                const StepSettings& st, ForceResult& f) override {
        forces(view(s), f);
        next.resize(s.size());
        int clamped = 0;
#pragma omp parallel for reduction(+ : clamped) schedule(static) num_threads(st.threads) if (st.threads > 1)
        for (int i = 0; i < s.size(); ++i) {
            if (pinned(s, i)) { keep(s, next, i); continue; }
            const double m = s.mass[i], I = s.inertia[i];
            Vec3 v = (s.v[i] + st.dt * f.f[i] / m) / (1 + st.dt * st.dampingV / m);
            const Vec3 w = (s.omega[i] + st.dt * f.t[i] / I) / (1 + st.dt * st.dampingW / I);
            Vec3 dp = st.dt * v;
            if (clampStep(dp, st.maxStep)) {
                ++clamped;
                v = dp / st.dt;
            }
            next.v[i] = v;
            next.omega[i] = w;
            next.p[i] = s.p[i] + dp;
            next.q[i] = rotateBy(s.q[i], st.dt * w);
        }
        return clamped;
    }
};

/// Velocity Verlet (kick-drift-kick); the closing kick treats damping
/// implicitly. Forces at the end of a step are reused at the next start.
class VelocityVerlet final : public Integrator {
public:
    int advance(const ParticleSet& s, Motion& next, const ForceSource& forces,
                const StepSettings& st, ForceResult& start) override {
        if (!m_cached || m_f.f.size() != std::size_t(s.size())) forces(view(s), m_f);
        start = m_f;
        next.resize(s.size());
        const double h = 0.5 * st.dt;
        int clamped = 0;
#pragma omp parallel for reduction(+ : clamped) schedule(static) num_threads(st.threads) if (st.threads > 1)
        for (int i = 0; i < s.size(); ++i) {
            if (pinned(s, i)) { keep(s, next, i); continue; }
            Vec3 v = s.v[i] + h * (m_f.f[i] - st.dampingV * s.v[i]) / s.mass[i];
            const Vec3 w = s.omega[i] + h * (m_f.t[i] - st.dampingW * s.omega[i]) / s.inertia[i];
            Vec3 dp = st.dt * v;
            if (clampStep(dp, st.maxStep)) {
                ++clamped;
                v = dp / st.dt;
            }
            next.v[i] = v;
            next.omega[i] = w;
            next.p[i] = s.p[i] + dp;
            next.q[i] = rotateBy(s.q[i], st.dt * w);
        }
        forces(ConfigView{next.p, next.q, s.flags}, m_f);
#pragma omp parallel for schedule(static) num_threads(st.threads) if (st.threads > 1)
        for (int i = 0; i < s.size(); ++i) {
            if (pinned(s, i)) continue;
            const double m = s.mass[i], I = s.inertia[i];
            next.v[i] = (next.v[i] + h * m_f.f[i] / m) / (1 + h * st.dampingV / m);
            next.omega[i] = (next.omega[i] + h * m_f.t[i] / I) / (1 + h * st.dampingW / I);
        }
        m_cached = true;
        return clamped;
    }
    void reset() override { m_cached = false; }

private:
    ForceResult m_f;
    bool m_cached = false;
};

/// Classical Runge-Kutta 4 on (p, v, omega); stage frames are the start
/// frame turned by the stage's rotation vector.
class RungeKutta4 final : public Integrator {
public:
    int advance(const ParticleSet& s, Motion& next, const ForceSource& forces,
                const StepSettings& st, ForceResult& start) override {
        const int n = s.size();
        const double dt = st.dt;
        static constexpr double c[4] = {0, 0.5, 0.5, 1};
        static constexpr double wgt[4] = {1.0 / 6, 2.0 / 6, 2.0 / 6, 1.0 / 6};
        m_stage.p = s.p;
        m_stage.q = s.q;
        m_stage.v = s.v;
        m_stage.omega = s.omega;
        m_dp.assign(n, Vec3::Zero());
        m_dv.assign(n, Vec3::Zero());
        m_dw.assign(n, Vec3::Zero());
        m_rot.assign(n, Vec3::Zero());
        for (int stage = 0; stage < 4; ++stage) {
            ForceResult& f = stage == 0 ? start : m_f;
            forces(ConfigView{m_stage.p, m_stage.q, s.flags}, f);
#pragma omp parallel for schedule(static) num_threads(st.threads) if (st.threads > 1)
            for (int i = 0; i < n; ++i) {
                if (pinned(s, i)) continue;
                const Vec3 kp = m_stage.v[i];
                const Vec3 kw = m_stage.omega[i];
                const Vec3 kv = (f.f[i] - st.dampingV * kp) / s.mass[i];
                const Vec3 kwd = (f.t[i] - st.dampingW * kw) / s.inertia[i];
                m_dp[i] += wgt[stage] * kp;
                m_rot[i] += wgt[stage] * kw;
                m_dv[i] += wgt[stage] * kv;
                m_dw[i] += wgt[stage] * kwd;
                if (stage < 3) {   // state of the next stage
                    const double h = c[stage + 1] * dt;
                    m_stage.p[i] = s.p[i] + h * kp;
                    m_stage.q[i] = rotateBy(s.q[i], h * kw);
                    m_stage.v[i] = s.v[i] + h * kv;
                    m_stage.omega[i] = s.omega[i] + h * kwd;
                }
            }
        }
        next.resize(n);
        int clamped = 0;
#pragma omp parallel for reduction(+ : clamped) schedule(static) num_threads(st.threads) if (st.threads > 1)
        for (int i = 0; i < n; ++i) {
            if (pinned(s, i)) { keep(s, next, i); continue; }
            Vec3 dp = dt * m_dp[i];
            clamped += clampStep(dp, st.maxStep);
            next.p[i] = s.p[i] + dp;
            next.q[i] = rotateBy(s.q[i], dt * m_rot[i]);
            next.v[i] = s.v[i] + dt * m_dv[i];
            next.omega[i] = s.omega[i] + dt * m_dw[i];
        }
        return clamped;
    }

private:
    Motion m_stage;
    ForceResult m_f;
    std::vector<Vec3> m_dp, m_dv, m_dw, m_rot;
};

}  // namespace

std::unique_ptr<Integrator> makeIntegrator(IntegratorKind kind) {
    switch (kind) {
    case IntegratorKind::ExplicitEuler: return std::make_unique<ExplicitEuler>();
    case IntegratorKind::SymplecticEuler: return std::make_unique<SymplecticEuler>();
    case IntegratorKind::VelocityVerlet: return std::make_unique<VelocityVerlet>();
    case IntegratorKind::RK4: return std::make_unique<RungeKutta4>();
    }
    return std::make_unique<SymplecticEuler>();
}

}  // namespace surfel::model
