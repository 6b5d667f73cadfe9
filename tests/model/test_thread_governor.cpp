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
        // then a probe of five steps on one thread after 0.5, 1, 2, 4 and 8 s
        // (here 25 of 5,000 steps; 50 allowed)
        ThreadGovernor g(2);
        QCOMPARE(g.threads(), 1);   // it starts on one
        const int steps = 5000, onAll = drive(g, steps, 0.004, 0.004 / 1.8);
        QCOMPARE(g.threads(), 2);
        QCOMPARE(g.switches(), 1);
        QVERIFY2(onAll >= steps - 50, qPrintable(QString::number(onAll)));
    }

    void startedBesideABusyProcessItTriesAllThreadsLater() {
        // told at its start that another process runs (one beside two threads
        // on two cores), it stays on one thread for its first 4 s; a quiet
        // start tries two after its first window (0.04 s here). A 2,000-point
        // fit, 0.7 s long, paid for that first try beside a busy process and
        // ran at 0.84x to 0.99x of one thread's speed; now 0.96x to 0.99x
        ThreadGovernor busy(2, 1, 2), quiet(2, 0, 2), roomy(2, 1, 4);
        QCOMPARE(drive(busy, 900, 0.004, 0.032), 0);      // 3.6 s
        QVERIFY(drive(quiet, 900, 0.004, 0.032) > 0);      // it tried
        QVERIFY(drive(roomy, 900, 0.004, 0.032) > 0);      // a core to spare: as quiet
        // and after the 4 s it looks, and takes two threads where they are faster
        QVERIFY(drive(busy, 2000, 0.004, 0.004 / 1.8) > 1000);
        QCOMPARE(busy.threads(), 2);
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

    void aLuckyProbeIsUndoneAtOnce() {
        // a busy machine where two threads look fast for the first steps
        // after a switch (the other process paused then) and are 8x slower
        // after: each switch is undone after one window. A run on two
        // threads is then at most 31 steps: 1 settling, 20 probed (a probe
        // lasts at least 20 ms) and 10 to confirm; without the confirmation
        // it lasted until the next probe, 61 steps.
        ThreadGovernor g(2);
        int onAll = 0, run = 0, longest = 0;
        const int steps = 20000;
        for (int k = 0; k < steps; ++k) {
            const bool all = g.threads() > 1;
            run = all ? run + 1 : 0;
            longest = std::max(longest, run);
            onAll += all;
            g.stepTook(all ? (run <= 25 ? 0.001 : 0.016) : 0.002);
        }
        QCOMPARE(g.threads(), 1);
        QVERIFY2(longest <= 31, qPrintable(QString::number(longest)));
        QVERIFY2(onAll < steps / 20, qPrintable(QString::number(onAll)));
    }

    void probesCostAtMostAFewPercent() {
        // slow steps (100,000 particles beside a busy process: 40 ms on one
        // thread, 320 ms on two): a probe takes 1.6 s, so they come at
        // least 32 s apart, not after 0.5, 1, 2 ... s
        ThreadGovernor g(2);
        const int steps = 3000, onAll = drive(g, steps, 0.04, 0.32);
        double onAllSeconds = onAll * 0.32, all = onAllSeconds + (steps - onAll) * 0.04;
        QCOMPARE(g.threads(), 1);
        QVERIFY2(onAllSeconds < 0.1 * all, qPrintable(QString("%1 of %2 s").arg(onAllSeconds).arg(all)));
    }

    void noiseWithinTenPercentDoesNotSwitch() {
        ThreadGovernor g(2);
        drive(g, 2000, 0.004, 0.002);
        const int before = g.switches();
        drive(g, 20000, 0.0021, 0.002);   // one thread only 5% slower: keep two
        QCOMPARE(g.switches(), before);
    }

    void theUsersLimitHoldsEverywhere() {
        // OMP_NUM_THREADS (here set as a program would) bounds the governed solver
#ifdef _OPENMP
        omp_set_num_threads(1);
        QCOMPARE(ThreadGovernor::threadsAllowed(), 1);
        World w = scenes::perturbedSheet(2000, Params{}, 0.2, 5);
        for (int k = 0; k < 300; ++k) {
            w.step();
            QCOMPARE(w.stepThreads(), 1);
        }
        omp_set_num_threads(2);
        QCOMPARE(ThreadGovernor::threadsAllowed(), 2);
#else
        QCOMPARE(ThreadGovernor::threadsAllowed(), 1);
#endif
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
