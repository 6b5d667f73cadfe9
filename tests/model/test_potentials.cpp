// SPDX-License-Identifier: GPL-3.0-or-later
// The potentials of paper eq. 2-8: analytic forces and torques against
// finite differences of the energy, invariants, and the known zero sets.
#include "test_util.h"

#include "model/pair_kernel.h"
#include "model/scenes/generators.h"

#include <QtTest>
#include <cmath>
#include <numbers>

using namespace surfel::model;
using namespace surfel::test;

namespace {

struct Case {
    const char* name;
    SpacingKind spacing;
    bool anisotropic;
    double unoriented;
    int terms;   // bit mask: 1 LJ, 2 P, 4 N, 8 C
    double orientCutoff = 0;   // (r0) 0: orientation terms reach the cutoff
    double hot = 0;            // share of particles in the melting range
};

Params randomParams(std::mt19937_64& rng, const Case& c) {
    std::uniform_real_distribution<double> u(0, 1);
    Params p;
    p.spacing = c.spacing;
    p.anisotropic = c.anisotropic;
    p.r0 = 0.5 + 1.5 * u(rng);
    p.epsilon = 0.5 + 1.5 * u(rng);
    p.psiK = 0.5 + 1.5 * u(rng);
    p.psiA = 0.7 + 0.8 * u(rng);
    p.psiB = p.psiA * (0.3 + 0.6 * u(rng));
    p.alphaLJ = c.terms & 1 ? 0.2 + 1.8 * u(rng) : 0;
    p.alphaP = c.terms & 2 ? 0.2 + 1.8 * u(rng) : 0;
    p.alphaN = c.terms & 4 ? 0.2 + 1.8 * u(rng) : 0;
    p.alphaC = c.terms & 8 ? 0.2 + 1.8 * u(rng) : 0;
    p.orientCutoff = c.orientCutoff;
    return p;
}

}  // namespace

class TestPotentials : public QObject {
    Q_OBJECT
private slots:
    void gradientsMatchFiniteDifferences_data();
    void gradientsMatchFiniteDifferences();
    void internalForcesAndMomentumBalance();
    void lennardJonesLandmarks();
    void morseMinimum();
    void zeroSets();
    void fastExpIsAccurate();
    void zeroWeightsSkipOrientation();
    void floatKernelAgreesToSinglePrecision();
    void aCarriedPieceHasNoForcesWithTheRest();

private:
    const Case* m_cases = nullptr;
};

void TestPotentials::gradientsMatchFiniteDifferences_data() {
    QTest::addColumn<int>("index");
    static const Case cases[] = {
        {"all terms, isotropic psi, LJ", SpacingKind::LennardJones, false, 0, 15},
        {"all terms, anisotropic psi, LJ", SpacingKind::LennardJones, true, 0, 15},
        {"all terms, anisotropic psi, Morse", SpacingKind::Morse, true, 0, 15},
        {"all terms, anisotropic, 30% unoriented", SpacingKind::LennardJones, true, 0.3, 15},
        {"spacing only (LJ)", SpacingKind::LennardJones, true, 0, 1},
        {"spacing only (Morse)", SpacingKind::Morse, true, 0, 1},
        {"co-planarity only", SpacingKind::LennardJones, true, 0, 2},
        {"co-normality only", SpacingKind::LennardJones, true, 0, 4},
        {"co-circularity only", SpacingKind::LennardJones, true, 0, 8},
        {"co-planarity only, isotropic", SpacingKind::LennardJones, false, 0, 2},
        {"all terms, orientation cutoff 1.5 r0", SpacingKind::LennardJones, true, 0.2, 15, 1.5},
        {"all terms, half the particles melting", SpacingKind::LennardJones, true, 0.2, 15, 0, 0.5},
        {"Morse, melting, orientation cutoff", SpacingKind::Morse, true, 0, 15, 1.3, 0.5},
    };
    for (int i = 0; i < int(std::size(cases)); ++i) QTest::newRow(cases[i].name) << i;
    m_cases = cases;
}

