// SPDX-License-Identifier: GPL-3.0-or-later
// The neighbour list and the parallel force pass: equal to the O(N^2)
// evaluation, rebuilt exactly when needed, independent of the thread count.
#include "test_util.h"

#include "model/scenes/generators.h"

#include <QtTest>

using namespace surfel::model;
using namespace surfel::test;

namespace {

/// A sheet with in-plane and out-of-plane noise and tilted frames.
World noisySheet(int count, unsigned seed, double noise = 0.1) {
    World w = scenes::hexSheet(count);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    ParticleSet& s = w.particles();
    for (int i = 0; i < s.size(); ++i) {
        s.p[i] += noise * Vec3(u(rng), u(rng), 2 * u(rng));
        s.q[i] = rotateBy(s.q[i], 0.3 * Vec3(u(rng), u(rng), u(rng)));
    }
    w.touch();
    return w;
}

double maxNorm(const std::vector<Vec3>& v) {
    double m = 0;
    for (const Vec3& x : v) m = std::max(m, x.norm());
    return m;
}

}  // namespace

class TestNeighbours : public QObject {
    Q_OBJECT
private slots:
    void listEqualsBruteForce_data();
    void listEqualsBruteForce();
    void rebuildsOnlyPastHalfSkin();
    void blocksTouchOnlyTheirNeighbour();
    void listIndependentOfThreadCount();
    void resultsIndependentOfThreadCount();
    void chunkedKernelIsTheScalarOne_data();
    void chunkedKernelIsTheScalarOne();
    void emptyWorldsStepAndFindWhatIsAdded();
};

void TestNeighbours::listEqualsBruteForce_data() {
    QTest::addColumn<QString>("shape");
    QTest::newRow("noisy sheet") << "sheet";
    QTest::newRow("sphere") << "sphere";
    QTest::newRow("torus") << "torus";
    QTest::newRow("sheet with unoriented") << "crease";
}

void TestNeighbours::listEqualsBruteForce() {
    QFETCH(QString, shape);
    World w;
    if (shape == "sheet" || shape == "crease") w = noisySheet(900, 3);
    else scenes::byName(shape.toStdString(), 900, 1.0, w);
    if (shape == "crease")
        for (int i = 0; i < w.particles().size(); i += 3) w.particles().flags[i] |= ParticleFlag::Unoriented;
    Params p = w.params();
    p.alphaC = 0.5;   // every term on
    p.alphaP = p.alphaN = 0.7;
    w.setParams(p);
    const ParticleSet& s = w.particles();
    ForceResult list, brute;
    w.forceField().evaluate({s.p, s.q, s.flags}, list);
    w.forceField().evaluateBruteForce({s.p, s.q, s.flags}, brute);
    const double scale = std::max(maxNorm(brute.f), maxNorm(brute.t));
    double worst = 0;
    for (int i = 0; i < s.size(); ++i)
        worst = std::max({worst, (list.f[i] - brute.f[i]).norm(), (list.t[i] - brute.t[i]).norm()});
    QVERIFY2(worst <= 1e-12 * scale, qPrintable(QString("difference %1 of %2").arg(worst).arg(scale)));
    QVERIFY(std::abs(list.energy - brute.energy) <= 1e-12 * std::abs(brute.energy));
}

void TestNeighbours::rebuildsOnlyPastHalfSkin() {
    World w = noisySheet(400, 5);
    ForceField& ff = w.forceField();
    ParticleSet& s = w.particles();
    ForceResult r;
    ff.evaluate({s.p, s.q, s.flags}, r);
    const int builds = ff.list().builds();
    const double halfSkin = 0.5 * w.params().skin * w.params().r0;
    s.p[17].x() += 0.9 * halfSkin;
    ff.evaluate({s.p, s.q, s.flags}, r);
    QCOMPARE(ff.list().builds(), builds);
    // still exact without a rebuild: the skin covers the motion
    ForceResult brute;
    ff.evaluateBruteForce({s.p, s.q, s.flags}, brute);
    QVERIFY(normwiseError(r.f, brute.f) < 1e-12);
    s.p[17].x() += 0.2 * halfSkin;
    ff.evaluate({s.p, s.q, s.flags}, r);
    QCOMPARE(ff.list().builds(), builds + 1);
}

