// SPDX-License-Identifier: GPL-3.0-or-later
// Integrators: frame updates, energy behaviour with and without damping,
// where explicit Euler fails, pinning, external forces, the divergence guard.
#include "test_util.h"

#include "model/scenes/generators.h"

#include <QtTest>

using namespace surfel::model;
using namespace surfel::test;

namespace {

/// The note's check-6 patch: 37 particles of a hexagonal sheet (a hexagon
/// of radius 3), frames turned by up to 0.3 rad, positions perturbed.
World perturbedPatch(IntegratorKind kind, bool damped, unsigned seed = 1) {
    Params p;
    p.integrator = kind;
    p.alphaP = p.alphaN = 1;
    p.alphaC = 0;
    if (!damped) p.dampingV = p.dampingW = 0;
    World w(p);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    const double h = std::sqrt(3.0) / 2;
    for (int r = -3; r <= 3; ++r)
        for (int c = -3; c <= 3; ++c) {
            if (std::abs(r) + std::abs(c) + std::abs(-r - c) > 6) continue;   // axial hexagon
            ParticleInit init;
            init.p = Vec3(c + 0.5 * r, h * r, 0) + Vec3(0.05 * u(rng), 0.05 * u(rng), 0.15 * u(rng));
            init.q = rotateBy(Quat::Identity(), 0.3 / std::sqrt(3.0) * Vec3(u(rng), u(rng), u(rng)));
            w.particles().add(init);
        }
    w.touch();
    return w;
}

struct EnergyTrace {
    std::vector<double> e;
    double min() const { return *std::min_element(e.begin(), e.end()); }
    double max() const { return *std::max_element(e.begin(), e.end()); }
    double mean(std::size_t from, std::size_t to) const {
        double s = 0;
        for (std::size_t i = from; i < to; ++i) s += e[i];
        return s / double(to - from);
    }
};

EnergyTrace run(World& w, int steps, int every = 1) {
    EnergyTrace t;
    t.e.push_back(w.totalEnergy());
    for (int s = 1; s <= steps; ++s) {
        if (!w.step().ok) break;
        if (s % every == 0) t.e.push_back(w.totalEnergy());
    }
    return t;
}

}  // namespace

class TestIntegrators : public QObject {
    Q_OBJECT
private slots:
    void quaternionUpdateComposes();
    void symplecticEnergyStaysInBand_data();
    void symplecticEnergyStaysInBand();
    void explicitEulerGainsEnergy();
    void dampedEnergyDecreasesMonotonically_data();
    void dampedEnergyDecreasesMonotonically();
    void pinnedParticlesStay();
    void gravityAndSprings();
    void implicitEulerIsBackwardEulerOnASpring();
    void divergenceIsRolledBack();
};

void TestIntegrators::quaternionUpdateComposes() {
    const Vec3 omega(0.3, -1.1, 0.7);
    const double dt = 0.001;
    const Quat q0 = Quat(0.2, 0.5, -0.1, 0.8).normalized();
    Quat q = q0;
    for (int i = 0; i < 1000; ++i) q = rotateBy(q, dt * omega);
    const Quat ref = rotateBy(q0, 1000 * dt * omega);   // rotations about one axis compose
    QVERIFY((q.coeffs() - ref.coeffs()).norm() < 1e-13 || (q.coeffs() + ref.coeffs()).norm() < 1e-13);
    // first order: n <- n + dt omega x n
    const Vec3 n0 = q0 * Vec3::UnitZ();
    const Vec3 n1 = rotateBy(q0, 1e-6 * omega) * Vec3::UnitZ();
    QVERIFY(((n1 - n0) / 1e-6 - omega.cross(n0)).norm() < 1e-5);
    QVERIFY(std::abs(rotateBy(q0, Vec3(2, 1, 0)).norm() - 1) < 1e-15);   // large angles too
}

