// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// What an undo step keeps of the world. A record holds the world either
/// whole or as what differs from an older record (its base): the particles
/// whose state changed or that are new, the order of ids when it changed,
/// and the springs, solids and parameters. The world after a stroke is kept
/// against the world before it, and the world before a stroke against the
/// world after the stroke below it in the history, so a stroke on a settled
/// scene that sleeps (the default scene does) costs the particles it touched,
/// not a copy of the world. Undo and redo put a record back exactly: ids,
/// their order and the sleeping bookkeeping included.
///
/// Threads: a record is made on the interface thread and filled, read and
/// flattened only on the solver thread (in posted edits); the interface
/// thread reads its byte counts, which are atomic.

#include "model/world.h"

#include <atomic>
#include <cstddef>
#include <memory>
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

class WorldRecord;
using WorldRecordPtr = std::shared_ptr<WorldRecord>;

/// The particles of the record the solver thread captured or restored last
/// (a capture against it then compares instead of rebuilding it). Solver
/// thread only.
struct RecordCache {
    std::weak_ptr<const WorldRecord> of;
    model::ParticleSet particles;
};

class WorldRecord : public std::enable_shared_from_this<WorldRecord> {
public:
    /// `base`: the record to keep this one against (null: whole).
    /// `withParams`: the parameters are kept and restored too.
    WorldRecord(WorldRecordPtr base, bool withParams) : m_base(std::move(base)), m_withParams(withParams) {}

    /// Records `w` (solver thread).
    void capture(const model::World& w, RecordCache& cache);
    /// Puts the world recorded back into `w`, exactly (solver thread).
    void restore(model::World& w, RecordCache& cache) const;
    /// Keeps the whole world from now on and lets go of the base, so that the
    /// base can be freed (solver thread).
    void flatten();

    /// Bytes this record holds itself (its base not counted); 0 until captured.
    std::size_t bytes() const { return m_bytes.load(); }
    /// Bytes it would hold whole.
    std::size_t wholeBytes() const { return m_wholeBytes.load(); }

private:
    model::ParticleSet particles() const;
    std::size_t chainBytes() const;

    WorldRecordPtr m_base;
    bool m_withParams;
    model::ParticleSet m_whole;                   ///< without a base
    std::vector<ParticleRecord> m_changed;        ///< with a base: changed or new particles
    std::vector<model::ParticleId> m_order;       ///< with a base: the ids in order, when not the base's
    bool m_reordered = false;                     ///< m_order holds the order (it may be empty)
    model::ParticleId m_nextId = 1;
    std::vector<model::Spring> m_springs;
    std::vector<model::Solid> m_solids;           ///< meshes shared, not copied
    model::Params m_params;
    std::atomic<std::size_t> m_bytes{0}, m_wholeBytes{0};
};

}  // namespace surfel::app
