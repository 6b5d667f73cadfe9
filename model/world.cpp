// SPDX-License-Identifier: GPL-3.0-or-later
#include "world.h"

#include "parallel.h"

#include <cmath>

namespace surfel::model {

World::World() : World(Params()) {}

World::World(const Params& p) : m_params(p), m_integrator(makeIntegrator(p.integrator)) {
    m_field.setParams(p);
}

World::World(const World& o)
    : m_params(o.m_params), m_particles(o.m_particles), m_springs(o.m_springs),
      m_integrator(makeIntegrator(o.m_params.integrator)), m_steps(o.m_steps),
      m_rolledBack(o.m_rolledBack) {
    m_field.setParams(m_params);
}

World& World::operator=(const World& o) {
    if (this != &o) {
        World copy(o);
        m_params = copy.m_params;
        m_particles = std::move(copy.m_particles);
        m_springs = std::move(copy.m_springs);
        m_field.setParams(m_params);
        m_integrator = makeIntegrator(m_params.integrator);
        m_steps = copy.m_steps;
        m_rolledBack = copy.m_rolledBack;
    }
    return *this;
}

std::vector<std::string> World::setParams(const Params& p) {
    auto problems = p.problems();
    if (!problems.empty()) return problems;
    const bool newIntegrator = p.integrator != m_params.integrator;
    m_params = p;
    m_field.setParams(p);
    if (newIntegrator) m_integrator = makeIntegrator(p.integrator);
    touch();
    return {};
}

void World::touch() {
    m_field.invalidate();
    m_integrator->reset();
}

void World::externalForces(const ConfigView& c, ForceResult& out) const {
    const ParticleSet& s = m_particles;
    if (m_params.gravity.squaredNorm() > 0)
        for (int i = 0; i < s.size(); ++i) {
            out.f[i] += s.mass[i] * m_params.gravity;
            out.energy -= s.mass[i] * m_params.gravity.dot(c.p[i]);
        }
    for (const Spring& sp : m_springs) {
        const int i = s.indexOf(sp.id);
        if (i < 0) continue;
        const Vec3 d = c.p[i] - sp.anchor;
        out.f[i] -= sp.stiffness * d;
        out.energy += 0.5 * sp.stiffness * d.squaredNorm();
    }
}

void World::evaluate(const ConfigView& c, ForceResult& out) {
    m_field.evaluate(c, out);
    externalForces(c, out);
}

void World::forces(ForceResult& out) {
    evaluate({m_particles.p, m_particles.q, m_particles.flags}, out);
}

double World::potentialEnergy() {
    ForceResult r;
    forces(r);
    return r.energy;
}

double World::kineticEnergy() const {
    const ParticleSet& s = m_particles;
    return deterministicSum(s.size(), m_field.threadsFor(s.size()), [&](int i) {
        return 0.5 * (s.mass[i] * s.v[i].squaredNorm() + s.inertia[i] * s.omega[i].squaredNorm());
    });
}

/// True when every value of a proposed next state is finite.
static bool finite(const Motion& m, int threads) {
    const int n = int(m.p.size());
    int bad = 0;
#pragma omp parallel for reduction(+ : bad) schedule(static) num_threads(threads) if (threads > 1)
    for (int i = 0; i < n; ++i)
        bad += !(m.p[i].allFinite() && m.v[i].allFinite() && m.omega[i].allFinite() &&
                 m.q[i].coeffs().allFinite());
    return bad == 0;
}

// Rebuild the neighbour list at the start of a step (not mid-step, where the
// integrator holds per-index state) and move particles into the list's cell
// order, so neighbours are close in memory.
void World::reorderIfStale() {
    const auto& p = m_particles.p;
    if (!m_field.list().stale(p, 0.5 * m_params.skin * m_params.r0, m_field.threadsFor(int(p.size())))) return;
    const std::vector<int> order = m_field.rebuild(p);
    bool identity = true;
    for (std::size_t k = 0; k < order.size() && identity; ++k) identity = order[k] == int(k);
    if (identity) return;
    m_particles.permute(order);
    m_field.relabel(order);
    m_integrator->reset();
}

StepResult World::step() {
    StepResult res;
    reorderIfStale();
    ParticleSet& s = m_particles;
    const int threads = m_field.threadsFor(s.size());
    const StepSettings st{m_params.dt, m_params.dampingV, m_params.dampingW,
                          m_params.maxStep * m_params.r0, threads};
    auto source = [this](const ConfigView& c, ForceResult& out) { evaluate(c, out); };
    res.clamped = m_integrator->advance(s, m_next, source, st, m_start);
    res.potential = m_start.energy;

    // Divergence guard: the next state is only adopted when it is finite,
    // so a rejected step leaves the world exactly as it was.
    if (!finite(m_next, threads) || !std::isfinite(res.potential)) {
        m_integrator->reset();
        ++m_rolledBack;
        res.ok = false;
        res.error = "step " + std::to_string(m_steps + 1) +
                    " produced a non-finite state and was rolled back (reduce dt or check the "
                    "scene for overlapping particles)";
        m_last = res;
        return res;
    }
    s.p.swap(m_next.p);
    s.v.swap(m_next.v);
    s.omega.swap(m_next.omega);
    s.q.swap(m_next.q);
    double maxForce2 = 0;
#pragma omp parallel for reduction(max : maxForce2) schedule(static) num_threads(threads) if (threads > 1)
    for (int i = 0; i < s.size(); ++i)
        if (!(s.flags[i] & ParticleFlag::Fixed)) maxForce2 = std::max(maxForce2, m_start.f[i].squaredNorm());
    res.maxForce = std::sqrt(maxForce2);
    res.kinetic = kineticEnergy();
    ++m_steps;
    m_last = res;
    return res;
}

}  // namespace surfel::model
