// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Particle storage: structure of arrays with stable ids.
///
/// Indices change (removal swaps the last particle in, the solver reorders
/// particles spatially for cache locality); ids never do, so undo, selection
/// and export refer to particles by id.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace surfel::model {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;
using ParticleId = std::uint64_t;

/// Per-particle flag bits.
enum ParticleFlag : std::uint8_t {
    Fixed = 1,        ///< pinned: position and frame do not move
    Unoriented = 2,   ///< crease particle: no frame; spacing forces, and its oriented neighbours' co-planarity
    Asleep = 4,       ///< settled: may be skipped until woken
    Frozen = 8,       ///< held this step (cold under heat gating, or carried by a mover); set by World
    /// carried by a tool (the Weld tool's piece until it is let go): no
    /// forces with particles that are not, so it passes over a surface
    /// without ploughing it. Never written to a scene file.
    Carried = 16,
};

/// Everything needed to create one particle.
struct ParticleInit {
    Vec3 p = Vec3::Zero();
    Quat q = Quat::Identity();     ///< local -> world; normal = third column
    Vec3 v = Vec3::Zero();
    Vec3 omega = Vec3::Zero();     ///< angular velocity, world frame
    double mass = 1, inertia = 0.1;
    std::uint8_t flags = 0;
    double heat = 0;
    double scale = 1;              ///< spacing factor: this particle's r0 is scale * Params::r0 (adaptive spacing)
};

class ParticleSet {
public:
    std::vector<ParticleId> id;
    std::vector<Vec3> p, v, omega;
    std::vector<Quat> q;
    std::vector<double> mass, inertia, heat;
    /// Spacing factor per particle (1: Params::r0). Honoured only while
    /// Params::adaptiveSpacing is on; see adaptive_spacing.h.
    std::vector<double> scale;
    std::vector<std::uint8_t> flags;
    // Sleeping (World): consecutive calm steps; the speed at the last check
    // of the calm window (negative: new since the last step); the position
    // at the end of the last step and the Fixed and Unoriented bits a
    // sleeper fell asleep with, so an edit that moves a particle or changes
    // its flags is seen by comparing.
    std::vector<std::uint16_t> calm;
    std::vector<float> calmSpeed;
    std::vector<Vec3> restP;
    std::vector<std::uint8_t> restFlags;

    int size() const { return int(id.size()); }
    bool empty() const { return id.empty(); }

    /// Adds a particle with a fresh id (or with `forcedId` when reloading a scene;
    /// returns 0 if that id is taken).
    ParticleId add(const ParticleInit& init, ParticleId forcedId = 0);
    /// Removes by id; false when no such particle.
    bool remove(ParticleId pid);
    /// Index of a particle, or -1.
    int indexOf(ParticleId pid) const;
    ParticleInit get(int i) const;
    void clear();

    /// Applies a permutation: new index k holds old particle order[k].
    void permute(const std::vector<int>& order);

    ParticleId nextId() const { return m_nextId; }
    void setNextId(ParticleId n) { m_nextId = n; }

    Vec3 normal(int i) const { return q[i] * Vec3::UnitZ(); }
    bool has(int i, ParticleFlag f) const { return flags[i] & f; }

private:
    void removeAt(int i);
    std::unordered_map<ParticleId, int> m_index;
    ParticleId m_nextId = 1;
};

/// Frame whose normal (third column) is n: shortest arc from e_z (note 1.1).
Quat frameFromNormal(const Vec3& n);

}  // namespace surfel::model
