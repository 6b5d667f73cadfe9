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

std::size_t solidBytes(const std::vector<Solid>& solids, const std::vector<Spring>& springs) {
    return springs.size() * sizeof(Spring) + solids.size() * sizeof(Solid);
}

}  // namespace

void WorldBefore::capture(const World& w) {
    particles = w.particles();
    springs = w.springs();
    solids = w.solids();
    if (withParams) params = w.params();
    bytes = std::size_t(particles.size()) * sizeof(ParticleRecord) + solidBytes(solids, springs) + sizeof(*this);
}

void WorldBefore::restore(World& w) const {
    if (withParams) w.setParams(params);
    w.particles() = particles;
    w.springs() = springs;
    w.setSolids(solids);
    w.touch();
}

void WorldAfter::capture(const WorldBefore& before, const World& w) {
    const ParticleSet& now = w.particles();
    const ParticleSet& was = before.particles;
    if (now.id != was.id) order = now.id;
    for (int i = 0; i < now.size(); ++i) {
        const ParticleRecord r = ParticleRecord::of(now, i);
        const int j = was.indexOf(r.id);
        if (j < 0 || !r.sameAs(was, j)) changed.push_back(r);
    }
    nextId = now.nextId();
    springs = w.springs();
    solids = w.solids();
    if (withParams) params = w.params();
    bytes = changed.size() * sizeof(ParticleRecord) + order.size() * sizeof(ParticleId) +
            solidBytes(solids, springs) + sizeof(*this);
}

void WorldAfter::restore(const WorldBefore& before, World& w) const {
    const ParticleSet& was = before.particles;
    std::unordered_map<ParticleId, const ParticleRecord*> byId;
    byId.reserve(changed.size());
    for (const ParticleRecord& r : changed) byId.emplace(r.id, &r);
    ParticleSet out;
    for (ParticleId id : order.empty() ? was.id : order) {
        auto it = byId.find(id);
        const ParticleRecord r = it != byId.end() ? *it->second : ParticleRecord::of(was, was.indexOf(id));
        r.appendTo(out);
    }
    out.setNextId(nextId);
    if (withParams) w.setParams(params);
    w.particles() = std::move(out);
    w.springs() = springs;
    w.setSolids(solids);
    w.touch();
}

}  // namespace surfel::app