void TestIntegrators::symplecticEnergyStaysInBand_data() {
    QTest::addColumn<int>("kind");
    QTest::addColumn<double>("maxBand");
    QTest::addColumn<double>("maxDrift");
    // bounds twice the measured band and drift (of |E0|): symplectic Euler
    // 3.5e-3 and 1.2e-7, velocity Verlet 3.8e-4 and 1.2e-5 (second order:
    // a band ten times narrower), RK4 1.9e-4 and 1.7e-4 (not symplectic: its
    // error is a slow loss, so its drift is near its band)
    QTest::newRow("symplectic Euler") << int(IntegratorKind::SymplecticEuler) << 7e-3 << 2.5e-7;
    QTest::newRow("velocity Verlet") << int(IntegratorKind::VelocityVerlet) << 7.5e-4 << 2.5e-5;
    QTest::newRow("RK4") << int(IntegratorKind::RK4) << 4e-4 << 3.5e-4;
}

// Without damping the energy of a symplectic method oscillates in a band of
// width O(dt) and does not drift.
void TestIntegrators::symplecticEnergyStaysInBand() {
    QFETCH(int, kind);
    QFETCH(double, maxBand);
    QFETCH(double, maxDrift);
    World w = perturbedPatch(IntegratorKind(kind), false);
    const EnergyTrace t = run(w, 10000, 10);
    QCOMPARE(int(t.e.size()), 1001);
    const double scale = std::abs(t.e.front());
    const double band = (t.max() - t.min()) / scale;
    const double drift = std::abs(t.mean(900, 1001) - t.mean(0, 100)) / scale;
    qInfo("energy band %.2e, drift %.2e of |E0| = %.3f", band, drift, scale);
    QVERIFY2(band < maxBand, qPrintable(QString("band %1").arg(band)));
    QVERIFY2(drift < maxDrift, qPrintable(QString("drift %1").arg(drift)));
}

// Where the paper's method fails: undamped forward Euler pumps energy into
// the oscillating bonds.
void TestIntegrators::explicitEulerGainsEnergy() {
    World euler = perturbedPatch(IntegratorKind::ExplicitEuler, false);
    World sympl = perturbedPatch(IntegratorKind::SymplecticEuler, false);
    const EnergyTrace te = run(euler, 3000, 10), ts = run(sympl, 3000, 10);
    const double scale = std::abs(ts.e.front());
    const double gainEuler = (te.mean(280, te.e.size()) - te.e.front()) / scale;
    const double bandSympl = (ts.max() - ts.min()) / scale;
    qInfo("explicit Euler energy gain %.2e vs symplectic band %.2e", gainEuler, bandSympl);
    QVERIFY(gainEuler > 10 * bandSympl);
    // measured 2.65 |E0| in 3,000 steps: at least half of that
    QVERIFY(gainEuler > 1.3);
}

void TestIntegrators::dampedEnergyDecreasesMonotonically_data() {
    QTest::addColumn<int>("kind");
    QTest::addColumn<int>("seeds");
    QTest::newRow("symplectic Euler") << int(IntegratorKind::SymplecticEuler) << 5;
    QTest::newRow("velocity Verlet") << int(IntegratorKind::VelocityVerlet) << 5;
    QTest::newRow("implicit Euler") << int(IntegratorKind::ImplicitEuler) << 5;
    // four force evaluations a step: two seeds keep the test's time
    QTest::newRow("RK4") << int(IntegratorKind::RK4) << 2;
}

void TestIntegrators::dampedEnergyDecreasesMonotonically() {
    QFETCH(int, kind);
    QFETCH(int, seeds);
    for (unsigned seed = 1; seed <= unsigned(seeds); ++seed) {
        World w = perturbedPatch(IntegratorKind(kind), true, seed);
        const EnergyTrace t = run(w, 3000);
        double worstRise = 0;
        for (std::size_t i = 1; i < t.e.size(); ++i) worstRise = std::max(worstRise, t.e[i] - t.e[i - 1]);
        worstRise /= std::abs(t.e.front());
        qInfo("seed %u: worst rise %.2e of |E0|, final max force %.2e, plane RMS %.2e", seed, worstRise,
              w.lastStep().maxForce, planeRms(w.particles().p));
        // never rises: what is allowed is the rounding of the energy, a sum
        // of a few hundred terms of |E0| at most (1e-16 each): 1e-14; measured
        // up to 1.3e-15
        QVERIFY2(worstRise <= 1e-14, qPrintable(QString("energy rose by %1 of |E0|").arg(worstRise)));
        // ... down to the minimum: a flat sheet at rest (measured at most
        // 1.8e-12 and 3.2e-8 over the seeds and integrators: twice that)
        QVERIFY(w.lastStep().maxForce < 4e-12);
        QVERIFY(planeRms(w.particles().p) < 7e-8);
    }
}