void TestPotentials::gradientsMatchFiniteDifferences() {
    QFETCH(int, index);
    const Case& c = m_cases[index];
    std::mt19937_64 rng(1234 + index);
    double worstF = 0, worstT = 0;
    for (int trial = 0; trial < 150; ++trial) {
        const Params p = randomParams(rng, c);
        QVERIFY(p.problems().empty());
        ForceField ff;
        ff.setParams(p);
        const ParticleSet s = randomCluster(rng, p.r0, c.unoriented, c.hot);
        ForceResult an;
        ff.evaluateBruteForce({s.p, s.q, s.flags, &s.heat}, an);
        std::vector<Vec3> fdF, fdT;
        finiteDifferences(ff, s, 2e-4 * p.r0, fdF, fdT);
        // round-off floor: energies of order 1 differenced at h ~ 1e-4
        worstF = std::max(worstF, normwiseError(an.f, fdF, 1e-6));
        worstT = std::max(worstT, normwiseError(an.t, fdT, 1e-6));
    }
    qInfo("worst normwise error: force %.2e, torque %.2e", worstF, worstT);
    QVERIFY2(worstF <= 1e-6, qPrintable(QString("force error %1").arg(worstF)));
    QVERIFY2(worstT <= 1e-6, qPrintable(QString("torque error %1").arg(worstT)));
}

void TestPotentials::internalForcesAndMomentumBalance() {
    std::mt19937_64 rng(7);
    const Case all{"", SpacingKind::LennardJones, true, 0.2, 15};
    for (int trial = 0; trial < 200; ++trial) {
        ForceField ff;
        ff.setParams(randomParams(rng, all));
        const ParticleSet s = randomCluster(rng, ff.params().r0, all.unoriented);
        ForceResult r;
        ff.evaluateBruteForce({s.p, s.q, s.flags}, r);
        Vec3 sumF = Vec3::Zero(), sumL = Vec3::Zero();
        double scale = 1e-300;
        for (int i = 0; i < s.size(); ++i) {
            sumF += r.f[i];
            sumL += r.t[i] + s.p[i].cross(r.f[i]);
            scale = std::max({scale, r.f[i].norm(), r.t[i].norm(), s.p[i].cross(r.f[i]).norm()});
        }
        QVERIFY2(sumF.norm() <= 1e-13 * scale, qPrintable(QString("sum F %1").arg(sumF.norm() / scale)));
        QVERIFY2(sumL.norm() <= 1e-13 * scale, qPrintable(QString("sum L %1").arg(sumL.norm() / scale)));
    }
}

void TestPotentials::lennardJonesLandmarks() {
    Params p;
    p.r0 = 1.3;
    p.epsilon = 0.7;
    const KernelConstants k = KernelConstants::from(p);
    auto phi = [&](double r) { double e, g; spacingPotential(k, r * r, r, e, g); return e; };
    auto dphi = [&](double r) { double e, g; spacingPotential(k, r * r, r, e, g); return g * r; };
    QVERIFY(std::abs(phi(p.r0) + p.epsilon) < 1e-14);
    QVERIFY(std::abs(dphi(p.r0)) < 1e-13);
    QVERIFY(std::abs(phi(std::pow(2.0, -1.0 / 6) * p.r0)) < 1e-13);   // zero crossing
    // strongest attraction at (13/7)^(1/6) r0: phi'' = 0 there
    const double rs = std::pow(13.0 / 7, 1.0 / 6) * p.r0, h = 1e-5;
    QVERIFY(std::abs(dphi(rs + h) - dphi(rs - h)) / (2 * h) < 1e-6);
    // stiffness n m eps / r0^2
    QVERIFY(std::abs((dphi(p.r0 + h) - dphi(p.r0 - h)) / (2 * h) - 72 * p.epsilon / (p.r0 * p.r0)) < 1e-4);
    // the cap continues the curve C2 and keeps the wall finite and repulsive
    const double cap = p.ljCap * p.r0, d = 1e-6, tiny = 1e-11 * cap;
    QVERIFY(std::abs(phi(cap - tiny) - phi(cap + tiny)) < 1e-8 * std::abs(phi(cap)));
    QVERIFY(std::abs(dphi(cap - tiny) - dphi(cap + tiny)) < 1e-8 * std::abs(dphi(cap)));
    const double curvBelow = (dphi(cap - d) - dphi(cap - 3 * d)) / (2 * d);
    const double curvAbove = (dphi(cap + 3 * d) - dphi(cap + d)) / (2 * d);
    QVERIFY(std::abs(curvBelow - curvAbove) < 1e-3 * std::abs(curvAbove));
    QVERIFY(std::isfinite(dphi(1e-6)) && dphi(0.3 * p.r0) < dphi(cap) && dphi(cap) < 0);
    // odd exponents take the other branch
    Params odd = p;
    odd.ljN = 9;
    odd.ljM = 3;
    const KernelConstants ko = KernelConstants::from(odd);
    double e, g;
    spacingPotential(ko, p.r0 * p.r0, p.r0, e, g);
    QVERIFY(std::abs(e + p.epsilon) < 1e-14 && std::abs(g) < 1e-13);
}

