// SPDX-License-Identifier: GPL-3.0-or-later
// A scene scaled by any factor steps as the original does: the same
// trajectory up to scale, the same step, the same topology. Lengths are in
// r0, time in tau = r0 sqrt(m / epsilon) and every weight in epsilon of
// r / r0, so nothing but rounding differs between the scales. Checked on a
// perturbed sheet, a sphere and a fitted torus at 1e-3 and 1e3, through the
// guarded run the command line uses (its stability cap must agree too).
// Every figure of the paper also plays its timeline the same at 1e-3 and
// 1e3: solids moved by keys, regions acted on, particles made and deleted.
#include "model/analysis.h"
#include "model/fit.h"
#include "model/guarded_run.h"
#include "model/scenes/figures.h"
#include "model/scenes/generators.h"
#include "model/triangulate.h"
#include "samplers.h"

#include <QtTest>
#include <cmath>

using namespace surfel::model;

namespace {

bool quick() { return qEnvironmentVariableIsSet("SURFEL_QUICK_TESTS"); }

World fittedTorus() {
    surfel::testing::SampleOptions so;
    so.count = 1200;
    FitOptions fo;
    fo.threads = 1;
    const FitResult r = fit(surfel::testing::sample(surfel::testing::torusShape(), so), fo);
    if (r.topology.genus != 1 || r.topology.components != 1) qFatal("the torus fit is not a torus");
    return r.world;
}

struct Run {
    World world;
    RunReport report;
    TopologyReport topology;
};

Run relaxed(World w, int steps) {
    Params p = w.params();
    p.threads = 1;   // the same sums in the same order at every scale
    w.setParams(p);
    Run out{w, {}, {}};
    out.report = runGuarded(out.world, steps);
    out.topology = analyze(triangulate(out.world));
    return out;
}

/// Largest distance between matching particles (by id), over the extent.
double relativeDifference(const World& a, const World& b, double scale) {
    const ParticleSet &pa = a.particles(), &pb = b.particles();
    Eigen::AlignedBox3d box;
    double worst = 0;
    for (int i = 0; i < pa.size(); ++i) {
        box.extend(pa.p[i]);
        const int j = pb.indexOf(pa.id[i]);
        if (j < 0) return INFINITY;
        worst = std::max(worst, (pb.p[j] / scale - pa.p[i]).norm());
    }
    return worst / box.diagonal().norm();
}

struct Played {
    World world;
    TopologyReport topology;
};

/// Plays a figure's timeline on one thread, to its end or to step `until`.
Played played(World w, std::uint64_t until) {
    Params p = w.params();
    p.threads = 1;
    w.setParams(p);
    while (w.playing() && w.timelineClock() < until)
        if (!w.step().ok) qFatal("a figure's step failed");
    Played out{w, analyze(triangulate(w))};
    return out;
}

}  // namespace

