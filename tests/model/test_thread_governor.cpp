// SPDX-License-Identifier: GPL-3.0-or-later
// The thread governor takes whichever count is faster now, and its tries of
// the other count cost little once the choice holds. Driven with step times
// of a machine it is told about, so the test depends on no real load; and
// once on a real world, whose result must not depend on the choice.
#include "model/scenes/generators.h"
#include "model/thread_governor.h"
#include "model/world.h"

#include <QtTest>
#ifdef _OPENMP
#include <omp.h>
#endif

using namespace surfel::model;

namespace {

/// Runs `steps` steps on a machine where a step takes `oneThread` seconds on
/// one thread and `allThreads` on all; returns the steps run on all threads.
int drive(ThreadGovernor& g, int steps, double oneThread, double allThreads) {
    int onAll = 0;
    for (int k = 0; k < steps; ++k) {
        const bool all = g.threads() > 1;
        onAll += all;
        g.stepTook(all ? allThreads : oneThread);
    }
    return onAll;
}

}  // namespace

class TestThreadGovernor : public QObject {
    Q_OBJECT
private slots:
    void oneThreadAvailableIsOneThread() {
        ThreadGovernor g(1);
        QCOMPARE(drive(g, 1000, 0.01, 0.001), 0);
    }

    void aQuietMachineRunsOnAllThreads() {
        // two threads 1.8x faster: after the first window on one thread, and
        // then one window on one thread at each probe (after 0.5, 1, 2, 4 s
        // here: 50 of 5,000 steps)
        ThreadGovernor g(2);
        QCOMPARE(g.threads(), 1);   // it starts on one
        const int steps = 5000, onAll = drive(g, steps, 0.004, 0.004 / 1.8);
        QCOMPARE(g.threads(), 2);
        QCOMPARE(g.switches(), 1);
        QVERIFY2(onAll >= steps - 50, qPrintable(QString::number(onAll)));
    }

    void aBusyMachineRunsOnOneThread() {
        // beside a busy process, two threads 8x slower (measured 242 against
        // 29.5 steps/s): the probes of two threads cost a window each, at
        // doubling intervals, so fewer than 1% of the steps after the start
        ThreadGovernor g(2);
        const int steps = 20000, onAll = drive(g, steps, 0.004, 0.032);
        QCOMPARE(g.threads(), 1);
        QCOMPARE(g.switches(), 0);
        QVERIFY2(onAll < steps / 100, qPrintable(QString::number(onAll)));
    }

    void followsTheLoadWhenItChanges() {
        ThreadGovernor g(2);
        drive(g, 2000, 0.004, 0.002);   // quiet
        QCOMPARE(g.threads(), 2);
        drive(g, 6000, 0.004, 0.03);    // a busy process starts
        QCOMPARE(g.threads(), 1);
        drive(g, 12000, 0.004, 0.002);  // and stops
        QCOMPARE(g.threads(), 2);
        QCOMPARE(g.switches(), 3);
    }

    void noiseWithinTenPercentDoesNotSwitch() {
        ThreadGovernor g(2);
        drive(g, 2000, 0.004, 0.002);
        const int before = g.switches();
        drive(g, 20000, 0.0021, 0.002);   // one thread only 5% slower: keep two
        QCOMPARE(g.switches(), before);
    }

    void theChoiceDoesNotChangeTheResult() {
        // the solver's sums are in an order fixed by the particles: a world
        // left to the governor ends where one on a fixed count ends, bit for bit
#ifdef _OPENMP
        omp_set_num_threads(2);   // the tests' environment gives them one
#endif
        World governed = scenes::perturbedSheet(3000, Params{}, 0.2, 5), fixed = governed;
        Params p = fixed.params();
        p.threads = 1;
        fixed.setParams(p);
        for (int k = 0; k < 200; ++k) {
            governed.step();
            fixed.step();
        }
        QVERIFY(governed.particles().p == fixed.particles().p);
        QVERIFY(governed.particles().v == fixed.particles().v);
        qInfo("the governed world ran its last steps on %d threads, %d switches", governed.stepThreads(),
              governed.threadSwitches());
    }
};

QTEST_GUILESS_MAIN(TestThreadGovernor)
#include "test_thread_governor.moc"
