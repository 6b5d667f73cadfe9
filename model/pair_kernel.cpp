// SPDX-License-Identifier: GPL-3.0-or-later
#include "pair_kernel.h"

namespace surfel::model {

Exp2Table::Exp2Table() {
    for (int j = 0; j < 64; ++j) v[j] = std::exp2(j / 64.0);
}
const Exp2Table kExp2Table;

Exp2TableF::Exp2TableF() {
    for (int j = 0; j < 64; ++j) v[j] = float(std::exp2(j / 64.0));
}
const Exp2TableF kExp2TableF;

template <>
KernelConstants KernelConstants::from(const Params& p) {
    KernelConstants k;
    k.spacing = p.spacing;
    k.r0 = p.r0;
    k.eps = p.epsilon;
    k.n = p.ljN;
    k.m = p.ljM;
    k.ljScale = p.epsilon / double(p.ljN - p.ljM);
    k.morseAlpha = p.morseAlpha / p.r0;
    k.aLJ = p.alphaLJ;   // phi is in epsilon already
    // the orientation terms in epsilon, planarity and co-circularity of r / r0
    // (eq. 4 and 6 square a length): the same weights hold at any scale
    const double perArea = p.epsilon / (p.r0 * p.r0);
    k.aP = p.alphaP * perArea;
    k.aN = p.alphaN * p.epsilon;
    k.aC = p.alphaC * perArea;
    k.orientation = p.alphaP != 0 || p.alphaN != 0 || p.alphaC != 0;
    k.K = p.psiK;
    const double a = p.psiA * p.r0, b = p.psiB * p.r0;
    k.invA2 = 1 / (a * a);
    k.c = p.anisotropic ? 1 / (b * b) - 1 / (a * a) : 0.0;
    k.rc = p.cutoff * p.r0;
    k.rs = p.cutoffStart * p.r0;
    k.rc2 = k.rc * k.rc;
    if (p.orientCutoff > 0 && p.orientCutoff < p.cutoff) {
        k.orientTaper = true;
        k.orc = p.orientCutoff * p.r0;
        k.ors = 0.8 * k.orc;
        k.orc2 = k.orc * k.orc;
    }
    // value and slope of the LJ curve at the cap, for the linear continuation
    k.capR = 0;
    const double cap = p.ljCap * p.r0;
    double dphiOverRho = 0;
    spacingPotential(k, cap * cap, cap, k.capPhi, dphiOverRho);
    k.capDphi = dphiOverRho * cap;
    // phi'' of the LJ curve at the cap: eps n m / (n - m) (n+1) x^n - (m+1) x^m) / r^2
    const double x = p.r0 / cap;
    k.capDdphi = k.ljScale * k.n * k.m / (cap * cap) *
                 ((k.n + 1) * ipow(x, k.n) - (k.m + 1) * ipow(x, k.m));
    k.capR = cap;
    return k;
}

}  // namespace surfel::model