void TestPotentials::morseMinimum() {
    Params p;
    p.spacing = SpacingKind::Morse;
    p.r0 = 0.8;
    const KernelConstants k = KernelConstants::from(p);
    double e, g;
    spacingPotential(k, p.r0 * p.r0, p.r0, e, g);
    QVERIFY(std::abs(e + p.epsilon) < 1e-14 && std::abs(g) < 1e-13);
    spacingPotential(k, 0, 0.0 + 1e-300, e, g);
    QVERIFY(std::isfinite(e));   // finite at the origin, unlike LJ
}

// Fig. 3 of the paper: the configurations each potential is zero on.
void TestPotentials::zeroSets() {
    auto orientationEnergy = [](const World& w, double aP, double aN, double aC) {
        Params p = w.params();
        p.alphaLJ = 0;
        p.alphaP = aP;
        p.alphaN = aN;
        p.alphaC = aC;
        ForceField ff;
        ff.setParams(p);
        return energyOf(ff, w.particles());
    };
    const World sheet = scenes::hexSheet(100);
    QCOMPARE(orientationEnergy(sheet, 1, 1, 1), 0.0);
    const World sphere = scenes::sphere(300);
    QVERIFY(orientationEnergy(sphere, 0, 0, 1) < 1e-12);   // co-circularity exactly zero on a sphere
    QVERIFY(orientationEnergy(sphere, 1, 0, 0) > 1);       // the bending terms are not
    QVERIFY(orientationEnergy(sphere, 0, 1, 0) > 1);
    const World cyl = scenes::cylinder(300);
    QVERIFY(orientationEnergy(cyl, 0, 0, 1) < 1e-12);      // and on a cylinder
    // mirror-image normals across the bisecting plane of the chord
    ParticleSet pair;
    ParticleInit a, b;
    a.p = Vec3(-0.5, 0, 0);
    b.p = Vec3(0.5, 0, 0);
    a.q = frameFromNormal(Vec3(-0.3, 0.2, 1));
    b.q = frameFromNormal(Vec3(0.3, 0.2, 1));
    pair.add(a);
    pair.add(b);
    Params p;
    p.alphaLJ = p.alphaP = p.alphaN = 0;
    p.alphaC = 1;
    ForceField ff;
    ff.setParams(p);
    QVERIFY(std::abs(energyOf(ff, pair)) < 1e-15);
}

void TestPotentials::fastExpIsAccurate() {
    double worst = 0;
    for (double x = -700; x <= 700; x += 0.0137) {
        const double ref = std::exp(x);
        worst = std::max(worst, std::abs(fastExp(x) - ref) / ref);
    }
    qInfo("fastExp worst relative error %.2e", worst);
    QVERIFY(worst < 1e-15);
    QCOMPARE(fastExp(-800.0), 0.0);
    float worstF = 0;
    for (float x = -80; x <= 80; x += 0.0137f) {
        const double ref = std::exp(double(x));
        worstF = std::max(worstF, float(std::abs(fastExp(x) - ref) / ref));
    }
    qInfo("fastExp(float) worst relative error %.2e", worstF);
    QVERIFY(worstF < 3e-7);
    QCOMPARE(fastExp(-90.f), 0.f);
}