void TestIntegrators::pinnedParticlesStay() {
    World w = perturbedPatch(IntegratorKind::SymplecticEuler, true);
    w.particles().flags[5] |= ParticleFlag::Fixed;
    const Vec3 p = w.particles().p[5];
    const Quat q = w.particles().q[5];
    const ParticleId id = w.particles().id[5];
    for (int s = 0; s < 200; ++s) QVERIFY(w.step().ok);
    const int i = w.particles().indexOf(id);
    QVERIFY(w.particles().p[i] == p);
    QVERIFY(w.particles().q[i].coeffs() == q.coeffs());
    QVERIFY(w.particles().v[i].isZero());
}

void TestIntegrators::gravityAndSprings() {
    Params p;
    p.dampingV = 0;
    p.gravity = Vec3(0, 0, -9.81);
    p.maxStep = 100;
    World w(p);
    w.add(ParticleInit{});
    for (int s = 0; s < 100; ++s) w.step();
    QVERIFY(std::abs(w.particles().v[0].z() + 9.81 * 100 * p.dt) < 1e-12);
    // a spring holds a particle against gravity at anchor - m g / k
    p.dampingV = 5;
    World h(p);
    const ParticleId id = h.add(ParticleInit{});
    h.springs().push_back({id, Vec3(0, 0, 1), 98.1});
    for (int s = 0; s < 3000; ++s) h.step();
    QVERIFY(std::abs(h.particles().p[0].z() - 0.9) < 1e-9);
}

// On a linear force the linearisation is exact, so the implicit integrator
// must reproduce the backward Euler recurrence, here at a step 50 times
// past the explicit limit of the spring (omega dt = 100).
void TestIntegrators::implicitEulerIsBackwardEulerOnASpring() {
    Params p;
    p.integrator = IntegratorKind::ImplicitEuler;
    p.dampingV = 0.5;
    p.dt = 1;
    p.maxStep = 1e6;
    World w(p);
    const ParticleId id = w.add(ParticleInit{});
    const double k = 1e4, m = 1, h = p.dt;
    w.springs().push_back({id, Vec3(0, 0, 0), k});
    w.particles().p[0] = Vec3(1, -2, 0.5);
    w.touch();
    Vec3 x = w.particles().p[0], v = Vec3::Zero();
    for (int s = 0; s < 20; ++s) {
        QVERIFY(w.step().ok);
        // (m + h beta + h^2 k) v' = m v - h k x,  x' = x + h v'
        v = (m * v - h * k * x) / (m + h * p.dampingV + h * h * k);
        x += h * v;
        QVERIFY2((w.particles().p[0] - x).norm() <= 1e-6 * (1 + x.norm()),
                 qPrintable(QString("step %1: %2 from the recurrence").arg(s).arg((w.particles().p[0] - x).norm())));
    }
    QVERIFY(x.norm() < 1e-3);   // and it decays, where explicit Euler would blow up
}

void TestIntegrators::divergenceIsRolledBack() {
    World w = perturbedPatch(IntegratorKind::SymplecticEuler, true);
    for (int s = 0; s < 10; ++s) QVERIFY(w.step().ok);
    const ParticleSet before = w.particles();
    const std::uint64_t steps = w.stepCount();
    // an absurd spring produces an infinite force
    w.springs().push_back({w.particles().id[0], Vec3(1e300, 0, 0), 1e300});
    const StepResult r = w.step();
    QVERIFY(!r.ok);
    QVERIFY(!r.error.empty());
    QCOMPARE(w.stepCount(), steps);
    QCOMPARE(w.rolledBack(), std::uint64_t(1));
    for (int i = 0; i < before.size(); ++i) {
        QVERIFY(w.particles().p[i] == before.p[i]);
        QVERIFY(w.particles().v[i] == before.v[i]);
    }
    w.springs().clear();
    QVERIFY(w.step().ok);   // and the world goes on
}

QTEST_GUILESS_MAIN(TestIntegrators)
#include "test_integrators.moc"