class TestScale : public QObject {
    Q_OBJECT
private slots:
    void scaledScenesStepAlike_data() {
        QTest::addColumn<QString>("scene");
        QTest::addColumn<double>("s");
        for (const char* scene : {"sheet", "sphere", "fitted torus"})
            for (double s : {1e-3, 1e3}) QTest::newRow(qPrintable(QString("%1 x%2").arg(scene).arg(s))) << QString(scene) << s;
    }
    void scaledFiguresPlayAlike_data() {
        QTest::addColumn<QString>("figure");
        QTest::addColumn<double>("s");
        for (const std::string& name : scenes::figureNames())
            for (double s : {1e-3, 1e3}) QTest::newRow(qPrintable(QString("%1 x%2").arg(name.c_str()).arg(s))) << QString(name.c_str()) << s;
    }
    void scaledFiguresPlayAlike() {
        QFETCH(QString, figure);
        QFETCH(double, s);
        World base;
        QVERIFY(scenes::figureByName(figure.toStdString(), base));
        World scaled = base;
        scenes::scaleScene(scaled, s);
        // the stretch figure is followed to step 2,500: past it the tearing front
        // amplifies rounding (5e-9 of the extent at 2,500, a particle made one step
        // sooner at 3,140), as any perturbation of the scene would
        std::uint64_t until = figure == "stretch" ? 2500 : UINT64_MAX;
        if (quick()) until = std::min<std::uint64_t>(until, 600);
        const Played a = played(base, until), b = played(scaled, until);
        const double diff = relativeDifference(a.world, b.world, s);
        qInfo("%s x%g: %llu steps, %d particles (%llu made, %llu deleted), genus %d, %d loops; differs by %.3g of the extent",
              qPrintable(figure), s, (unsigned long long)a.world.timelineClock(), a.world.particles().size(),
              (unsigned long long)a.world.createdCount(), (unsigned long long)a.world.deletedCount(), a.topology.genus,
              a.topology.boundaryLoops, diff);
        QCOMPARE(b.world.timelineClock(), a.world.timelineClock());
        QCOMPARE(b.world.particles().size(), a.world.particles().size());
        QCOMPARE(b.world.createdCount(), a.world.createdCount());
        QCOMPARE(b.world.deletedCount(), a.world.deletedCount());
        QVERIFY2(diff < 1e-6, qPrintable(QString::number(diff)));
        QCOMPARE(b.topology.components, a.topology.components);
        QCOMPARE(b.topology.boundaryLoops, a.topology.boundaryLoops);
        QCOMPARE(b.topology.genus, a.topology.genus);
        // every solid where the timeline put it, to scale
        for (std::size_t k = 0; k < a.world.solids().size(); ++k)
            QVERIFY((b.world.solids()[k].position / s - a.world.solids()[k].position).norm() <= 1e-9 * (1 + a.world.solids()[k].position.norm()));
    }
    void scaledScenesStepAlike() {
        QFETCH(QString, scene);
        QFETCH(double, s);
        World base;
        if (scene == "sheet") base = scenes::perturbedSheet(400);
        else if (scene == "sphere") base = scenes::sphere(500);
        else base = fittedTorus();
        World scaled = base;
        scenes::scaleScene(scaled, s);
        QCOMPARE(scaled.params().r0, base.params().r0 * s);
        const int steps = quick() ? 300 : 2000;
        Run a = relaxed(base, steps), b = relaxed(scaled, steps);
        const double diff = relativeDifference(a.world, b.world, s);
        // the motion itself, so that agreement is not that of two still worlds
        const double moved = relativeDifference(base, a.world, 1);
        qInfo("%s x%g: %d steps, dt %.4g / %.4g tau, margin %.3f / %.3f, moved %.3g of the extent, differs by %.3g",
              qPrintable(scene), s, steps, a.report.dt, b.report.dt, a.report.margin, b.report.margin, moved, diff);
        QVERIFY(moved > 1e-4);
        QVERIFY2(diff < 1e-9, qPrintable(QString::number(diff)));
        QVERIFY(!a.report.failed && !b.report.failed);
        QCOMPARE(b.report.rollbacks, a.report.rollbacks);
        QVERIFY(std::abs(b.report.dt - a.report.dt) <= 1e-9 * a.report.dt);
        QVERIFY(std::abs(b.report.margin - a.report.margin) <= 1e-6 * a.report.margin);
        QCOMPARE(b.topology.components, a.topology.components);
        QCOMPARE(b.topology.boundaryLoops, a.topology.boundaryLoops);
        QCOMPARE(b.topology.genus, a.topology.genus);
        // and the energy is the same number: it is in epsilon at every scale
        QVERIFY(std::abs(b.world.potentialEnergy() - a.world.potentialEnergy()) <=
                1e-8 * std::abs(a.world.potentialEnergy()));
    }
};

QTEST_GUILESS_MAIN(TestScale)
#include "test_scale.moc"