// The float kernel (pairs in float from the double difference of positions,
// summed in double) agrees with the double kernel to single precision on a
// perturbed sheet with every term on, and settles to the same flat
// equilibrium: its rounding is far below the solver's balance threshold.
void TestPotentials::floatKernelAgreesToSinglePrecision() {
    Params p;
    p.alphaC = 0.5;
    p.threads = 1;
    p.dt = 0.07;   // seven times the default step, below the sheet's limit of 0.09: it settles sooner
    World dbl = scenes::perturbedSheet(400, p);
    scenes::perturb(dbl, 0.05, 5);
    World flt = dbl;
    p.floatKernel = true;
    QVERIFY(flt.setParams(p).empty());
    ForceResult a, b;
    dbl.forces(a);
    flt.forces(b);
    double fMax = 0, df = 0, dt = 0;
    for (int i = 0; i < 400; ++i) {
        fMax = std::max(fMax, a.f[i].norm());
        df = std::max(df, (a.f[i] - b.f[i]).norm());
        dt = std::max(dt, (a.t[i] - b.t[i]).norm());
    }
    qInfo("float kernel: force error %.2e of the largest force, torque %.2e, energy %.2e", df / fMax, dt / fMax,
          std::abs(a.energy - b.energy) / std::abs(a.energy));
    QVERIFY(df < 1e-5 * fMax);
    QVERIFY(dt < 1e-5 * fMax);
    QVERIFY(std::abs(a.energy - b.energy) < 1e-6 * std::abs(a.energy));
    QVERIFY(df > 0);   // it did run in float
    Params implicit = p;
    implicit.integrator = IntegratorKind::ImplicitEuler;
    QVERIFY(!implicit.problems().empty());   // its force differences drown in float rounding
    for (World* w : {&dbl, &flt}) {
        StepResult s;
        for (int k = 0; k < 20000 && !(s.maxForce > 0 && s.maxForce < 1e-4); ++k) s = w->step();
        QVERIFY2(s.maxForce < 1e-4, qPrintable(QString("max force %1").arg(s.maxForce)));
    }
    const double planeD = surfel::test::planeRms(dbl.particles().p), planeF = surfel::test::planeRms(flt.particles().p);
    double moved = 0;   // RMS distance between the two equilibria, particle by particle
    for (int i = 0; i < 400; ++i) {
        const int j = flt.particles().indexOf(dbl.particles().id[i]);
        moved += (dbl.particles().p[i] - flt.particles().p[j]).squaredNorm();
    }
    moved = std::sqrt(moved / 400);
    qInfo("settled: energy %.10g and %.10g, plane RMS %.2e and %.2e, %.1e r0 apart", dbl.potentialEnergy(),
          flt.potentialEnergy(), planeD, planeF, moved);
    QVERIFY(std::abs(dbl.potentialEnergy() - flt.potentialEnergy()) < 1e-6 * std::abs(dbl.potentialEnergy()));
    QVERIFY(std::abs(planeF - planeD) < 0.01 * planeD);
    QVERIFY(moved < 1e-5);
}

// A piece carried by a tool (ParticleFlag::Carried) has no forces with the
// particles that are not carried: two clusters laid over each other give
// each the forces and energy it has alone, by the neighbour list and by the
// brute-force reference, and a cluster's own pairs still count.
void TestPotentials::aCarriedPieceHasNoForcesWithTheRest() {
    std::mt19937_64 rng(7);
    ParticleSet a = scenes::hexSheet(60).particles(), b = scenes::hexSheet(40).particles();
    for (int i = 0; i < b.size(); i += 3) b.q[i] = randomRotation(rng);   // forces and torques of every term
    for (int i = 0; i < a.size(); i += 5) a.flags[i] |= ParticleFlag::Unoriented;
    auto forces = [](const ParticleSet& s, bool brute) {
        ForceField ff;
        ff.setParams(Params());
        ff.setBruteForce(brute);
        ForceResult out;
        ff.evaluate({s.p, s.q, s.flags}, out);
        return out;
    };
    ParticleSet both = a;
    for (int i = 0; i < b.size(); ++i) {
        ParticleInit init = b.get(i);
        init.p += Vec3(0.37, 0.21, 0.05);   // overlapping a
        init.flags |= ParticleFlag::Carried;
        both.add(init);
    }
    ParticleSet shifted = b;
    for (Vec3& x : shifted.p) x += Vec3(0.37, 0.21, 0.05);
    const ForceResult fa = forces(a, false), fb = forces(shifted, false);
    for (bool brute : {false, true}) {
        const ForceResult f = forces(both, brute);
        QVERIFY(std::abs(f.energy - (fa.energy + fb.energy)) <= 1e-9 * (std::abs(fa.energy) + std::abs(fb.energy)));
        for (int i = 0; i < both.size(); ++i) {
            const ForceResult& alone = i < a.size() ? fa : fb;
            const int k = i < a.size() ? i : i - a.size();
            QVERIFY((f.f[i] - alone.f[k]).norm() <= 1e-9 * (1 + alone.f[k].norm()));
            QVERIFY((f.t[i] - alone.t[k]).norm() <= 1e-9 * (1 + alone.t[k].norm()));
        }
    }
    // not vacuous: uncarried, the overlapping clusters push each other hard
    ParticleSet mixed = both;
    for (std::uint8_t& fl : mixed.flags) fl &= ~ParticleFlag::Carried;
    QVERIFY(std::abs(forces(mixed, false).energy - (fa.energy + fb.energy)) > 1);
}

void TestPotentials::zeroWeightsSkipOrientation() {
    Params p;
    p.alphaP = p.alphaN = p.alphaC = 0;
    QVERIFY(!KernelConstants::from(p).orientation);
    p.alphaN = 0.1;
    QVERIFY(KernelConstants::from(p).orientation);
}

QTEST_GUILESS_MAIN(TestPotentials)
#include "test_potentials.moc"
