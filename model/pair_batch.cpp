// SPDX-License-Identifier: GPL-3.0-or-later
#include "pair_batch.h"

#include <algorithm>
#include <bit>

// One clone of the chunk loop per instruction set, picked at load time.
// GCC only: clang's target_clones does not take these names everywhere.
// Not under the sanitizers: a ThreadSanitizer build crashes in the loader's
// ifunc resolution (and the sanitizer builds check logic, not speed).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_THREAD__) && \
    !defined(__SANITIZE_ADDRESS__)
#define SURFEL_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define SURFEL_CLONES
#endif

namespace surfel::model {

namespace {

// fastExp of pair_kernel.h without its branches: the same floating-point
// operations, the clamps as selects and the integer part in 64-bit integer
// arithmetic, so that a lane gives fastExp's value bit for bit.
[[gnu::always_inline]] inline double laneExp(double x) {
    const double xc = std::clamp(x, -700.0, 700.0);
    constexpr double kInvLn2x64 = 92.332482616893656;
    constexpr double kLn2Hi = 6.93147180369123816490e-01 / 64, kLn2Lo = 1.90821492927058770002e-10 / 64;
    constexpr double kRound = 6755399441055744.0;
    const double t = xc * kInvLn2x64 + kRound;
    const double kf = t - kRound;
    const double r = (xc - kf * kLn2Hi) - kf * kLn2Lo;
    const double r2 = r * r;
    const double p = (1 + r) + r2 * ((0.5 + r * (1.0 / 6)) + r2 * (1.0 / 24 + r * (1.0 / 120)));
    // k = int(kf) from t's low mantissa bits, in 64-bit integers (the
    // vectoriser gathers the table only with such an index); then
    // j = k mod 64 and 2^m = 2^((k - j) / 64), shifted by 1023 * 64 to stay
    // positive (|k| <= 700 * 64 / ln 2 < 65472)
    const std::int64_t k = std::int64_t(std::bit_cast<std::uint64_t>(t) - std::bit_cast<std::uint64_t>(kRound));
    const std::uint64_t j = std::uint64_t(k) & 63;
    const double scale = std::bit_cast<double>((std::uint64_t(k + 1023 * 64) >> 6) << 52);
    const double v = kExp2Table.v[j] * p * scale;
    return x < -700 ? 0.0 : v;
}

/// The loop over the chunk. Orient: the orientation terms are on.
template <bool Orient>
[[gnu::always_inline]] inline void chunkLoop(const KernelConstants& constants, PairChunk& c) {
    const KernelConstants k = constants;   // a local copy: its members are plain values in the loop
    const int count = c.count;
    const double tiny = 1e-24 * k.r0 * k.r0, capR2 = k.capR * k.capR, rs2 = k.rs * k.rs;
    const double half = 0.5;
#pragma omp simd
    for (int p = 0; p < count; ++p) {
        const double rx = c.rx[p], ry = c.ry[p], rz = c.rz[p];
        const double rho2In = rx * rx + ry * ry + rz * rz;
        c.rho2[p] = rho2In;
        const bool in = rho2In < k.rc2 && rho2In >= tiny;
        const double rho2 = in ? rho2In : k.r0 * k.r0;   // an out lane computes something finite
        const double rho = std::sqrt(rho2);

        // spacing: the wall's quadratic continuation below capR, LJ above
        const double x2 = k.r0 * k.r0 / rho2;
        const double xm = x2 * x2 * x2, xn = xm * xm;   // LJ 12-6
        const double d = rho - k.capR;
        const bool capped = rho2 < capR2;
        const double phi = capped ? k.capPhi + d * (k.capDphi + 0.5 * k.capDdphi * d)
                                  : k.ljScale * (double(k.m) * xn - double(k.n) * xm);
        const double dphiOverRho = capped ? (k.capDphi + k.capDdphi * d) / std::max(rho, 1e-12 * k.r0)
                                          : k.ljScale * double(k.n * k.m) / rho2 * (xm - xn);
        double e = k.aLJ * phi;
        const double g = k.aLJ * dphiOverRho;
        double gx = g * rx, gy = g * ry, gz = g * rz;
        double wix = 0, wiy = 0, wiz = 0, wjx = 0, wjy = 0, wjz = 0;

        if constexpr (Orient) {
            const double nix = c.nix[p], niy = c.niy[p], niz = c.niz[p];
            const double njx = c.njx[p], njy = c.njy[p], njz = c.njz[p];
            const double sPi = nix * rx + niy * ry + niz * rz, sPj = njx * rx + njy * ry + njz * rz;
            const double sC = sPi + sPj;
            const double dx = nix - njx, dy = niy - njy, dz = niz - njz;
            const double dd = dx * dx + dy * dy + dz * dz;
            const double base = -half * rho2 * k.invA2;
            const double psiI = k.K * laneExp(base - half * k.c * sPi * sPi);
            const double psiJ = k.K * laneExp(base - half * k.c * sPj * sPj);
            const double gI = k.aP * sPi * sPi + k.aN * dd + k.aC * sC * sC;
            const double gJ = k.aP * sPj * sPj + k.aN * dd + k.aC * sC * sC;
            const double aI = psiI * sPi * (k.aP - half * k.c * gI);
            const double aJ = psiJ * sPj * (k.aP - half * k.c * gJ);
            const double cS = k.aC * sC * (psiI + psiJ);
            const double cN = k.aN * (psiI + psiJ);
            const double ciX = niy * rz - niz * ry, ciY = niz * rx - nix * rz, ciZ = nix * ry - niy * rx;
            const double cjX = njy * rz - njz * ry, cjY = njz * rx - njx * rz, cjZ = njx * ry - njy * rx;
            const double cnX = niy * njz - niz * njy, cnY = niz * njx - nix * njz, cnZ = nix * njy - niy * njx;
            const double gr = -half * k.invA2 * (psiI * gI + psiJ * gJ);
            const double ai = aI + cS, aj = aJ + cS;
            gx += gr * rx + ai * nix + aj * njx;
            gy += gr * ry + ai * niy + aj * njy;
            gz += gr * rz + ai * niz + aj * njz;
            wix = ai * ciX - cN * cnX, wiy = ai * ciY - cN * cnY, wiz = ai * ciZ - cN * cnZ;
            wjx = aj * cjX + cN * cnX, wjy = aj * cjY + cN * cnY, wjz = aj * cjZ + cN * cnZ;
            e += half * (psiI * gI + psiJ * gJ);
        }

        // the cutoff's C2 taper (applyTaper), applied where rho > rs
        const double w = k.rc - k.rs, x = (rho - k.rs) / w, x1 = 1 - x;
        const double s = 1 - x * x * x * (10 - 15 * x + 6 * x * x);
        const double ds = -30 * x * x * x1 * x1 / w;
        const bool tapered = rho2 > rs2;
        const double gt = e * ds / rho;
        if (tapered) {
            gx = s * gx + gt * rx, gy = s * gy + gt * ry, gz = s * gz + gt * rz;
            wix *= s, wiy *= s, wiz *= s;
            wjx *= s, wjy *= s, wjz *= s;
            e *= s;
        }
        const double on = in ? 1.0 : 0.0;   // exact: x * 1 = x
        c.fx[p] = gx * on, c.fy[p] = gy * on, c.fz[p] = gz * on;
        c.tix[p] = -wix * on, c.tiy[p] = -wiy * on, c.tiz[p] = -wiz * on;
        c.tjx[p] = -wjx * on, c.tjy[p] = -wjy * on, c.tjz[p] = -wjz * on;
        c.e[p] = e * on;
    }
}

template <bool Orient>
SURFEL_CLONES void chunkClone(const KernelConstants& k, PairChunk& c) {
    chunkLoop<Orient>(k, c);
}

}  // namespace

bool chunkCovers(const KernelConstants& k) {
    return k.spacing == SpacingKind::LennardJones && k.n == 12 && k.m == 6 && !k.orientTaper;
}

void evaluateChunk(const KernelConstants& k, PairChunk& c) {
    k.orientation ? chunkClone<true>(k, c) : chunkClone<false>(k, c);
}

}  // namespace surfel::model
