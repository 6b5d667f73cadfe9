// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// What an undo step keeps of the world. The world before a stroke is kept
/// whole (undo puts it back exactly, ids, order and sleeping included). The
/// world after it is kept as what differs from before: the particles whose
/// state changed or that are new, the order of ids when it changed, and the
/// springs, solids and parameters. A stroke on a settled scene that sleeps
/// (the default scene does) then costs the particles it touched, not a
/// second copy of the world.

#include "model/world.h"

#include <atomic>
#include <cstddef>
#include <vector>

namespace surfel::app {

/// One particle as the set holds it, the sleeping bookkeeping included, so a
/// restored world steps exactly as the original did.
struct ParticleRecord {
    model::ParticleId id = 0;
    model::Vec3 p, v, omega, restP;
    model::Quat q;
    double mass = 1, inertia = 0.1, heat = 0, scale = 1;
    float calmSpeed = -1;
    std::uint16_t calm = 0;
    std::uint8_t flags = 0, restFlags = 0;

    static ParticleRecord of(const model::ParticleSet& s, int i);
    /// Appends it to `s` with its own id; false when that id is taken.
    bool appendTo(model::ParticleSet& s) const;
    /// Bit for bit (a particle the solver moved by 1e-17 has changed).
    bool sameAs(const model::ParticleSet& s, int i) const;
};

/// The world before a stroke, whole.
struct WorldBefore {
    model::ParticleSet particles;
    std::vector<model::Spring> springs;
    std::vector<model::Solid> solids;   // meshes shared, not copied
    bool withParams = false;            // strokes that change the spacing (a fit) restore it
    model::Params params;
    /// Set by the solver thread after capture, read by the interface thread.
    std::atomic<std::size_t> bytes{0};

    void capture(const model::World& w);
    void restore(model::World& w) const;
};

/// The world after a stroke, as what differs from the world before it.
struct WorldAfter {
    std::vector<ParticleRecord> changed;   ///< changed or new particles, by id
    std::vector<model::ParticleId> order;  ///< the ids in order; empty when the same as before
    model::ParticleId nextId = 1;
    std::vector<model::Spring> springs;
    std::vector<model::Solid> solids;
    bool withParams = false;
    model::Params params;
    std::atomic<std::size_t> bytes{0};

    /// Records `w` against `before`, which must be captured already.
    void capture(const WorldBefore& before, const model::World& w);
    /// Puts `w` into the state captured, exactly.
    void restore(const WorldBefore& before, model::World& w) const;
};

}  // namespace surfel::app
