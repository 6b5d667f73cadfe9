// SPDX-License-Identifier: GPL-3.0-or-later
#include "world.h"

#include "adaptive_spacing.h"
#include "creation.h"
#include "parallel.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_map>
#include <unordered_set>

namespace surfel::model {

World::World() : World(Params()) {}

World::World(const Params& p) : m_params(p), m_integrator(makeIntegrator(p.integrator)) {
    m_field.setParams(p);
}

World::World(const World& o)
    : m_params(o.m_params), m_particles(o.m_particles), m_springs(o.m_springs), m_tethers(o.m_tethers),
      m_tethersFadeFrom(o.m_tethersFadeFrom), m_tethersFadeUntil(o.m_tethersFadeUntil),
      m_solids(o.m_solids), m_localStretches(o.m_localStretches), m_nextSolidId(o.m_nextSolidId),
      m_timeline(o.m_timeline),
      m_clock(o.m_clock), m_playing(o.m_playing), m_created(o.m_created), m_deleted(o.m_deleted),
      m_cappedSteps(o.m_cappedSteps),
      m_integrator(makeIntegrator(o.m_params.integrator)), m_steps(o.m_steps),
      m_rolledBack(o.m_rolledBack), m_dtScale(o.m_dtScale) {
    m_field.setParams(m_params);
}

World& World::operator=(const World& o) {
    if (this != &o) {
        World copy(o);
        m_params = copy.m_params;
        m_particles = std::move(copy.m_particles);
        m_springs = std::move(copy.m_springs);
        m_tethers = std::move(copy.m_tethers);
        m_tethersFadeFrom = copy.m_tethersFadeFrom;
        m_tethersFadeUntil = copy.m_tethersFadeUntil;
        m_solids = std::move(copy.m_solids);
        m_localStretches = std::move(copy.m_localStretches);
        m_nextSolidId = copy.m_nextSolidId;
        m_timeline = std::move(copy.m_timeline);
        m_clock = copy.m_clock;
        m_playing = copy.m_playing;
        m_created = copy.m_created;
        m_deleted = copy.m_deleted;
        m_cappedSteps = copy.m_cappedSteps;
        m_field.setParams(m_params);
        m_integrator = makeIntegrator(m_params.integrator);
        m_steps = copy.m_steps;
        m_dtScale = copy.m_dtScale;
        m_rolledBack = copy.m_rolledBack;
    }
    return *this;
}

std::vector<std::string> World::setParams(const Params& p) {
    auto problems = p.problems();
    if (!problems.empty()) return problems;
    wakeAll();
    if (p.sleeping && !m_params.sleeping) {
        // sleeping starts now: what the particles did before is not an outside change
        ParticleSet& s = m_particles;
        s.restP = s.p;
        std::fill(s.calmSpeed.begin(), s.calmSpeed.end(), 0.0f);
    }
    const bool newIntegrator = p.integrator != m_params.integrator;
    m_params = p;
    m_field.setParams(p);
    if (newIntegrator) m_integrator = makeIntegrator(p.integrator);
    touch();
    return {};
}

bool World::remove(ParticleId pid) {
    const int i = m_particles.indexOf(pid);
    if (i < 0) return false;
    m_removedAt.push_back(m_particles.p[i]);
    touch();
    return m_particles.remove(pid);
}

void World::touch() {
    m_field.invalidate();
    m_integrator->reset();
}

void World::moved() { m_integrator->reset(); }

void World::externalForces(const ConfigView& c, ForceResult& out) const {
    const ParticleSet& s = m_particles;
    const SceneUnits u = m_params.units();
    if (m_params.gravity.squaredNorm() > 0) {
        const Vec3 g = m_params.gravity * u.acceleration();
        for (int i = 0; i < s.size(); ++i) {
            out.f[i] += s.mass[i] * g;
            out.energy -= s.mass[i] * g.dot(c.p[i]);
        }
    }
    const double springUnit = u.energy / (u.length * u.length);
    const double tethered = tetherStrength();
    for (const std::vector<Spring>* springs : {&m_springs, &m_tethers})
        for (const Spring& sp : *springs) {
            const int i = s.indexOf(sp.id);
            if (i < 0) continue;
            const Vec3 d = c.p[i] - sp.anchor;
            const double k = sp.stiffness * springUnit * (springs == &m_tethers ? tethered : 1.0);
            out.f[i] -= k * d;
            out.energy += 0.5 * k * d.squaredNorm();
        }
    // Attractors: a spring to the closest surface point, E = k s^2 / 2, and
    // the aligning torque of E = k_n (1 - |n . g|) (note 6.2). The torque
    // treats g as constant, which is exact on planes and close elsewhere.
    const double r0 = m_params.r0, perTime2 = 1 / (u.time * u.time);
    for (const Solid& so : m_solids) {
        if (!so.active || so.role != SolidRole::Attractor) continue;
        const double reach = so.reach * r0, k = so.stiffness * perTime2, kn = so.align * u.energy;
        for (int i = 0; i < s.size(); ++i) {
            if ((c.p[i] - so.position).norm() > so.extent() + reach) continue;
            Vec3 g;
            const double d = so.signedDistance(c.p[i], g);
            if (std::abs(d) > reach) continue;
            out.f[i] -= k * s.mass[i] * d * g;
            out.energy += 0.5 * k * s.mass[i] * d * d;
            if (s.flags[i] & ParticleFlag::Unoriented) continue;
            const Vec3 n = c.q[i] * Vec3::UnitZ();
            const double cosA = n.dot(g), sign = cosA < 0 ? -1 : 1;
            out.t[i] += kn * sign * n.cross(g);
            out.energy += kn * (1 - std::abs(cosA));
        }
    }
}

void World::evaluate(const ConfigView& c, ForceResult& out) {
    const bool melting = std::any_of(m_particles.heat.begin(), m_particles.heat.end(),
                                     [&](double h) { return h > m_params.meltFrom; });
    const bool scaled = m_params.adaptiveSpacing && m_particles.scale.size() == c.p.size();
    if (scaled) m_field.setListScale(maxSpacingScale(*this));
    m_field.evaluate({c.p, c.q, c.flags, melting ? &m_particles.heat : nullptr, scaled ? &m_particles.scale : nullptr},
                     out);
    externalForces(c, out);
}

void World::forces(ForceResult& out) {
    evaluate({m_particles.p, m_particles.q, m_particles.flags}, out);
}

double World::potentialEnergy() {
    ForceResult r;
    // every pair, sleepers' too: the energy of the state, not of the step's work
    std::vector<std::uint8_t> awake = m_particles.flags;
    for (auto& f : awake) f &= ~ParticleFlag::Asleep;
    evaluate({m_particles.p, m_particles.q, awake}, r);
    return r.energy;
}

double World::kineticEnergy() const {
    const ParticleSet& s = m_particles;
    const double inertiaUnit = m_params.units().inertia();
    return deterministicSum(s.size(), m_field.threadsFor(s.size()), [&](int i) {
        return 0.5 * (s.mass[i] * s.v[i].squaredNorm() + inertiaUnit * s.inertia[i] * s.omega[i].squaredNorm());
    });
}

namespace {

struct NextCheck {
    bool finite = true;     ///< every value of the proposed next state is
    double maxForce = 0;    ///< largest force on a particle free to move, at the step's start
};

/// Both in one pass (one parallel region, not two).
NextCheck check(const Motion& m, const ParticleSet& s, const ForceResult& start, int threads) {
    const int n = int(m.p.size());
    int bad = 0;
    double maxForce2 = 0;
#pragma omp parallel for reduction(+ : bad) reduction(max : maxForce2) schedule(static) num_threads(threads) if (threads > 1)
    for (int i = 0; i < n; ++i) {
        bad += !(m.p[i].allFinite() && m.v[i].allFinite() && m.omega[i].allFinite() && m.q[i].coeffs().allFinite());
        if (!(s.flags[i] & (ParticleFlag::Fixed | ParticleFlag::Frozen)))
            maxForce2 = std::max(maxForce2, start.f[i].squaredNorm());
    }
    return {bad == 0, std::sqrt(maxForce2)};
}

}  // namespace

// Rebuild the neighbour list at the start of a step (not mid-step, where the
// integrator holds per-index state) and move particles into the list's cell
// order, so neighbours are close in memory.
void World::reorderIfStale() {
    const auto& p = m_particles.p;
    m_field.setListScale(maxSpacingScale(*this));
    if (m_field.listStale(p)) m_field.rebuild(p);
    else if (m_field.orderApplied()) return;
    const std::vector<int> order = m_field.list().order();   // a copy: relabel renames it
    m_field.markOrderApplied();
    bool identity = true;
    for (std::size_t k = 0; k < order.size() && identity; ++k) identity = order[k] == int(k);
    if (identity) return;
    m_particles.permute(order);
    m_field.relabel(order);
    m_integrator->reset();
}

// --- solids, heat, timeline and creation ------------------------------------

void World::carrySprings(const std::vector<std::pair<ParticleId, Vec3>>& moved) {
    if (m_springs.empty() || moved.empty()) return;
    std::unordered_map<ParticleId, Vec3> by(moved.begin(), moved.end());
    for (Spring& sp : m_springs)
        if (const auto it = by.find(sp.id); it != by.end()) sp.anchor += it->second;
}

int World::releaseSprings(const std::vector<ParticleId>& ids) {
    const std::unordered_set<ParticleId> which(ids.begin(), ids.end());
    const std::size_t had = m_springs.size();
    std::erase_if(m_springs, [&](const Spring& sp) { return which.empty() || which.count(sp.id); });
    const int released = int(had - m_springs.size());
    if (released) wakeAll();   // a sleeper keeps the forces it fell asleep with
    return released;
}

void World::keepTethers() {
    std::unordered_map<ParticleId, std::size_t> had;
    for (std::size_t k = 0; k < m_springs.size(); ++k) had[m_springs[k].id] = k;
    const double strength = tetherStrength();
    for (Spring tie : m_tethers) {
        tie.stiffness *= strength;
        if (const auto it = had.find(tie.id); it != had.end())
            m_springs[it->second] = tie;
        else
            m_springs.push_back(tie);
    }
    clearTethers();
}

void World::fadeTethers(std::uint64_t steps) {
    m_tethersFadeFrom = m_steps;
    m_tethersFadeUntil = m_steps + std::max<std::uint64_t>(steps, 1);
}

double World::tetherStrength() const {
    if (m_tethersFadeUntil == m_tethersFadeFrom) return 1;
    if (m_steps >= m_tethersFadeUntil) return 0;
    return double(m_tethersFadeUntil - m_steps) / double(m_tethersFadeUntil - m_tethersFadeFrom);
}

void World::setLocalStretch(const LocalStretch& r) {
    std::erase_if(m_localStretches, [&](const LocalStretch& o) { return o.around == r.around; });
    m_localStretches.push_back(r);
}

namespace {

/// Whether a point lies within a local stretch's reach of the segment from
/// its start to where its particle is now (at b).
bool inRegion(const LocalStretch& r, const Vec3& b, const Vec3& at) {
    const Vec3 ab = b - r.from;
    const double t = ab.squaredNorm() > 0 ? std::clamp((at - r.from).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
    return (at - r.from - t * ab).squaredNorm() <= r.reach * r.reach;
}

}  // namespace

bool World::regionAtRest(const LocalStretch& r) const {
    const Vec3 b = m_particles.p[m_particles.indexOf(r.around)];
    const double rest = r.restSpeed * m_params.units().speed();
    for (int i = 0; i < m_particles.size(); ++i)
        if (m_particles.v[i].squaredNorm() > rest * rest && inRegion(r, b, m_particles.p[i])) return false;
    return true;
}

void World::applyLocalStretches(double minHeat, const std::function<void(std::size_t)>& spend, std::size_t& budget) {
    std::erase_if(m_localStretches, [&](const LocalStretch& r) {
        if (m_particles.indexOf(r.around) < 0) return true;
        if (m_steps < r.until) return false;
        if (m_steps >= r.latest) return true;
        return m_steps % 16 == 0 && regionAtRest(r);   // looked at every 16 steps
    });
    for (const LocalStretch& r : m_localStretches) {
        if (r.every <= 0 || m_steps % std::uint64_t(r.every) != 0) continue;
        const Vec3 b = m_particles.p[m_particles.indexOf(r.around)];
        auto near = [&](Vec3& at, Vec3&) { return inRegion(r, b, at); };
        const Ball around{0.5 * (r.from + b), 0.5 * (b - r.from).norm() + r.reach};   // holds the capsule
        spend(stretch(*this, r.rule, minHeat, near, budget, &around).size());
    }
}

std::uint32_t World::addSolid(Solid so) {
    if (so.id == 0 || solid(so.id)) so.id = m_nextSolidId;
    m_nextSolidId = std::max(m_nextSolidId, so.id + 1);
    if (so.name.empty()) so.name = std::string(toString(so.shape)) + " " + std::to_string(so.id);
    m_solids.push_back(std::move(so));
    touch();
    return m_solids.back().id;
}

bool World::removeSolid(std::uint32_t id) {
    const auto it = std::find_if(m_solids.begin(), m_solids.end(), [&](const Solid& s) { return s.id == id; });
    if (it == m_solids.end()) return false;
    m_solids.erase(it);
    touch();
    return true;
}

void World::setSolids(std::vector<Solid> solids) {
    m_solids = std::move(solids);
    for (const Solid& so : m_solids) m_nextSolidId = std::max(m_nextSolidId, so.id + 1);
    touch();
}

Solid* World::solid(std::uint32_t id) {
    for (Solid& s : m_solids)
        if (s.id == id) return &s;
    return nullptr;
}

const Solid* World::solid(std::uint32_t id) const {
    return const_cast<World*>(this)->solid(id);
}

void World::placeSolid(std::uint32_t id, const Vec3& position, const Quat& frame) {
    Solid* so = solid(id);
    if (!so) return;
    ParticleSet& s = m_particles;
    if (so->role == SolidRole::Mover && so->active) {
        if (so->held.empty())
            for (int i = 0; i < s.size(); ++i)
                if (!(s.flags[i] & ParticleFlag::Fixed) && so->signedDistance(s.p[i]) < 0) so->held.push_back(s.id[i]);
        // the rigid motion from the old pose to the new one
        const Quat turn = (frame * so->frame.conjugate()).normalized();
        for (ParticleId pid : so->held) {
            const int i = s.indexOf(pid);
            if (i < 0 || s.flags[i] & ParticleFlag::Fixed) continue;
            s.p[i] = position + turn * (s.p[i] - so->position);
            s.q[i] = (turn * s.q[i]).normalized();
            s.v[i].setZero();
            s.omega[i].setZero();
        }
        if (!so->held.empty()) touch();   // particles jumped: lists and integrator state are stale
    }
    // a solid alone is not in the neighbour list: moving it invalidates nothing
    so->lastMove = position - so->position;
    so->lastTurn = (frame * so->frame.conjugate()).normalized();
    so->position = position;
    so->frame = frame.normalized();
}

void World::releaseSolid(std::uint32_t id) {
    if (Solid* so = solid(id)) so->held.clear();
}

int World::apply(const TimelineAction& a) {
    ParticleSet& s = m_particles;
    if (a.kind == ActionKind::Activate || a.kind == ActionKind::Deactivate) {
        if (Solid* so = solid(a.solid)) {
            so->active = a.kind == ActionKind::Activate;
            so->held.clear();
        }
        touch();
        return 0;
    }
    const std::vector<int> hit = particlesInside(s, a.region, 0);
    if (m_params.sleeping)   // wake what it touches and their neighbours
        for (int i : particlesInside(s, a.region, m_params.listRadius())) wake(i);
    switch (a.kind) {
    case ActionKind::Heat:
        for (int i : hit) s.heat[i] = std::max(s.heat[i], a.amount);
        break;
    case ActionKind::Crease:
    case ActionKind::Uncrease:
        for (int i : hit)
            s.flags[i] = a.kind == ActionKind::Crease ? s.flags[i] | ParticleFlag::Unoriented
                                                      : s.flags[i] & ~ParticleFlag::Unoriented;
        break;
    case ActionKind::Pin:
    case ActionKind::Unpin:
        for (int i : hit)
            s.flags[i] = a.kind == ActionKind::Pin ? s.flags[i] | ParticleFlag::Fixed : s.flags[i] & ~ParticleFlag::Fixed;
        break;
    case ActionKind::Erase: {
        std::vector<ParticleId> doomed;
        for (int i : hit) doomed.push_back(s.id[i]);
        for (ParticleId id : doomed) s.remove(id);
        m_deleted += doomed.size();
        break;
    }
    default: break;
    }
    touch();
    return int(hit.size());
}

void World::advanceTimeline() {
    if (!m_playing || m_timeline.empty()) return;
    if (timelineDone()) {
        m_playing = false;
        return;
    }
    for (Solid& so : m_solids) {
        Vec3 at;
        Quat frame;
        if (m_timeline.poseAt(so.id, m_clock, at, frame) && (at != so.position || !frame.isApprox(so.frame, 0)))
            placeSolid(so.id, at, frame);
    }
    for (const TimelineAction& a : m_timeline.actions)
        if (a.step == m_clock) apply(a);
    ++m_clock;
    if (timelineDone()) m_playing = false;   // this step was the timeline's last
}

// Frozen is recomputed every step: cold particles under heat gating and
// particles inside an active mover do not integrate.
void World::markFrozen() {
    ParticleSet& s = m_particles;
    for (auto& f : s.flags) {
        f &= ~ParticleFlag::Frozen;
        if (f & ParticleFlag::Asleep) f |= ParticleFlag::Frozen;
    }
    if (m_params.heatGating)
        for (int i = 0; i < s.size(); ++i)
            if (s.heat[i] < m_params.coldBelow) s.flags[i] |= ParticleFlag::Frozen;
    for (const Solid& so : m_solids)
        if (so.active && so.role == SolidRole::Mover)
            for (ParticleId pid : so.held)
                if (const int i = s.indexOf(pid); i >= 0) s.flags[i] |= ParticleFlag::Frozen;
}

// Shapers are hard constraints: a particle that ends a step closer than the
// margin is projected back onto the offset surface and loses its inward
// velocity (note 6.2). Erasers delete what lies inside; heaters heat.
void World::applySolids(StepResult& res) {
    ParticleSet& s = m_particles;
    const double r0 = m_params.r0;
    std::vector<ParticleId> doomed = trappedBetweenShapers();
    for (const Solid& so : m_solids) {
        if (!so.active) continue;
        if (so.heat > 0)
            for (int i : particlesInside(s, so, so.heatReach * r0)) s.heat[i] = std::max(s.heat[i], so.heat);
        if (so.role == SolidRole::Shaper) {
            const double margin = so.margin * r0;
            for (int i : particlesInside(s, so, margin)) {
                if (s.flags[i] & ParticleFlag::Fixed) continue;
                // friction: what it touches moves with it (a share of its last move)
                if (so.friction > 0) s.p[i] += so.friction * (so.carried(s.p[i]) - s.p[i]);
                Vec3 g;
                const double d = so.signedDistance(s.p[i], g);
                s.p[i] -= (d - margin) * g;
                const double vn = s.v[i].dot(g);
                if (vn < 0) s.v[i] -= vn * g;
            }
        } else if (so.role == SolidRole::Eraser) {
            for (int i : particlesInside(s, so, 0)) doomed.push_back(s.id[i]);
        }
    }
    // pushed out of one shaper deep into another, a particle has nowhere to go
    for (const Solid& so : m_solids) {
        if (!so.active || so.role != SolidRole::Shaper || !so.traps) continue;
        for (int i : particlesInside(s, so, 0.5 * so.margin * r0))
            if (!(s.flags[i] & ParticleFlag::Fixed)) doomed.push_back(s.id[i]);
    }
    std::sort(doomed.begin(), doomed.end());
    doomed.erase(std::unique(doomed.begin(), doomed.end()), doomed.end());
    for (ParticleId id : doomed) s.remove(id);
    if (!doomed.empty()) touch();
    res.deleted += int(doomed.size());
}

// Trapped between two tools closing on it (paper Figure 12): a particle
// inside the margins of two trapping shapers that push it opposite ways (more
// than 120 degrees apart) has no place near it that keeps clear of both, so
// it is deleted before either pushes it into the other. Two shapers side by
// side (a seam, a concave corner) push it the same way or across: it stays.
std::vector<ParticleId> World::trappedBetweenShapers() const {
    const ParticleSet& s = m_particles;
    std::vector<ParticleId> trapped;
    auto trapping = [](const Solid& so) { return so.active && so.role == SolidRole::Shaper && so.traps; };
    if (std::count_if(m_solids.begin(), m_solids.end(), trapping) < 2) return trapped;
    std::vector<Vec3> firstPush(std::size_t(s.size()), Vec3::Zero());   // zero: in no margin yet
    for (const Solid& so : m_solids) {
        if (!trapping(so)) continue;
        for (int i : particlesInside(s, so, so.margin * m_params.r0)) {
            Vec3 g;
            so.signedDistance(s.p[i], g);
            Vec3& first = firstPush[std::size_t(i)];
            if (first.isZero()) first = g;
            else if (first.dot(g) < -0.5 && !(s.flags[i] & ParticleFlag::Fixed)) trapped.push_back(s.id[i]);
        }
    }
    return trapped;
}

void World::applyHeat() {
    if (m_params.heatDecay <= 0) return;
    const double keep = std::exp(-effectiveDt() / m_params.heatDecay);
    for (double& h : m_particles.heat) h *= keep;
}

// The rules together make at most as many particles in one step as the
// world holds (64 for a tiny one), and never take it past kMaxParticles:
// whatever parameters a file holds, a step's allocation is bounded and the
// growth at most doubles the world per step. A capped step says so.
void World::applyCreation(StepResult& res) {
    const Params& p = m_params;
    const double minHeat = p.heatGating ? p.coldBelow : -1;
    auto due = [&](int every) { return every > 0 && m_steps % std::uint64_t(every) == 0; };
    const std::size_t n = std::size_t(m_particles.size());
    std::size_t budget = n >= kMaxParticles ? 0 : std::min(std::max<std::size_t>(n, 64), kMaxParticles - n);
    auto spend = [&](std::size_t made) {
        res.created += int(made);
        res.creationCapped = res.creationCapped || made >= budget;
        budget -= std::min(made, budget);
    };
    if (due(p.stretchEvery)) spend(stretch(*this, p.stretchRule, minHeat, {}, budget).size());
    if (!m_localStretches.empty()) applyLocalStretches(minHeat, spend, budget);   // the step is hot: no std::function when none
    if (m_tethersFadeUntil != m_tethersFadeFrom && m_steps >= m_tethersFadeUntil) clearTethers();   // faded out
    if (due(p.growEvery)) spend(grow(*this, p.growRule, minHeat, {}, budget).size());
    if (due(p.crowdEvery)) res.deleted += removeCrowded(*this, p.crowdFraction);
    if (p.adaptiveSpacing && due(p.spacingRule.every)) {
        const SpacingUpdate u = adaptSpacing(*this, budget);
        spend(std::size_t(u.created));
        res.deleted += u.removed;
    }
    if (res.creationCapped) ++m_cappedSteps;
}

StepResult World::step() {
    const auto started = std::chrono::steady_clock::now();
    StepResult res = advance();
    m_field.stepTook(m_particles.size(), std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
    return res;
}

StepResult World::advance() {
    StepResult res;
    advanceTimeline();
    reorderIfStale();
    m_field.listCheckedFor(m_particles.p);   // fresh for these positions: the step's first evaluation need not check again
    noticeOutsideChanges(res);
    if (res.woke > 0) m_integrator->reset();   // cached forces left out the sleeper pairs of the woken
    markFrozen();
    ParticleSet& s = m_particles;
    const int threads = m_field.threadsFor(s.size());
    const SceneUnits u = m_params.units();
    const StepSettings st{timeStep(), m_params.dampingV * u.mass / u.time, m_params.dampingW * u.inertia() / u.time,
                          m_params.maxStep * u.length, threads, u.inertia(), u.length};
    auto source = [this](const ConfigView& c, ForceResult& out) { evaluate(c, out); };
    res.clamped = m_integrator->advance(s, m_next, source, st, m_start);
    m_field.forgetListCheck();   // edits after the step may move particles in place
    res.potential = m_start.energy;

    // Divergence guard: the next state is only adopted when it is finite,
    // so a rejected step leaves the world exactly as it was.
    const NextCheck next = check(m_next, s, m_start, threads);
    if (!next.finite || !std::isfinite(res.potential)) {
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
    res.maxForce = next.maxForce;
    ++m_steps;
    const int wokeBefore = res.woke;
    if (m_params.sleeping) {
        wakeNearSolids(res);
        wakeByMotion(res);
    }
    applySolids(res);
    // a placement's motion is spent by the step after it (friction, waking),
    // whether the timeline or a drag in the editor placed the solid
    for (Solid& so : m_solids) {
        so.lastMove.setZero();
        so.lastTurn = Quat::Identity();
    }
    applyHeat();
    updateSleep(res);
    if (res.woke > wokeBefore || res.fellAsleep > 0) m_integrator->reset();
    applyCreation(res);
    m_created += res.created;
    m_deleted += res.deleted;
    res.kinetic = kineticEnergy();
    m_last = res;
    return res;
}

}  // namespace surfel::model