// The lock-free parallel pass relies on this: pairs owned by block b only
// write to blocks b and b + 1.
void TestNeighbours::blocksTouchOnlyTheirNeighbour() {
    World w = scenes::sphere(5000);
    ForceField& ff = w.forceField();
    ff.rebuild(w.particles().p);
    const NeighbourList& l = ff.list();
    QVERIFY(l.blockCount() > 8);
    std::vector<int> blockOf(w.particles().size(), -1);
    for (int b = 0; b < l.blockCount(); ++b)
        for (int k = l.blockBegin()[b]; k < l.blockBegin()[b + 1]; ++k) blockOf[l.order()[k]] = b;
    for (int b = 0; b < l.blockCount(); ++b)
        for (int k = l.blockBegin()[b]; k < l.blockBegin()[b + 1]; ++k)
            for (int e = l.offset()[k]; e < l.offset()[k + 1]; ++e) {
                const int bj = blockOf[l.partner()[e]];
                QVERIFY(bj == b || bj == b + 1);
            }
}

// The cells' pairs are searched in runs of cells, one per thread, and joined
// in order: the same list for any count, uneven splits included.
void TestNeighbours::listIndependentOfThreadCount() {
    const World w = noisySheet(5000, 13);
    NeighbourList one;
    one.build(w.particles().p, 2.8, 64, 1);
    QVERIFY(one.pairCount() > 10 * std::size_t(w.particles().size()));
    for (int threads : {2, 3, 7, 1000}) {
        NeighbourList other;
        other.build(w.particles().p, 2.8, 64, threads);
        QCOMPARE(other.order(), one.order());
        QCOMPARE(other.offset(), one.offset());
        QCOMPARE(other.partner(), one.partner());
        QCOMPARE(other.blockBegin(), one.blockBegin());
    }
}

// Any thread count, not only the machine's: 2 and 4 split the slabs evenly,
// 3 and 7 unevenly, and 3, 4 and 7 oversubscribe a 2-core machine.
void TestNeighbours::resultsIndependentOfThreadCount() {
    const World start = noisySheet(6000, 11);
    auto stepped = [&](int threads) {
        World w = start;
        Params p = w.params();
        p.threads = threads;
        w.setParams(p);
        for (int step = 0; step < 60; ++step)
            if (!w.step().ok) return World();
        // the list is rebuilt (and the particles reordered) within the run
        qInfo("%d threads: %d neighbour list builds in 60 steps", threads, w.forceField().list().builds());
        return w;
    };
    const World one = stepped(1);
    QCOMPARE(one.particles().size(), start.particles().size());
    for (int threads : {2, 3, 4, 7}) {
        const World other = stepped(threads);
        const ParticleSet &a = one.particles(), &b = other.particles();
        QCOMPARE(a.id, b.id);
        for (int i = 0; i < a.size(); ++i) {
            QVERIFY2(a.p[i] == b.p[i], qPrintable(QString("%1 threads: position %2 differs").arg(threads).arg(i)));
            QVERIFY2(a.q[i].coeffs() == b.q[i].coeffs(),
                     qPrintable(QString("%1 threads: frame %2 differs").arg(threads).arg(i)));
        }
        QCOMPARE(one.lastStep().potential, other.lastStep().potential);
    }
}

void TestNeighbours::chunkedKernelIsTheScalarOne_data() {
    QTest::addColumn<QString>("variant");
    for (const char* v : {"full model", "spacing only", "squeezed", "isotropic psi", "crease particles", "sleepers",
                          "carried", "heat", "spacing factors", "everything"})
        QTest::newRow(v) << v;
}

