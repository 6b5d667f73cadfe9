// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Internal forces and torques of a particle configuration (paper eq. 9-10
/// without damping and external forces), over a cached neighbour list.
///
/// Each unordered pair is evaluated once (pair_kernel.h). Threads work on
/// slab blocks in two phases (even blocks, then odd): a block's pairs touch
/// only its own and the next block, so no two threads write one particle,
/// and each particle's sum runs in an order fixed by the block layout, not by
/// the thread count: results are bitwise identical for 1 or 2 threads.

#include "neighbours.h"
#include "pair_kernel.h"
#include "params.h"
#include "thread_governor.h"

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace surfel::model {

using Quat = Eigen::Quaterniond;

/// A configuration to evaluate: positions, frames and the oriented flag.
struct ConfigView {
    const std::vector<Vec3>& p;
    const std::vector<Quat>& q;
    const std::vector<std::uint8_t>& flags;   // ParticleFlag bits
    /// Per-particle heat; pairs whose hotter particle is above Params::meltFrom
    /// are weakened (note 6.4). Null: no melting.
    const std::vector<double>* heat = nullptr;
    /// Per-particle spacing factors (adaptive spacing): a pair interacts as
    /// the kernel at r0 s, s the mean of the two factors, i.e. E(r / s).
    /// Null: every factor is 1.
    const std::vector<double>* scale = nullptr;
};

struct ForceResult {
    std::vector<Vec3> f, t;   ///< force and torque per particle
    double energy = 0;        ///< internal energy E_int (note 2.4)
};

class ForceField {
public:
    void setParams(const Params& p);
    const Params& params() const { return m_params; }

    /// Neighbour-list evaluation; rebuilds the list if it is stale. In
    /// brute-force mode (benchmarks) this evaluates all pairs instead.
    void evaluate(const ConfigView& c, ForceResult& out);
    void setBruteForce(bool on) { m_bruteForce = on; }
    /// Whether passes the chunked kernel covers use it (the default); off,
    /// every pair goes through evaluatePair (tests and benchmarks compare).
    void setChunked(bool on) { m_chunked = on; }
    /// O(N^2) reference over all pairs (tests and benchmarks).
    void evaluateBruteForce(const ConfigView& c, ForceResult& out) const;

    /// Largest spacing factor the next evaluations may meet: the neighbour
    /// list reaches (cutoff * factor + skin) r0. 1 without adaptive spacing.
    void setListScale(double factor) { m_listScale = factor; }
    /// True when the list must be rebuilt: particles moved by half the skin,
    /// their count changed or the list is shorter than the factor needs.
    bool listStale(const std::vector<Vec3>& p) const;

    /// The caller has just checked the list against `p` (and rebuilt it if
    /// stale): the next evaluation, if it is of these very positions, skips
    /// the check. One pass over the particles and one parallel region fewer
    /// a step, which is what a step of a thousand particles costs.
    void listCheckedFor(const std::vector<Vec3>& p) { m_checkedFor = p.empty() ? nullptr : p.data(); }
    /// Withdraws listCheckedFor (the step's evaluations are done).
    void forgetListCheck() { m_checkedFor = nullptr; }

    /// Forces a rebuild before the next evaluation (after edits).
    void invalidate() { m_list.invalidate(); }
    /// Rebuilds now; returns the cache-friendly order of the particles
    /// (see NeighbourList::order) for the caller to apply with relabel().
    const std::vector<int>& rebuild(const std::vector<Vec3>& p);
    void relabel(const std::vector<int>& order) { m_list.relabel(order); }
    /// Whether the particles have been put in the current list's order
    /// (the caller says so with markOrderApplied). A list that evaluate()
    /// rebuilt outside a step is not: left so, a scene evaluated before its
    /// first step kept its file's order, in which one block's particles lie
    /// all over the arrays and two threads write the same cache lines
    /// (10,000 particles: 1.2 times one thread's speed on two, not 1.7).
    bool orderApplied() const { return m_orderApplied; }
    void markOrderApplied() { m_orderApplied = true; }
    const NeighbourList& list() const { return m_list; }
    /// Evaluations since construction (the cost unit of the benchmarks).
    std::uint64_t evaluations() const { return m_evaluations; }

    /// Threads the next step uses: those the parameters ask for, or, when
    /// they leave it open, what the governor measures faster of all
    /// available threads and one (1 when built without OpenMP).
    int threadCount() const;
    /// Tells the governor how long a step of n particles took.
    void stepTook(int n, double seconds);
    const ThreadGovernor& governor() const { return m_governor; }
    /// Threads worth using for n particles: below kParallelMinParticles the
    /// fork-join cost exceeds the work (and spinning workers oversubscribe
    /// the cores when several processes run).
    int threadsFor(int n) const;
    static constexpr int kParallelMinParticles = 1000;

private:
    /// Normals of the configuration, zeroed outputs.
    void resize(const ConfigView& c, ForceResult& out);
    void prepare(const ConfigView& c, ForceResult& out);
    /// Marks the blocks holding an awake particle; true when any particle sleeps.
    bool markAwakeBlocks(const ConfigView& c);
    template <bool Melting, bool OrientTaper, bool Masked, bool Scaled, bool Single>
    double evaluateBlock(int b, const ConfigView& c, ForceResult& out) const;
    /// evaluateBlock with the pairs evaluated in chunks (pair_batch.h):
    /// the same results, bit for bit, where chunkCovers(m_k).
    template <bool Melting, bool Masked, bool Scaled>
    double evaluateBlockChunked(int b, const ConfigView& c, ForceResult& out) const;
    using Block = double (ForceField::*)(int, const ConfigView&, ForceResult&) const;
    static Block pickBlock(bool melting, bool orientTaper, bool masked, bool scaled, bool single);
    static Block pickChunkedBlock(bool melting, bool masked, bool scaled);
    /// Strength of a bond between particles of these heats: 1 cold, 0 molten,
    /// smooth in between. Depends on heat only, so forces stay conservative.
    double bondStrength(const ConfigView& c, int i, int j) const;
    /// invScale: 1 / the pair's spacing factor.
    void melt(const ConfigView& c, int i, int j, PairResult& r, double invScale = 1) const;

    Params m_params;
    ThreadGovernor m_governor;
    KernelConstants m_k;
    BasicKernelConstants<float> m_kf;   ///< m_k rounded, for the float kernel
    NeighbourList m_list;
    std::vector<Vec3> m_normals;
    std::vector<double> m_blockEnergy;
    std::vector<int> m_phaseOrder[2];   ///< each phase's blocks, most pairs first
    std::vector<std::uint8_t> m_blockAwake;
    double m_listScale = 1, m_builtScale = 1;
    bool m_bruteForce = false;
    bool m_chunked = true;
    bool m_orderApplied = false;
    const Vec3* m_checkedFor = nullptr;   ///< positions the list was last checked against (one evaluation)
    bool m_skipSleepers = false;   ///< this pass: a pair of two sleepers is left out
    std::uint64_t m_evaluations = 0;
};

}  // namespace surfel::model
