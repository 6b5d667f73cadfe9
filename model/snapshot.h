// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// An immutable copy of what readers (views, exporters, the CLI) need of a
/// world, published by the solver thread after steps and edits.

#include "params.h"
#include "particles.h"
#include "solids.h"

#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

namespace surfel::model {

class World;

/// What the solver thread knows beyond the world: its stepping state.
struct SolverStatus {
    double stepLimit = std::numeric_limits<double>::infinity();   ///< estimated stable dt (infinite: none known, or implicit)
    int rollbacks = 0;
    bool limitKnown = false;
    bool implicit = false;   ///< the integrator has no linear limit
};

struct Snapshot {
    std::uint64_t step = 0;       ///< steps taken by the world
    std::uint64_t revision = 0;   ///< increases with every publication
    std::vector<ParticleId> id;
    std::vector<Vec3> p;
    std::vector<Quat> q;
    std::vector<std::uint8_t> flags;
    std::vector<float> heat;
    std::vector<double> scale;          ///< spacing factors; empty without adaptive spacing
    std::vector<Solid> solids;          ///< the world's solids (meshes shared, not copied)
    std::uint64_t timelineClock = 0, timelineEnd = 0;
    bool playing = false;
    double potential = 0, kinetic = 0, maxForce = 0;
    /// The world's parameters (the World dock reads them here rather than
    /// copying the world).
    Params params;
    double dt = 0;          ///< the step in use (the scene's, scaled by the guard)
    int asleep = 0;
    SolverStatus solver;

    int size() const { return int(id.size()); }
    static std::shared_ptr<const Snapshot> of(const World& w, std::uint64_t revision, const SolverStatus& solver = {});
};

using SnapshotPtr = std::shared_ptr<const Snapshot>;

}  // namespace surfel::model
