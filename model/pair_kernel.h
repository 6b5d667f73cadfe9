// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// The interaction of one unordered particle pair: energy, force and torques
/// of E = S(rho) * 1/2 (E_ij + E_ji), paper eq. 2-8 with the note's 1/2
/// convention (2.4), the anisotropic weight psi evaluated in the frame of the
/// first particle of each ordered pair (2.3) and a C2 cutoff taper S (the
/// note suggests C1; C2 keeps finite differences and implicit solvers clean).
///
/// Gradients follow note 3.2, summed over both orders so that shared factors
/// (psi_i + psi_j, the spacing term) are computed once. Inline because it is
/// the innermost loop of every force pass.

#include "params.h"

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace surfel::model {

using Vec3 = Eigen::Vector3d;

/// Parameters of the kernel in the form the inner loop needs them, in the
/// precision T of the loop (double; float for the single-precision kernel).
template <class T>
struct BasicKernelConstants {
    SpacingKind spacing = SpacingKind::LennardJones;
    T r0 = 1, eps = 1;
    int n = 12, m = 6;
    T ljScale = 0;            // eps / (n - m)
    T capR = 0, capPhi = 0, capDphi = 0, capDdphi = 0;
    T morseAlpha = 6;         // absolute (1 / length)
    T aLJ = 1, aP = 0, aN = 0, aC = 0;
    bool orientation = false;      // any orientation weight non-zero
    T K = 1, invA2 = 1, c = 0;
    T rc = 2.5, rs = 2.0, rc2 = 6.25;
    bool orientTaper = false;      // orientation terms end before the cutoff
    T ors = 0, orc = 0, orc2 = 0;

    static BasicKernelConstants from(const Params& p);
    /// The same constants rounded to another precision.
    template <class U>
    BasicKernelConstants<U> as() const {
        BasicKernelConstants<U> o;
        o.spacing = spacing;
        o.n = n;
        o.m = m;
        o.orientation = orientation;
        o.orientTaper = orientTaper;
        o.r0 = U(r0), o.eps = U(eps), o.ljScale = U(ljScale), o.capR = U(capR), o.capPhi = U(capPhi);
        o.capDphi = U(capDphi), o.capDdphi = U(capDdphi), o.morseAlpha = U(morseAlpha);
        o.aLJ = U(aLJ), o.aP = U(aP), o.aN = U(aN), o.aC = U(aC), o.K = U(K), o.invA2 = U(invA2), o.c = U(c);
        o.rc = U(rc), o.rs = U(rs), o.rc2 = U(rc2), o.ors = U(ors), o.orc = U(orc), o.orc2 = U(orc2);
        return o;
    }
};
using KernelConstants = BasicKernelConstants<double>;

/// 2^(j/64) for j = 0..63, the table of fastExp.
struct Exp2Table {
    double v[64];
    Exp2Table();
};
extern const Exp2Table kExp2Table;

/// exp(x) for |x| <= 700 (clamped beyond), relative error below 1e-15. Our
/// own because libm's exp is an out-of-line call that costs several times
/// more in this loop (not inlined; on AVX-512 machines its SSE entry stalls
/// when a library left the upper vector state dirty: 37 ns a call measured).
/// Table of 2^(j/64) plus a degree-5 polynomial in Estrin form, so the
/// dependency chain is short (the loop is latency-bound).
inline double fastExp(double x) {
    if (x < -700) return 0;
    if (x > 700) x = 700;
    constexpr double kInvLn2x64 = 92.332482616893656;               // 64 / ln 2
    constexpr double kLn2Hi = 6.93147180369123816490e-01 / 64, kLn2Lo = 1.90821492927058770002e-10 / 64;
    constexpr double kRound = 6755399441055744.0;   // 1.5 * 2^52: adding it rounds to an integer
    const double kf = (x * kInvLn2x64 + kRound) - kRound;
    const double r = (x - kf * kLn2Hi) - kf * kLn2Lo;   // |r| <= ln2 / 128
    const double r2 = r * r;
    const double p = (1 + r) + r2 * ((0.5 + r * (1.0 / 6)) + r2 * (1.0 / 24 + r * (1.0 / 120)));
    const int k = int(kf);
    const int j = k & 63, m = (k - j) / 64;   // k = 64 m + j
    const std::uint64_t bits = std::uint64_t(m + 1023) << 52;   // m >= -700/ln2 > -1011
    double scale;
    std::memcpy(&scale, &bits, sizeof scale);
    return kExp2Table.v[j] * p * scale;
}

/// 2^(j/64) for j = 0..63 in float, the table of fastExpf.
struct Exp2TableF {
    float v[64];
    Exp2TableF();
};
extern const Exp2TableF kExp2TableF;

/// expf(x) for |x| <= 87 (clamped beyond), relative error below 2e-7: the
/// same scheme as fastExp with a degree-3 polynomial (|r| <= ln2 / 128).
inline float fastExp(float x) {
    if (x < -87.f) return 0;
    if (x > 87.f) x = 87.f;
    constexpr float kInvLn2x64 = 92.332482616893656f;
    // ln 2 = hi + lo with hi = 355 / 512 (9 bits), so kf * hi is exact for
    // |kf| < 2^15 (|x| <= 87 gives |kf| <= 8032)
    constexpr float kLn2Hi = 0.693359375f / 64, kLn2Lo = -2.121944400546905828e-04f / 64;
    constexpr float kRound = 12582912.f;   // 1.5 * 2^23
    const float kf = (x * kInvLn2x64 + kRound) - kRound;
    const float r = (x - kf * kLn2Hi) - kf * kLn2Lo;
    const float p = (1 + r) + r * r * (0.5f + r * (1.f / 6));
    const int k = int(kf);
    const int j = k & 63, m = (k - j) / 64;
    const std::uint32_t bits = std::uint32_t(m + 127) << 23;   // m >= -87/ln2/1 > -126
    float scale;
    std::memcpy(&scale, &bits, sizeof scale);
    return kExp2TableF.v[j] * p * scale;
}

template <class T>
inline T ipow(T x, int k) {
    T r = 1;
    for (; k > 0; k >>= 1, x *= x)
        if (k & 1) r *= x;
    return r;
}

/// Spacing potential phi and phi'(rho) / rho at squared distance rho2
/// (note 2.1): LJ n-m continued by its second-order Taylor polynomial below
/// capR (so squeezed particles get a bounded push and the energy stays C2), or Morse. For even LJ exponents no square root is
/// taken; the caller passes rho when it has one (rho < 0: not yet known).
template <class T>
inline void spacingPotential(const BasicKernelConstants<T>& k, std::type_identity_t<T> rho2, std::type_identity_t<T> rho,
                             T& phi, T& dphiOverRho) {
    if (k.spacing == SpacingKind::Morse) {
        if (rho < 0) rho = std::sqrt(rho2);
        const T e1 = fastExp(-k.morseAlpha * (rho - k.r0));
        phi = k.eps * (e1 * e1 - 2 * e1);
        dphiOverRho = 2 * k.morseAlpha * k.eps * (e1 - e1 * e1) / rho;
        return;
    }
    if (rho2 < k.capR * k.capR) {   // C2 quadratic continuation of the wall
        if (rho < 0) rho = std::sqrt(rho2);
        const T d = rho - k.capR;
        phi = k.capPhi + d * (k.capDphi + T(0.5) * k.capDdphi * d);
        dphiOverRho = (k.capDphi + k.capDdphi * d) / std::max(rho, T(1e-12) * k.r0);
        return;
    }
    T xm, xn;
    if (k.n == 12 && k.m == 6) {   // the default, without ipow's loop
        const T x2 = k.r0 * k.r0 / rho2;
        xm = x2 * x2 * x2;
        xn = xm * xm;
    } else if (!(k.m & 1) && !(k.n & 1)) {
        const T x2 = k.r0 * k.r0 / rho2;
        xm = ipow(x2, k.m / 2);
        xn = k.m * 2 == k.n ? xm * xm : ipow(x2, k.n / 2);
    } else {
        if (rho < 0) rho = std::sqrt(rho2);
        const T x = k.r0 / rho;
        xm = ipow(x, k.m);
        xn = ipow(x, k.n);
    }
    phi = k.ljScale * (T(k.m) * xn - T(k.n) * xm);
    dphiOverRho = k.ljScale * T(k.n * k.m) / rho2 * (xm - xn);
}

/// Result of one unordered pair (i, j): force on i (the force on j is -f),
/// torques on i and j, and the pair energy.
template <class T>
struct BasicPairResult {
    Eigen::Matrix<T, 3, 1> f, ti, tj;
    T e;
};
using PairResult = BasicPairResult<double>;

/// Multiplies an energy and its gradients by the C2 taper
/// S = 1 - 10x^3 + 15x^4 - 6x^5, x = (rho - from) / (to - from), adding the
/// taper's own gradient e S'(rho) r / rho to the position gradient.
template <class T, class V = Eigen::Matrix<T, 3, 1>>
[[gnu::always_inline]] inline void applyTaper(T rho, T from, T to, const V& r, T& e, V& gR, V& gWi, V& gWj) {
    const T w = to - from, x = (rho - from) / w, x1 = 1 - x;
    const T s = 1 - x * x * x * (10 - 15 * x + 6 * x * x);
    const T ds = -30 * x * x * x1 * x1 / w;
    gR = s * gR + (e * ds / rho) * r;
    gWi *= s;
    gWj *= s;
    e *= s;
}

/// Which of a pair's particles have a normal (an unoriented crease particle
/// has none).
struct PairOrientation {
    bool i = true, j = true;
    bool both() const { return i && j; }
    bool any() const { return i || j; }
};

/// The orientation energy of a pair of oriented particles: 1/2 (psi_i g_i +
/// psi_j g_j), g the weighted co-planarity, co-normality and co-circularity
/// of eq. 8; adds its gradients in r and in each frame.
template <class T, class V = Eigen::Matrix<T, 3, 1>>
[[gnu::always_inline]] inline T orientationTerms(const BasicKernelConstants<T>& k, T rho2, const V& r, const V& ni,
                                                 const V& nj, V& gO, V& gWi, V& gWj) {
    const T sPi = ni.dot(r), sPj = nj.dot(r);
    const T sC = sPi + sPj;   // (n_i + n_j) . r
    const T dd = (ni - nj).squaredNorm();
    const T half = T(0.5);
    const T base = -half * rho2 * k.invA2;
    const T psiI = k.K * fastExp(base - half * k.c * sPi * sPi);
    const T psiJ = k.K * fastExp(base - half * k.c * sPj * sPj);
    const T gI = k.aP * sPi * sPi + k.aN * dd + k.aC * sC * sC;
    const T gJ = k.aP * sPj * sPj + k.aN * dd + k.aC * sC * sC;
    // coefficients shared by the force and the torques (derivation in README)
    const T aI = psiI * sPi * (k.aP - half * k.c * gI);
    const T aJ = psiJ * sPj * (k.aP - half * k.c * gJ);
    const T cS = k.aC * sC * (psiI + psiJ);
    const T cN = k.aN * (psiI + psiJ);
    const V crossI = ni.cross(r), crossJ = nj.cross(r), crossN = ni.cross(nj);
    gO = (-half * k.invA2 * (psiI * gI + psiJ * gJ)) * r + (aI + cS) * ni + (aJ + cS) * nj;
    gWi = (aI + cS) * crossI - cN * crossN;
    gWj = (aJ + cS) * crossJ + cN * crossN;
    return half * (psiI * gI + psiJ * gJ);
}

/// The orientation energy of a pair of which only particle a is oriented:
/// the pair of eq. 8 taken as if the unoriented particle had a's normal for
/// this pair alone, psi_a(r) (aP + 4 aC) (n_a . r)^2 (co-normality is then
/// 0; the unoriented particle has no frame to turn). It keeps a crease row in
/// its oriented neighbours' tangent planes. With no orientation terms at
/// all, nothing held the row in the sheet, and under the spacing attraction
/// across it a rumpled sheet squeezed the row out (measured: the default
/// sheet creased across its middle lifted the row 1.1 r0 and shrank from
/// 19.7 to 13 r0 across in 3000 steps; half this term, a's co-planarity
/// alone, still let a two-row band creep out 0.66 r0). On a folded sheet
/// the row lies on the line where the two halves' planes meet, so the term
/// does not resist the fold. ra = p_other - p_a; sets gR and the gradient gWa
/// in a's frame.
template <class T, class V = Eigen::Matrix<T, 3, 1>>
[[gnu::always_inline]] inline T oneSidedPlanarity(const BasicKernelConstants<T>& k, T rho2, const V& ra, const V& na,
                                                  V& gR, V& gWa) {
    const T s = na.dot(ra), half = T(0.5);
    const T w = k.aP + 4 * k.aC;
    const T psi = k.K * fastExp(-half * rho2 * k.invA2 - half * k.c * s * s);
    const T g = w * s * s;
    const T a = psi * s * (2 * w - k.c * g);
    gR = (-k.invA2 * psi * g) * ra + a * na;
    gWa = a * na.cross(ra);
    return psi * g;
}

/// r = p_j - p_i. Returns false (and leaves out untouched) when the pair is
/// beyond the cutoff or coincident (no direction to push along).
/// OrientTaper: whether k.orientTaper may be set; the force loop picks the
/// instantiation once per pass, so the common case pays nothing for creases.
/// T: the precision of the evaluation (the kernel constants' and vectors').
template <bool OrientTaper = true, class T, class V = Eigen::Matrix<T, 3, 1>>
[[gnu::always_inline]] inline bool evaluatePair(const BasicKernelConstants<T>& k, const std::type_identity_t<V>& r,
                                                const std::type_identity_t<V>& ni, const std::type_identity_t<V>& nj,
                                                PairOrientation oriented, BasicPairResult<T>& out) {
    const T rho2 = r.squaredNorm();
    if (rho2 >= k.rc2 || rho2 < T(1e-24) * k.r0 * k.r0) return false;
    const bool tapered = rho2 > k.rs * k.rs;
    const T rho = tapered ? std::sqrt(rho2) : T(-1);

    T phi, dphiOverRho;
    spacingPotential(k, rho2, rho, phi, dphiOverRho);
    T e = k.aLJ * phi;
    V gR = (k.aLJ * dphiOverRho) * r;   // gradient of the pair energy w.r.t. r
    V gWi = V::Zero(), gWj = V::Zero();

    if (k.orientation && oriented.any()) {
        V gO;
        T eO;
        if (oriented.both()) {
            eO = orientationTerms<T, V>(k, rho2, r, ni, nj, gO, gWi, gWj);
        } else if (oriented.i) {   // a crease particle and an oriented one
            eO = oneSidedPlanarity<T, V>(k, rho2, r, ni, gO, gWi);
        } else {
            // the energy is even in r: its gradient in r = -r_ji is minus that in r_ji
            eO = oneSidedPlanarity<T, V>(k, rho2, V(-r), nj, gO, gWj);
            gO = -gO;
        }
        if (OrientTaper && k.orientTaper && rho2 > k.ors * k.ors) {
            // the orientation terms' own C2 taper (creases: no bending across a row)
            if (rho2 >= k.orc2) {
                eO = 0;
                gO.setZero();
                gWi.setZero();
                gWj.setZero();
            } else {
                applyTaper(std::sqrt(rho2), k.ors, k.orc, r, eO, gO, gWi, gWj);
            }
        }
        e += eO;
        gR += gO;
    }

    if (tapered) applyTaper(rho, k.rs, k.rc, r, e, gR, gWi, gWj);
    out.f = gR;          // F_i = +grad_r E since r = p_j - p_i
    out.ti = -gWi;
    out.tj = -gWj;
    out.e = e;
    return true;
}

}  // namespace surfel::model
