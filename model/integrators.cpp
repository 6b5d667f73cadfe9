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

bool pinned(const ParticleSet& s, int i) { return s.flags[i] & ParticleFlag::Fixed; }

/// Limits a displacement to maxStep; returns true when it had to.
bool clampStep(Vec3& dp, double maxStep) {
    const double len2 = dp.squaredNorm();
    if (len2 <= maxStep * maxStep) return false;
    dp *= maxStep / std::sqrt(len2);
    return true;
}

void freeze(ParticleSet& s, int i) {
    s.v[i].setZero();
    s.omega[i].setZero();
}

/// The paper's method: forward Euler with explicit damping forces.
class ExplicitEuler final : public Integrator {
public:
    int advance(ParticleSet& s, const ForceSource& forces, const StepSettings& st,
                ForceResult& f) override {
        forces(view(s), f);
        int clamped = 0;
        for (int i = 0; i < s.size(); ++i) {
            if (pinned(s, i)) { freeze(s, i); continue; }
            Vec3 dp = st.dt * s.v[i];
            clamped += clampStep(dp, st.maxStep);
            s.p[i] += dp;
            s.q[i] = rotateBy(s.q[i], st.dt * s.omega[i]);
            s.v[i] += st.dt * (f.f[i] - st.dampingV * s.v[i]) / s.mass[i];
            s.omega[i] += st.dt * (f.t[i] - st.dampingW * s.omega[i]) / s.inertia[i];
        }
        return clamped;
    }
};

/// Semi-implicit (symplectic) Euler with implicit damping (note 4.1).
class SymplecticEuler final : public Integrator {
public:
    int advance(ParticleSet& s, const ForceSource& forces, const StepSettings& st,
                ForceResult& f) override {
        forces(view(s), f);
        int clamped = 0;
        for (int i = 0; i < s.size(); ++i) {
            if (pinned(s, i)) { freeze(s, i); continue; }
            const double m = s.mass[i], I = s.inertia[i];
            s.v[i] = (s.v[i] + st.dt * f.f[i] / m) / (1 + st.dt * st.dampingV / m);
            s.omega[i] = (s.omega[i] + st.dt * f.t[i] / I) / (1 + st.dt * st.dampingW / I);
            Vec3 dp = st.dt * s.v[i];
            if (clampStep(dp, st.maxStep)) {
                ++clamped;
                s.v[i] = dp / st.dt;
            }
            s.p[i] += dp;
            s.q[i] = rotateBy(s.q[i], st.dt * s.omega[i]);
        }
        return clamped;
    }
};

/// Velocity Verlet (kick-drift-kick); the closing kick treats damping
/// implicitly. Forces at the end of a step are reused at the next start.
class VelocityVerlet final : public Integrator {
public:
    int advance(ParticleSet& s, const ForceSource& forces, const StepSettings& st,
                ForceResult& start) override {
        if (!m_cached || m_f.f.size() != std::size_t(s.size())) forces(view(s), m_f);
        start = m_f;
        const double h = 0.5 * st.dt;
        int clamped = 0;
        for (int i = 0; i < s.size(); ++i) {
            if (pinned(s, i)) { freeze(s, i); continue; }
            s.v[i] += h * (m_f.f[i] - st.dampingV * s.v[i]) / s.mass[i];
            s.omega[i] += h * (m_f.t[i] - st.dampingW * s.omega[i]) / s.inertia[i];
            Vec3 dp = st.dt * s.v[i];
            if (clampStep(dp, st.maxStep)) {
                ++clamped;
                s.v[i] = dp / st.dt;
            }
            s.p[i] += dp;
            s.q[i] = rotateBy(s.q[i], st.dt * s.omega[i]);
        }
        forces(view(s), m_f);
        for (int i = 0; i < s.size(); ++i) {
            if (pinned(s, i)) continue;
            const double m = s.mass[i], I = s.inertia[i];
            s.v[i] = (s.v[i] + h * m_f.f[i] / m) / (1 + h * st.dampingV / m);
            s.omega[i] = (s.omega[i] + h * m_f.t[i] / I) / (1 + h * st.dampingW / I);
        }
        m_cached = true;
        return clamped;
    }
    void reset() override { m_cached = false; }

private:
    ForceResult m_f;
    bool m_cached = false;
};

/// Classical Runge-Kutta 4 on (p, v, omega); frames follow the stage
/// rotation vectors from the start frame.
class RungeKutta4 final : public Integrator {
public:
    int advance(ParticleSet& s, const ForceSource& forces, const StepSettings& st,
                ForceResult& start) override {
        const int n = s.size();
        const double dt = st.dt;
        m_p0 = s.p;
        m_q0 = s.q;
        m_v0 = s.v;
        m_w0 = s.omega;
        m_stageP = m_p0;
        m_stageQ = m_q0;
        m_dp.assign(n, Vec3::Zero());
        m_dv.assign(n, Vec3::Zero());
        m_dw.assign(n, Vec3::Zero());
        m_rot.assign(n, Vec3::Zero());
        static constexpr double c[4] = {0, 0.5, 0.5, 1};
        static constexpr double wgt[4] = {1.0 / 6, 2.0 / 6, 2.0 / 6, 1.0 / 6};
        Vec3 kp, kv, kw;
        std::vector<Vec3> vStage(m_v0), wStage(m_w0);
        for (int stage = 0; stage < 4; ++stage) {
            ForceResult& f = stage == 0 ? start : m_f;
            forces(ConfigView{m_stageP, m_stageQ, s.flags}, f);
            std::vector<Vec3> vNext(n), wNext(n);
            for (int i = 0; i < n; ++i) {
                if (pinned(s, i)) continue;
                // derivatives at this stage
                kp = vStage[i];
                kv = (f.f[i] - st.dampingV * vStage[i]) / s.mass[i];
                kw = (f.t[i] - st.dampingW * wStage[i]) / s.inertia[i];
                m_dp[i] += wgt[stage] * kp;
                m_dv[i] += wgt[stage] * kv;
                m_rot[i] += wgt[stage] * wStage[i];
                m_dw[i] += wgt[stage] * kw;
                if (stage < 3) {   // state of the next stage
                    const double h = c[stage + 1] * dt;
                    m_stageP[i] = m_p0[i] + h * kp;
                    m_stageQ[i] = rotateBy(m_q0[i], h * wStage[i]);
                    vNext[i] = m_v0[i] + h * kv;
                    wNext[i] = m_w0[i] + h * kw;
                }
            }
            vStage.swap(vNext);
            wStage.swap(wNext);
        }
        int clamped = 0;
        for (int i = 0; i < n; ++i) {
            if (pinned(s, i)) { freeze(s, i); continue; }
            Vec3 dp = dt * m_dp[i];
            clamped += clampStep(dp, st.maxStep);
            s.p[i] = m_p0[i] + dp;
            s.q[i] = rotateBy(m_q0[i], dt * m_rot[i]);
            s.v[i] = m_v0[i] + dt * m_dv[i];
            s.omega[i] = m_w0[i] + dt * m_dw[i];
        }
        return clamped;
    }

private:
    std::vector<Vec3> m_stageP;
    std::vector<Quat> m_stageQ;
    ForceResult m_f;
    std::vector<Vec3> m_p0, m_v0, m_w0, m_dp, m_dv, m_dw, m_rot;
    std::vector<Quat> m_q0;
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
