// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Pinning particles for the length of a stroke: a dragged particle must not
/// be moved by the simulation between pointer events, and must get its own
/// pin state back when the stroke ends (a particle pinned before stays pinned).

#include "model/solver_host.h"

#include <memory>
#include <set>

namespace surfel::tools {

class Hold {
public:
    /// An edit that pins `ids`, remembering which were pinned already.
    template <class Ids>
    model::Edit pin(const Ids& ids) const {
        return [ids, was = m_wasPinned](model::World& w) {
            was->clear();
            for (model::ParticleId id : ids) {
                const int k = w.particles().indexOf(id);
                if (k < 0) continue;
                if (w.particles().flags[k] & model::ParticleFlag::Fixed) was->insert(id);
                w.particles().flags[k] |= model::ParticleFlag::Fixed;
            }
        };
    }
    /// An edit that unpins `ids`, except those that were pinned before.
    template <class Ids>
    model::Edit release(const Ids& ids) const {
        return [ids, was = m_wasPinned](model::World& w) {
            for (model::ParticleId id : ids) {
                const int k = w.particles().indexOf(id);
                if (k >= 0 && !was->count(id)) w.particles().flags[k] &= ~model::ParticleFlag::Fixed;
            }
        };
    }

private:
    // touched only by the edits, which run in order on the solver thread
    std::shared_ptr<std::set<model::ParticleId>> m_wasPinned = std::make_shared<std::set<model::ParticleId>>();
};

}  // namespace surfel::tools
