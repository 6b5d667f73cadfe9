// SPDX-License-Identifier: GPL-3.0-or-later
#include "snapshot.h"

#include "world.h"

namespace surfel::model {

std::shared_ptr<const Snapshot> Snapshot::of(const World& w, std::uint64_t revision, const SolverStatus& solver) {
    auto s = std::make_shared<Snapshot>();
    const ParticleSet& ps = w.particles();
    s->step = w.stepCount();
    s->revision = revision;
    s->id = ps.id;
    s->p = ps.p;
    s->q = ps.q;
    s->flags = ps.flags;
    s->heat.assign(ps.heat.begin(), ps.heat.end());
    if (w.params().adaptiveSpacing) s->scale = ps.scale;
    s->solids = w.solids();
    s->timelineClock = w.timelineClock();
    s->timelineEnd = w.timeline().end();
    s->playing = w.playing();
    s->kinetic = w.kineticEnergy();
    s->potential = w.lastStep().potential;
    s->maxForce = w.lastStep().maxForce;
    s->params = w.params();
    s->dt = w.effectiveDt();
    for (std::uint8_t f : ps.flags) s->asleep += (f & ParticleFlag::Asleep) != 0;
    s->solver = solver;
    return s;
}

}  // namespace surfel::model
