// SPDX-License-Identifier: GPL-3.0-or-later
#include "integrators.h"

#include <algorithm>
#include <cmath>

namespace surfel::model {

Quat rotateBy(const Quat& q, const Vec3& w) {
    const double t2 = w.squaredNorm();
    double c, k;   // cos(theta/2) and sin(theta/2)/theta
    if (t2 < 0.01) {
        // series to theta^8 (error < 1e-14 for theta < 0.1): per-step rotations are
        // small, and avoiding libm here keeps the step loop free of calls
        // (the divisors as reciprocal products: eight divisions were a tenth
        // of a step's time)
        c = 1 - t2 * (1.0 / 8) * (1 - t2 * (1.0 / 48) * (1 - t2 * (1.0 / 120) * (1 - t2 * (1.0 / 224))));
        k = 0.5 * (1 - t2 * (1.0 / 24) * (1 - t2 * (1.0 / 80) * (1 - t2 * (1.0 / 168) * (1 - t2 * (1.0 / 288)))));
    } else {
        const double theta = std::sqrt(t2);
        c = std::cos(0.5 * theta);
        k = std::sin(0.5 * theta) / theta;
    }
    const Quat dq(c, k * w.x(), k * w.y(), k * w.z());
    Quat r = dq * q;
    r.coeffs() *= 1 / r.coeffs().norm();   // normalized(), with one division in place of four
    return r;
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
            next.omega[i] = s.omega[i] + st.dt * (f.t[i] - st.dampingW * s.omega[i]) / (st.inertiaUnit * s.inertia[i]);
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
            const double m = s.mass[i], I = st.inertiaUnit * s.inertia[i];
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
            const Vec3 w = s.omega[i] + h * (m_f.t[i] - st.dampingW * s.omega[i]) / (st.inertiaUnit * s.inertia[i]);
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
            const double m = s.mass[i], I = st.inertiaUnit * s.inertia[i];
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
                const Vec3 kwd = (f.t[i] - st.dampingW * kw) / (st.inertiaUnit * s.inertia[i]);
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


/// Linearised backward Euler on (p, theta): with u = (v, omega), M the mass
/// and inertia, D the damping and K = dF/dy the force Jacobian,
///     (M + h D - h^2 K) u' = M u + h F,   y' = y + h u'
/// (one Newton step of backward Euler). K is never formed: its product
/// with a vector is a directional difference of the forces, so any force
/// the world adds (springs, attractors, melting) is linearised too. The
/// system is solved by Jacobi-preconditioned conjugate gradients from the
/// symplectic-Euler velocity; the solve stops early on negative curvature
/// (K not negative definite: a buckling or collapsing configuration), which
/// keeps the step a descent step of the damped system. The rotational
/// unknown is L omega and its rows are divided by L (L = StepSettings::length),
/// a symmetric change of variables that puts both halves in the same units,
/// so the residual, the probe and the stopping test are the same at any scale.
class ImplicitEuler final : public Integrator {
public:
    int advance(const ParticleSet& s, Motion& next, const ForceSource& forces,
                const StepSettings& st, ForceResult& f0) override {
        const int n = s.size();
        const double h = st.dt;
        forces(view(s), f0);
        m_iterations = 0;
        resize(n);
        // right-hand side b = M u + h F and the preconditioner diag(M + h D)
        for (int i = 0; i < n; ++i) {
            if (pinned(s, i)) {
                m_b[i].setZero();
                continue;
            }
            const double I = st.inertiaUnit * s.inertia[i], L = st.length;
            m_b[i] << s.mass[i] * s.v[i] + h * f0.f[i], (I * s.omega[i] + h * f0.t[i]) / L;
            m_diag[i] << Vec3::Constant(s.mass[i] + h * st.dampingV), Vec3::Constant((I + h * st.dampingW) / (L * L));
        }
        // start from the explicit prediction, u = P^-1 b
        for (int i = 0; i < n; ++i) m_x[i] = pinned(s, i) ? Vec6::Zero() : Vec6(m_b[i].cwiseQuotient(m_diag[i]));
        applySystem(s, forces, st, f0, m_x, m_ax);
        for (int i = 0; i < n; ++i) m_r[i] = m_b[i] - m_ax[i];
        solve(s, forces, st, f0);

        next.resize(n);
        int clamped = 0;
        for (int i = 0; i < n; ++i) {
            if (pinned(s, i)) { keep(s, next, i); continue; }
            Vec3 v = m_x[i].head<3>();
            const Vec3 w = m_x[i].tail<3>() / st.length;
            Vec3 dp = h * v;
            if (clampStep(dp, st.maxStep)) {
                ++clamped;
                v = dp / h;
            }
            next.v[i] = v;
            next.omega[i] = w;
            next.p[i] = s.p[i] + dp;
            next.q[i] = rotateBy(s.q[i], h * w);
        }
        return clamped;
    }

    int lastIterations() const { return m_iterations; }

    /// Relative residual at which the solve stops, and its iteration cap.
    static constexpr double kTolerance = 1e-3;
    static constexpr int kMaxIterations = 30;

private:
    using Vec6 = Eigen::Matrix<double, 6, 1>;

    void resize(int n) {
        for (auto* v : {&m_b, &m_diag, &m_x, &m_r, &m_z, &m_d, &m_ax}) v->resize(n);
        m_diag.assign(n, Vec6::Ones());
    }

    static double dot(const std::vector<Vec6>& a, const std::vector<Vec6>& b) {
        double sum = 0;   // serial: the same sum for any thread count
        for (std::size_t i = 0; i < a.size(); ++i) sum += a[i].dot(b[i]);
        return sum;
    }

    void precondition() {
        for (std::size_t i = 0; i < m_r.size(); ++i) m_z[i] = m_r[i].cwiseQuotient(m_diag[i]);
    }

    void solve(const ParticleSet& s, const ForceSource& forces, const StepSettings& st, const ForceResult& f0) {
        const double bNorm = std::sqrt(dot(m_b, m_b));
        if (bNorm == 0) return;
        precondition();
        m_d = m_z;
        double rz = dot(m_r, m_z);
        for (m_iterations = 0; m_iterations < kMaxIterations; ++m_iterations) {
            if (std::sqrt(dot(m_r, m_r)) <= kTolerance * bNorm) break;
            applySystem(s, forces, st, f0, m_d, m_ax);
            const double curvature = dot(m_d, m_ax);
            if (!(curvature > 0)) break;   // negative curvature: keep what we have
            const double alpha = rz / curvature;
            for (std::size_t i = 0; i < m_x.size(); ++i) {
                m_x[i] += alpha * m_d[i];
                m_r[i] -= alpha * m_ax[i];
            }
            precondition();
            const double rzNext = dot(m_r, m_z);
            const double beta = rzNext / rz;
            rz = rzNext;
            for (std::size_t i = 0; i < m_d.size(); ++i) m_d[i] = m_z[i] + beta * m_d[i];
        }
    }

    /// out = (M + h D - h^2 K) u, with K u = (F(y + eps u) - F(y)) / eps.
    void applySystem(const ParticleSet& s, const ForceSource& forces, const StepSettings& st,
                     const ForceResult& f0, const std::vector<Vec6>& u, std::vector<Vec6>& out) {
        const int n = s.size();
        double uMax = 0;
        for (int i = 0; i < n; ++i) uMax = std::max(uMax, u[i].cwiseAbs().maxCoeff());
        out.assign(n, Vec6::Zero());
        if (uMax == 0) return;
        // a displacement of 1e-5 of the step clamp (1e-6 r0): far above the
        // rounding of positions, far below the scale on which forces bend
        const double eps = 1e-5 * st.maxStep / uMax;
        m_probe.p = s.p;
        m_probe.q = s.q;
        for (int i = 0; i < n; ++i) {
            if (pinned(s, i)) continue;
            m_probe.p[i] += eps * u[i].head<3>();
            m_probe.q[i] = rotateBy(s.q[i], eps / st.length * u[i].tail<3>());
        }
        forces(ConfigView{m_probe.p, m_probe.q, s.flags}, m_f);
        const double h = st.dt, h2 = h * h;
        for (int i = 0; i < n; ++i) {
            if (pinned(s, i)) continue;
            Vec6 ku;
            ku << (m_f.f[i] - f0.f[i]) / eps, (m_f.t[i] - f0.t[i]) / (eps * st.length);
            out[i] = m_diag[i].cwiseProduct(u[i]) - h2 * ku;
        }
    }

    std::vector<Vec6> m_b, m_diag, m_x, m_r, m_z, m_d, m_ax;
    Motion m_probe;
    ForceResult m_f;
    int m_iterations = 0;
};

}  // namespace

std::unique_ptr<Integrator> makeIntegrator(IntegratorKind kind) {
    switch (kind) {
    case IntegratorKind::ExplicitEuler: return std::make_unique<ExplicitEuler>();
    case IntegratorKind::SymplecticEuler: return std::make_unique<SymplecticEuler>();
    case IntegratorKind::VelocityVerlet: return std::make_unique<VelocityVerlet>();
    case IntegratorKind::RK4: return std::make_unique<RungeKutta4>();
    case IntegratorKind::ImplicitEuler: return std::make_unique<ImplicitEuler>();
    }
    return std::make_unique<SymplecticEuler>();
}

}  // namespace surfel::model
