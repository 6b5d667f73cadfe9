// SPDX-License-Identifier: GPL-3.0-or-later
#include "force_field.h"

#include "pair_batch.h"
#include "particles.h"

#include <algorithm>
#include <array>
#include <type_traits>
#include <utility>

namespace surfel::model {

void ForceField::setParams(const Params& p) {
    m_params = p;
    if (p.threads == 0 && m_governor.most() != ThreadGovernor::threadsAllowed())
        m_governor.reset(ThreadGovernor::threadsAllowed(), ThreadGovernor::othersRunningNow(), ThreadGovernor::coresNow());
    m_k = KernelConstants::from(p);
    m_kf = m_k.as<float>();
    m_list.invalidate();
}

int ForceField::threadCount() const {
#ifdef _OPENMP
    return m_params.threads > 0 ? m_params.threads : m_governor.threads();
#else
    return 1;
#endif
}

void ForceField::stepTook(int n, double seconds) {
    if (m_params.threads == 0 && n >= kParallelMinParticles) m_governor.stepTook(seconds);
}

const std::vector<int>& ForceField::rebuild(const std::vector<Vec3>& p) {
    m_builtScale = m_listScale;
    m_orderApplied = false;
    m_list.build(p, (m_params.cutoff * m_listScale + m_params.skin) * m_params.r0, 64, threadsFor(int(p.size())));
    const auto& begin = m_list.blockBegin();
    auto pairsOf = [&](int b) { return m_list.offset()[begin[b + 1]] - m_list.offset()[begin[b]]; };
    for (int phase = 0; phase < 2; ++phase) {
        std::vector<int>& todo = m_phaseOrder[phase];
        todo.clear();
        for (int b = phase; b < m_list.blockCount(); b += 2) todo.push_back(b);
        std::stable_sort(todo.begin(), todo.end(), [&](int a, int b) { return pairsOf(a) > pairsOf(b); });
    }
    return m_list.order();
}

bool ForceField::listStale(const std::vector<Vec3>& p) const {
    return m_builtScale < m_listScale ||
           m_list.stale(p, 0.5 * m_params.skin * m_params.r0, threadsFor(int(p.size())));
}

int ForceField::threadsFor(int n) const {
    return n < kParallelMinParticles ? 1 : threadCount();
}

void ForceField::resize(const ConfigView& c, ForceResult& out) {
    const std::size_t n = c.p.size();
    m_normals.resize(n);
    out.f.resize(n);
    out.t.resize(n);
}

// A work-sharing loop: called inside the evaluation's parallel region (or
// outside one, by a single thread).
void ForceField::prepare(const ConfigView& c, ForceResult& out) {
    const int n = int(c.p.size());
#pragma omp for schedule(static)
    for (int i = 0; i < n; ++i) {
        m_normals[i] = c.q[i] * Vec3::UnitZ();
        out.f[i].setZero();
        out.t[i].setZero();
    }
}

static bool oriented(std::uint8_t flags) {
    return !(flags & ParticleFlag::Unoriented);
}

double ForceField::bondStrength(const ConfigView& c, int i, int j) const {
    const double h = std::max((*c.heat)[i], (*c.heat)[j]);
    if (h <= m_params.meltFrom) return 1;
    if (h >= m_params.meltFull) return 0;
    const double t = (h - m_params.meltFrom) / (m_params.meltFull - m_params.meltFrom);
    return 1 - t * t * (3 - 2 * t);
}

// A molten pair keeps only the repulsive core of the spacing potential, the
// WCA split of note 6.4's weakened bond: E = b E_pair + (1 - b) a_LJ (phi + eps)
// below r0, so hot particles slide past each other without overlapping.
void ForceField::melt(const ConfigView& c, int i, int j, PairResult& r, double invScale) const {
    const double b = bondStrength(c, i, j);
    if (b >= 1) return;
    r.f *= b;
    r.ti *= b;
    r.tj *= b;
    r.e *= b;
    const Vec3 d = (c.p[j] - c.p[i]) * invScale;
    const double rho2 = d.squaredNorm();
    if (rho2 >= m_k.r0 * m_k.r0) return;
    double phi, dphiOverRho;
    spacingPotential(m_k, rho2, -1, phi, dphiOverRho);
    r.e += (1 - b) * m_k.aLJ * (phi + m_k.eps);
    r.f += ((1 - b) * m_k.aLJ * dphiOverRho * invScale) * d;
}

// Templated on the four rarely used features so the inner loop of a plain
// scene carries none of their tests (measured: 7-10% per particle-step
// otherwise). Masked: some pairs are left out by their flags: with
// m_skipSleepers a pair of two sleepers (both are held, and the pair's force
// has not changed since they fell asleep), and a pair of which one particle
// is carried by a tool and the other is not (apart). Scaled: the
// pair is the kernel at the mean spacing factor s, evaluated at r / s; its
// force is then 1/s of the kernel's, its torques and energy the kernel's.
//
// Single: the pair is evaluated in float (Params::floatKernel) from the
// double difference of the positions, and summed in double.
template <bool Melting, bool OrientTaper, bool Masked, bool Scaled, bool Single>
double ForceField::evaluateBlock(int b, const ConfigView& c, ForceResult& out) const {
    using T = std::conditional_t<Single, float, double>;
    using V = Eigen::Matrix<T, 3, 1>;
    const BasicKernelConstants<T>& kc = [&]() -> const BasicKernelConstants<T>& {
        if constexpr (Single) return m_kf;
        else return m_k;
    }();
    const auto& order = m_list.order();
    const auto& offset = m_list.offset();
    const auto& partner = m_list.partner();
    double energy = 0;
    BasicPairResult<T> rt;
    [[maybe_unused]] PairResult rd;
    for (int k = m_list.blockBegin()[b]; k < m_list.blockBegin()[b + 1]; ++k) {
        const int i = order[k];
        const Vec3 pi = c.p[i];
        const V ni = m_normals[i].template cast<T>();
        const bool oi = oriented(c.flags[i]);
        [[maybe_unused]] const bool iAsleep = m_skipSleepers && (c.flags[i] & ParticleFlag::Asleep);
        [[maybe_unused]] const std::uint8_t iCarried = c.flags[i] & ParticleFlag::Carried;
        Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
        for (int e = offset[k]; e < offset[k + 1]; ++e) {
            const int j = partner[e];
            if constexpr (Masked) {
                if (iAsleep && (c.flags[j] & ParticleFlag::Asleep)) continue;
                if (iCarried != (c.flags[j] & ParticleFlag::Carried)) continue;
            }
            [[maybe_unused]] double inv = 1;
            V rij = (c.p[j] - pi).template cast<T>();
            if constexpr (Scaled) {
                inv = 2 / ((*c.scale)[i] + (*c.scale)[j]);
                rij *= T(inv);
            }
            if (!evaluatePair<OrientTaper>(kc, rij, ni, m_normals[j].template cast<T>(), {oi, oriented(c.flags[j])}, rt))
                continue;
            PairResult* rp;
            if constexpr (Single) {
                rd = {rt.f.template cast<double>(), rt.ti.template cast<double>(), rt.tj.template cast<double>(),
                      double(rt.e)};
                rp = &rd;
            } else {
                rp = &rt;
            }
            PairResult& r = *rp;
            if constexpr (Scaled) r.f *= inv;
            if constexpr (Melting) melt(c, i, j, r, inv);
            fi += r.f;
            ti += r.ti;
            out.f[j] -= r.f;
            out.t[j] += r.tj;
            energy += r.e;
        }
        out.f[i] += fi;
        out.t[i] += ti;
    }
    return energy;
}

// The loop of evaluateBlock in three passes per chunk of pairs: gather the
// pairs' vectors (applying the mask and the spacing factor as there), run
// the chunk kernel, then add the results in the pairs' order. The owner's
// sums are flushed when its last pair is added, as evaluateBlock does, so
// every addition happens in the same order and the forces are the same to
// the bit. A pair with a crease particle takes evaluatePair at its turn.
template <bool Melting, bool Masked, bool Scaled>
double ForceField::evaluateBlockChunked(int b, const ConfigView& c, ForceResult& out) const {
    const auto& order = m_list.order();
    const auto& offset = m_list.offset();
    const auto& partner = m_list.partner();
    PairChunk chunk;
    int ownerOf[PairChunk::kCapacity], partnerOf[PairChunk::kCapacity];
    std::uint8_t bothOriented[PairChunk::kCapacity];
    [[maybe_unused]] double invOf[PairChunk::kCapacity];
    Vec3* const f = out.f.data();
    Vec3* const t = out.t.data();
    double energy = 0;
    int owner = -1;   // the particle whose sums fi, ti are open
    Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
    auto addChunk = [&](int count) {
        chunk.count = count;
        evaluateChunk(m_k, chunk);
        for (int p = 0; p < count; ++p) {
            const int i = ownerOf[p], j = partnerOf[p];
            if (i != owner) {
                if (owner >= 0) {
                    f[owner] += fi;
                    t[owner] += ti;
                }
                owner = i;
                fi.setZero();
                ti.setZero();
            }
            PairResult r;
            if (bothOriented[p]) {
                if (!chunk.in(m_k, p)) continue;
                r = chunk.result(p);
            } else if (!evaluatePair<false>(m_k, Vec3(chunk.rx[p], chunk.ry[p], chunk.rz[p]), m_normals[i],
                                            m_normals[j], {oriented(c.flags[i]), oriented(c.flags[j])}, r)) {
                continue;
            }
            if constexpr (Scaled) r.f *= invOf[p];
            if constexpr (Melting) {
                if constexpr (Scaled) melt(c, i, j, r, invOf[p]);
                else melt(c, i, j, r);
            }
            fi += r.f;
            ti += r.ti;
            f[j] -= r.f;
            t[j] += r.tj;
            energy += r.e;
        }
    };
    const bool orientation = m_k.orientation;
    int n = 0;   // pairs in the chunk
    for (int k = m_list.blockBegin()[b]; k < m_list.blockBegin()[b + 1]; ++k) {
        const int i = order[k];
        const Vec3 pi = c.p[i], ni = m_normals[i];
        const bool oi = oriented(c.flags[i]);
        [[maybe_unused]] const bool iAsleep = m_skipSleepers && (c.flags[i] & ParticleFlag::Asleep);
        [[maybe_unused]] const std::uint8_t iCarried = c.flags[i] & ParticleFlag::Carried;
        for (int e = offset[k]; e < offset[k + 1]; ++e) {
            const int j = partner[e];
            if constexpr (Masked) {
                if (iAsleep && (c.flags[j] & ParticleFlag::Asleep)) continue;
                if (iCarried != (c.flags[j] & ParticleFlag::Carried)) continue;
            }
            Vec3 rij = c.p[j] - pi;
            if constexpr (Scaled) {
                const double inv = 2 / ((*c.scale)[i] + (*c.scale)[j]);
                rij *= inv;
                invOf[n] = inv;
            }
            chunk.rx[n] = rij.x(), chunk.ry[n] = rij.y(), chunk.rz[n] = rij.z();
            if (orientation) {   // the spacing-only kernel reads no normals
                const Vec3& nj = m_normals[j];
                chunk.nix[n] = ni.x(), chunk.niy[n] = ni.y(), chunk.niz[n] = ni.z();
                chunk.njx[n] = nj.x(), chunk.njy[n] = nj.y(), chunk.njz[n] = nj.z();
            }
            ownerOf[n] = i;
            partnerOf[n] = j;
            bothOriented[n] = oi && oriented(c.flags[j]);
            // a pair beyond the cutoff (a fifth of the list, in the skin) is
            // left out by the next pair overwriting it, without a branch
            n += rij.squaredNorm() < m_k.rc2;
            if (n == PairChunk::kCapacity) {
                addChunk(n);
                n = 0;
            }
        }
    }
    addChunk(n);
    if (owner >= 0) {
        f[owner] += fi;
        t[owner] += ti;
    }
    return energy;
}

void ForceField::evaluate(const ConfigView& c, ForceResult& out) {
    ++m_evaluations;
    if (m_bruteForce) return evaluateBruteForce(c, out);
    const int threads = threadsFor(int(c.p.size()));
    const Vec3* const checkedFor = std::exchange(m_checkedFor, nullptr);
    const bool checked = checkedFor && checkedFor == c.p.data() && m_builtScale >= m_listScale;
    if (!checked && listStale(c.p)) rebuild(c.p);
    const int blocks = m_list.blockCount();
    const bool sleeping = markAwakeBlocks(c);
    m_skipSleepers = sleeping;
    const bool carried = std::any_of(c.flags.begin(), c.flags.end(), [](std::uint8_t f) { return f & ParticleFlag::Carried; });
    const bool masked = sleeping || carried;
    const Block block = m_chunked && !m_params.floatKernel && chunkCovers(m_k)
                            ? pickChunkedBlock(c.heat != nullptr, masked, c.scale != nullptr)
                            : pickBlock(c.heat != nullptr, m_k.orientTaper, masked, c.scale != nullptr, m_params.floatKernel);
    m_blockEnergy.assign(blocks, 0.0);
    // a block whose pairs all join two sleepers is skipped whole: its pairs
    // reach into the next block only, so both must be asleep
    auto needed = [&](int b) { return !sleeping || m_blockAwake[b] || (b + 1 < blocks && m_blockAwake[b + 1]); };
    // each phase's blocks largest first, handed out one at a time: the last
    // to finish is a small one, so the other thread waits less at the phase's
    // end (and a thread the system deschedules holds up one block, not half)
    // one parallel region for the whole evaluation, its stages parted by the
    // loops' barriers: a region's start wakes the other thread, which on a
    // small world costs as much as the work it then shares
    resize(c, out);
#pragma omp parallel num_threads(threads) if (threads > 1 && blocks > 2)
    {
        prepare(c, out);
        for (int phase = 0; phase < 2; ++phase) {
            const std::vector<int>& todo = m_phaseOrder[phase];
#pragma omp for schedule(dynamic, 1)
            for (std::size_t k = 0; k < todo.size(); ++k)
                if (const int b = todo[k]; needed(b)) m_blockEnergy[b] = (this->*block)(b, c, out);
        }
    }
    out.energy = 0;
    for (double e : m_blockEnergy) out.energy += e;   // fixed order: deterministic
}

namespace {
template <class Table, std::size_t... I>
constexpr Table blockTable(std::index_sequence<I...>, auto make) {
    return Table{make.template operator()<I>()...};
}
}  // namespace

ForceField::Block ForceField::pickBlock(bool melting, bool orientTaper, bool masked, bool scaled, bool single) {
    using Table = std::array<Block, 32>;
    static constexpr Table kTable = blockTable<Table>(std::make_index_sequence<32>{}, []<std::size_t I>() {
        return &ForceField::evaluateBlock<bool(I & 16), bool(I & 8), bool(I & 4), bool(I & 2), bool(I & 1)>;
    });
    return kTable[melting * 16 + orientTaper * 8 + masked * 4 + scaled * 2 + single];
}

ForceField::Block ForceField::pickChunkedBlock(bool melting, bool masked, bool scaled) {
    using Table = std::array<Block, 8>;
    static constexpr Table kTable = blockTable<Table>(std::make_index_sequence<8>{}, []<std::size_t I>() {
        return &ForceField::evaluateBlockChunked<bool(I & 4), bool(I & 2), bool(I & 1)>;
    });
    return kTable[melting * 4 + masked * 2 + scaled];
}

bool ForceField::markAwakeBlocks(const ConfigView& c) {
    if (!m_params.sleeping) return false;   // no sleepers: no pass over the particles
    const int blocks = m_list.blockCount();
    const auto& order = m_list.order();
    m_blockAwake.assign(blocks, 0);
    int asleep = 0;
    for (int b = 0; b < blocks; ++b)
        for (int k = m_list.blockBegin()[b]; k < m_list.blockBegin()[b + 1]; ++k) {
            const bool a = c.flags[order[k]] & ParticleFlag::Asleep;
            asleep += a;
            m_blockAwake[b] |= !a;
        }
    return asleep > 0;
}

void ForceField::evaluateBruteForce(const ConfigView& c, ForceResult& out) const {
    const int n = int(c.p.size());
    std::vector<Vec3> normals(n);
    for (int i = 0; i < n; ++i) normals[i] = c.q[i] * Vec3::UnitZ();
    out.f.assign(n, Vec3::Zero());
    out.t.assign(n, Vec3::Zero());
    out.energy = 0;
    PairResult r;
    for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j) {
            if ((c.flags[i] ^ c.flags[j]) & ParticleFlag::Carried) continue;   // apart
            const double inv = c.scale ? 2 / ((*c.scale)[i] + (*c.scale)[j]) : 1.0;
            if (!evaluatePair(m_k, (c.p[j] - c.p[i]) * inv, normals[i], normals[j],
                              {oriented(c.flags[i]), oriented(c.flags[j])}, r))
                continue;
            r.f *= inv;
            if (c.heat) melt(c, i, j, r, inv);
            out.f[i] += r.f;
            out.f[j] -= r.f;
            out.t[i] += r.ti;
            out.t[j] += r.tj;
            out.energy += r.e;
        }
}

}  // namespace surfel::model
