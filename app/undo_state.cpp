// SPDX-License-Identifier: GPL-3.0-or-later
#include "undo_state.h"

#include <unordered_map>

namespace surfel::app {

using namespace surfel::model;

ParticleRecord ParticleRecord::of(const ParticleSet& s, int i) {
    ParticleRecord r;
    r.id = s.id[i];
    r.p = s.p[i];
    r.v = s.v[i];
    r.omega = s.omega[i];
    r.restP = s.restP[i];
    r.q = s.q[i];
    r.mass = s.mass[i];
    r.inertia = s.inertia[i];
    r.heat = s.heat[i];
    r.scale = s.scale[i];
    r.calmSpeed = s.calmSpeed[i];
    r.calm = s.calm[i];
    r.flags = s.flags[i];
    r.restFlags = s.restFlags[i];
    return r;
}

bool ParticleRecord::appendTo(ParticleSet& s) const {
    ParticleInit init;
    init.p = p;
    init.v = v;
    init.omega = omega;
    init.mass = mass;
    init.inertia = inertia;
    init.heat = heat;
    init.scale = scale;
    if (!s.add(init, id)) return false;
    // add() starts a particle awake and fresh; these put back what it was
    const int i = s.size() - 1;
    s.q[i] = q;   // bit-exact, not renormalised
    s.flags[i] = flags;
    s.restFlags[i] = restFlags;
    s.restP[i] = restP;
    s.calm[i] = calm;
    s.calmSpeed[i] = calmSpeed;
    return true;
}

bool ParticleRecord::sameAs(const ParticleSet& s, int i) const {
    return id == s.id[i] && p == s.p[i] && v == s.v[i] && omega == s.omega[i] && restP == s.restP[i] &&
           q.coeffs() == s.q[i].coeffs() && mass == s.mass[i] && inertia == s.inertia[i] && heat == s.heat[i] &&
           scale == s.scale[i] && calmSpeed == s.calmSpeed[i] && calm == s.calm[i] && flags == s.flags[i] &&
           restFlags == s.restFlags[i];
}

namespace {

std::size_t sideBytes(const std::vector<Solid>& solids, const std::vector<Spring>& springs) {
    return springs.size() * sizeof(Spring) + solids.size() * sizeof(Solid) + sizeof(WorldRecord);
}

/// A record whose deltas back to a whole one add up to more than a whole
/// copy is kept whole: restoring any record then costs at most about two
/// copies' work.
constexpr int kMaxChain = 64;

}  // namespace

void WorldRecord::capture(const World& w, RecordCache& cache) {
    const ParticleSet& now = w.particles();
    m_springs = w.springs();
    m_solids = w.solids();
    if (m_withParams) m_params = w.params();
    m_nextId = now.nextId();
    const std::size_t whole = std::size_t(now.size()) * sizeof(ParticleRecord);
    m_wholeBytes = whole + sideBytes(m_solids, m_springs);
    if (m_base) {
        auto cached = cache.of.lock();
        const ParticleSet was = cached == m_base ? std::move(cache.particles) : m_base->particles();
        m_reordered = was.id != now.id;
        if (m_reordered) m_order = now.id;
        for (int i = 0; i < now.size(); ++i) {
            const ParticleRecord r = ParticleRecord::of(now, i);
            const int j = was.indexOf(r.id);
            if (j < 0 || !r.sameAs(was, j)) m_changed.push_back(r);
        }
        const std::size_t own = m_changed.size() * sizeof(ParticleRecord) + m_order.size() * sizeof(ParticleId);
        int depth = 0;
        for (const WorldRecord* r = m_base.get(); r && r->m_base; r = r->m_base.get()) ++depth;
        if (own + m_base->chainBytes() > whole || depth >= kMaxChain) {
            m_changed.clear();
            m_order.clear();
            m_reordered = false;
            m_base.reset();
        }
    }
    if (!m_base) m_whole = now;
    m_bytes = (m_base ? m_changed.size() * sizeof(ParticleRecord) + m_order.size() * sizeof(ParticleId) : whole) +
              sideBytes(m_solids, m_springs);
    cache.of = weak_from_this();
    cache.particles = now;
}

ParticleSet WorldRecord::particles() const {
    if (!m_base) return m_whole;
    const ParticleSet was = m_base->particles();
    std::unordered_map<ParticleId, const ParticleRecord*> byId;
    byId.reserve(m_changed.size());
    for (const ParticleRecord& r : m_changed) byId.emplace(r.id, &r);
    ParticleSet out;
    for (ParticleId id : m_reordered ? m_order : was.id) {
        auto it = byId.find(id);
        const ParticleRecord r = it != byId.end() ? *it->second : ParticleRecord::of(was, was.indexOf(id));
        r.appendTo(out);
    }
    out.setNextId(m_nextId);
    return out;
}

std::size_t WorldRecord::chainBytes() const {
    std::size_t sum = 0;
    for (const WorldRecord* r = this; r && r->m_base; r = r->m_base.get())
        sum += r->m_changed.size() * sizeof(ParticleRecord) + r->m_order.size() * sizeof(ParticleId);
    return sum;
}

void WorldRecord::restore(World& w, RecordCache& cache) const {
    w.clearLocalStretches();   // a tool's rule left running belongs to the world it left
    w.clearTethers();          // and so do the springs it held particles by
    if (m_withParams) w.setParams(m_params);
    w.particles() = particles();
    w.springs() = m_springs;
    w.setSolids(m_solids);
    w.touch();
    cache.of = weak_from_this();
    cache.particles = w.particles();
}

void WorldRecord::flatten() {
    if (!m_base) return;
    m_whole = particles();
    m_changed.clear();
    m_order.clear();
    m_reordered = false;
    m_base.reset();
    m_bytes = m_wholeBytes.load();
}

}  // namespace surfel::app
