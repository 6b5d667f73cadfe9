// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// The pair kernel over a chunk of pairs at once, in structure-of-arrays
/// form so that the compiler vectorises it across pairs.
///
/// Each pair's arithmetic is that of evaluatePair (pair_kernel.h), operation
/// for operation and in the same order, with the kernel's branches turned
/// into selects: so the results are bitwise those of the scalar kernel
/// (the model builds without FMA contraction, and every lane does IEEE
/// double arithmetic). The cases the chunk does not cover (a crease
/// particle's one-sided planarity, the orientation cutoff, Morse, LJ
/// exponents other than 12-6, the float kernel) stay with evaluatePair.
///
/// On x86-64 the loop is compiled for AVX-512, AVX2 and the baseline, and
/// the loader picks the widest the processor has (GCC's target_clones):
/// the release build targets the baseline, and a fixed -march would shut
/// out older processors.

#include "pair_kernel.h"

#include <cstdint>

namespace surfel::model {

struct PairChunk {
    static constexpr int kCapacity = 128;
    int count = 0;
    // inputs: r = p_j - p_i (already divided by the spacing factor), the normals
    alignas(64) double rx[kCapacity], ry[kCapacity], rz[kCapacity];
    alignas(64) double nix[kCapacity], niy[kCapacity], niz[kCapacity];
    alignas(64) double njx[kCapacity], njy[kCapacity], njz[kCapacity];
    // outputs, as PairResult: f the force on i, ti and tj the torques, e the energy
    alignas(64) double fx[kCapacity], fy[kCapacity], fz[kCapacity];
    alignas(64) double tix[kCapacity], tiy[kCapacity], tiz[kCapacity];
    alignas(64) double tjx[kCapacity], tjy[kCapacity], tjz[kCapacity];
    alignas(64) double e[kCapacity];
    /// rho^2; a pair outside [1e-24 r0^2, rc^2) is out (its outputs are zero)
    alignas(64) double rho2[kCapacity];

    /// Whether evaluatePair would have evaluated pair p.
    bool in(const KernelConstants& k, int p) const { return rho2[p] < k.rc2 && rho2[p] >= 1e-24 * k.r0 * k.r0; }
    PairResult result(int p) const {
        return {Vec3(fx[p], fy[p], fz[p]), Vec3(tix[p], tiy[p], tiz[p]), Vec3(tjx[p], tjy[p], tjz[p]), e[p]};
    }
};

/// Whether evaluateChunk covers these constants (LJ 12-6, the default, and
/// no orientation cutoff).
bool chunkCovers(const KernelConstants& k);

/// Evaluates pairs [0, count) of the chunk as oriented pairs, as
/// evaluatePair<false> would.
void evaluateChunk(const KernelConstants& k, PairChunk& c);

}  // namespace surfel::model
