// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Pinning particles for the length of a stroke: a dragged particle must not
/// be moved by the simulation between pointer events, and must get its own
/// flags back when the stroke ends (a particle pinned before stays pinned).

#include "model/solver_host.h"

#include <memory>
#include <map>

namespace surfel::tools {

class Hold {
public:
    /// A hold that sets `flags` (Fixed by default; the Weld tool's carried
    /// piece is also ParticleFlag::Carried).
    explicit Hold(std::uint8_t flags = model::ParticleFlag::Fixed) : m_flags(flags) {}

    /// An edit that sets the hold's flags on `ids`, remembering which each had already.
    template <class Ids>
    model::Edit pin(const Ids& ids) const {
        return [ids, flags = m_flags, had = m_had](model::World& w) {
            had->clear();
            for (model::ParticleId id : ids) {
                const int k = w.particles().indexOf(id);
                if (k < 0) continue;
                (*had)[id] = w.particles().flags[k] & flags;
                w.particles().flags[k] |= flags;
            }
            w.touch();
        };
    }
    /// An edit that clears the hold's flags on `ids`, except those each had before.
    template <class Ids>
    model::Edit release(const Ids& ids) const {
        return [ids, flags = m_flags, had = m_had](model::World& w) {
            for (model::ParticleId id : ids) {
                const int k = w.particles().indexOf(id);
                if (k < 0) continue;
                const auto it = had->find(id);
                const std::uint8_t keep = it == had->end() ? 0 : it->second;
                w.particles().flags[k] &= std::uint8_t(~(flags & ~keep));
            }
            w.touch();
        };
    }

private:
    std::uint8_t m_flags;
    // touched only by the edits, which run in order on the solver thread
    std::shared_ptr<std::map<model::ParticleId, std::uint8_t>> m_had =
        std::make_shared<std::map<model::ParticleId, std::uint8_t>>();
};

}  // namespace surfel::tools