// The chunked kernel (pair_batch.h) must give the scalar kernel's forces,
// torques and energy to the bit, in every pass it covers: it replaces it.
void TestNeighbours::chunkedKernelIsTheScalarOne() {
    QFETCH(QString, variant);
    const bool all = variant == "everything";
    World w = noisySheet(3000, 7, variant == "squeezed" ? 0.35 : 0.1);
    Params p = w.params();
    p.alphaC = 0.5;
    p.alphaP = p.alphaN = 0.7;
    if (variant == "spacing only") p.alphaP = p.alphaN = p.alphaC = 0;
    if (variant == "isotropic psi") p.anisotropic = false;
    w.setParams(p);
    ParticleSet& s = w.particles();
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<double> heat(s.size(), 0), scale(s.size(), 1);
    for (int i = 0; i < s.size(); ++i) {
        if ((variant == "crease particles" || all) && i % 5 == 0) s.flags[i] |= ParticleFlag::Unoriented;
        if ((variant == "sleepers" || all) && u(rng) < 0.6) s.flags[i] |= ParticleFlag::Asleep;
        if ((variant == "carried" || all) && s.p[i].x() > 0) s.flags[i] |= ParticleFlag::Carried;
        heat[i] = 2 * p.meltFull * u(rng);
        scale[i] = 0.7 + 0.6 * u(rng);
    }
    if (variant == "sleepers" || all) {
        p.sleeping = true;
        w.setParams(p);
    }
    // one coincident pair: both kernels leave it out
    s.p[1] = s.p[0];
    ConfigView c{s.p, s.q, s.flags};
    if (variant == "heat" || all) c.heat = &heat;
    if (variant == "spacing factors" || all) {
        c.scale = &scale;
        w.forceField().setListScale(1.3);
    }
    ForceField& ff = w.forceField();
    ForceResult chunked, scalar;
    ff.setChunked(true);
    ff.evaluate(c, chunked);
    ff.setChunked(false);
    ff.evaluate(c, scalar);
    QVERIFY(std::abs(scalar.energy) > 0);
    int differ = 0;
    for (int i = 0; i < s.size(); ++i) differ += chunked.f[i] != scalar.f[i] || chunked.t[i] != scalar.t[i];
    QVERIFY2(differ == 0, qPrintable(QString("%1 of %2 particles differ").arg(differ).arg(s.size())));
    QCOMPARE(chunked.energy, scalar.energy);
}

// A world evaluated and stepped empty, then given particles, then emptied again: the
// list is built for what is added (the pair repels), with every integrator
// and two threads (an empty world's positions have no storage at all).
void TestNeighbours::emptyWorldsStepAndFindWhatIsAdded() {
    for (IntegratorKind kind : kIntegrators) {
        Params p;
        p.integrator = kind;
        p.threads = 2;
        World w(p);
        QCOMPARE(w.potentialEnergy(), 0.0);   // evaluated before any step (as `info` does)
        for (int k = 0; k < 3; ++k) QVERIFY(w.step().ok);
        ParticleInit a, b;
        b.p = Vec3(0.9, 0, 0);
        const ParticleId ia = w.add(a), ib = w.add(b);
        for (int k = 0; k < 20; ++k) QVERIFY(w.step().ok);
        const ParticleSet& s = w.particles();
        const double apart = (s.p[s.indexOf(ib)] - s.p[s.indexOf(ia)]).norm();
        QVERIFY2(apart > 0.95, qPrintable(QString("%1: %2 r0 apart").arg(toString(kind)).arg(apart)));
        w.remove(ia);
        w.remove(ib);
        for (int k = 0; k < 3; ++k) QVERIFY(w.step().ok);
        QCOMPARE(w.particles().size(), 0);
    }
}

QTEST_GUILESS_MAIN(TestNeighbours)
#include "test_neighbours.moc"
