// SPDX-License-Identifier: GPL-3.0-or-later
// The solver thread: edits between steps, newest snapshots for readers,
// bounded queues, pause/step/shutdown. The stress case runs under TSan in CI.
#include "test_util.h"

#include "model/scenes/generators.h"
#include "model/solver_host.h"

#include <QtTest>
#include <atomic>
#include <chrono>
#include <set>
#include <thread>

using namespace surfel::model;
using namespace surfel::test;

class TestSolverHost : public QObject {
    Q_OBJECT
private slots:
    void stepsWhilePausedOnlyOnRequest();
    void runStepsReturnsOnceTheyAreTaken();
    void editsApplyInOrderBetweenSteps();
    void queueIsBounded();
    void concurrentReadersAndPosters();
    void divergencePausesAndReports();
    void oldSnapshotsDieWithTheirLastReader();
    void publishesAtMostEvery8MsWhileRunning();
    void editsPublishWithoutWaitingForTheInterval();
};

void TestSolverHost::stepsWhilePausedOnlyOnRequest() {
    SolverHost host(scenes::hexSheet(100));
    host.start();
    host.stepOnce(5);
    QTRY_COMPARE(host.steps(), std::uint64_t(5));
    QTest::qWait(50);
    QCOMPARE(host.steps(), std::uint64_t(5));   // paused: no more
    QTRY_COMPARE(host.snapshot()->step, std::uint64_t(5));
    host.setRunning(true);
    QTRY_VERIFY(host.steps() > 20);
    host.setRunning(false);
    host.shutdown();
    const std::uint64_t final = host.steps();
    QTest::qWait(20);
    QCOMPARE(host.steps(), final);
}

// runSteps blocks until the steps asked for (and those queued before) are
// taken and published: nothing is left to step after it returns.
void TestSolverHost::runStepsReturnsOnceTheyAreTaken() {
    SolverHost host(scenes::hexSheet(100));
    host.start();
    host.stepOnce(3);
    host.runSteps(7);
    QCOMPARE(host.steps(), std::uint64_t(10));
    QCOMPARE(host.snapshot()->step, std::uint64_t(10));
    QTest::qWait(30);
    QCOMPARE(host.steps(), std::uint64_t(10));
    host.runSteps(0);   // nothing asked: returns at once
    QCOMPARE(host.steps(), std::uint64_t(10));
    host.shutdown();
    host.runSteps(5);   // no thread: returns rather than waiting forever
}

void TestSolverHost::editsApplyInOrderBetweenSteps() {
    SolverHost host(World{});
    host.start();
    std::vector<ParticleId> ids;
    for (int i = 0; i < 10; ++i)
        QVERIFY(host.post([i](World& w) {
            ParticleInit init;
            init.p = Vec3(1.2 * i, 0, 0);
            w.add(init);
        }));
    QVERIFY(host.post([](World& w) { w.remove(w.particles().id[0]); }));
    host.sync();
    const SnapshotPtr s = host.snapshot();
    QCOMPARE(s->size(), 9);
    QVERIFY(std::find(s->id.begin(), s->id.end(), ParticleId(1)) == s->id.end());
    host.shutdown();
    QVERIFY(!host.post([](World&) {}));   // refused after shutdown
}

void TestSolverHost::queueIsBounded() {
    SolverHost host(World{}, 3);   // not started: nothing drains the queue
    QVERIFY(host.post([](World&) {}));
    QVERIFY(host.post([](World&) {}));
    QVERIFY(host.post([](World&) {}));
    QVERIFY(!host.post([](World&) {}));
    host.start();
    host.sync();
    QVERIFY(host.post([](World&) {}));
}

void TestSolverHost::concurrentReadersAndPosters() {
    SolverHost host(scenes::hexSheet(900));
    host.setPublishInterval(0);
    host.start();
    host.setRunning(true);
    std::atomic<bool> stop{false};
    std::atomic<int> failures{0}, reads{0}, posted{0};
    auto reader = [&] {
        std::uint64_t lastRevision = 0;
        while (!stop.load()) {
            const SnapshotPtr s = host.snapshot();
            if (s->revision < lastRevision) ++failures;
            lastRevision = s->revision;
            if (s->p.size() != s->id.size() || s->q.size() != s->id.size()) ++failures;
            std::set<ParticleId> unique(s->id.begin(), s->id.end());
            if (unique.size() != s->id.size()) ++failures;
            for (const Vec3& p : s->p)
                if (!p.allFinite()) ++failures;
            ++reads;
        }
    };
    auto poster = [&](unsigned seed) {
        std::mt19937_64 rng(seed);
        for (int k = 0; k < 300; ++k) {
            const int kind = int(rng() % 3);
            const bool ok = host.post([kind, r = rng()](World& w) {
                ParticleSet& s = w.particles();
                if (s.empty()) return;
                const int i = int(r % s.size());
                if (kind == 0) {
                    ParticleInit init = s.get(i);
                    init.p += Vec3(0, 0, 1.0);
                    w.add(init);
                } else if (kind == 1) {
                    w.remove(s.id[i]);
                } else {
                    s.p[i].z() += 0.05;
                    w.touch();
                }
            });
            posted += ok;
            if (k % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
    };
    std::thread r1(reader), r2(reader), p1(poster, 1), p2(poster, 2);
    p1.join();
    p2.join();
    host.sync();
    stop = true;
    r1.join();
    r2.join();
    host.shutdown();
    qInfo("%d snapshot reads, %d edits, %llu steps", reads.load(), posted.load(),
          (unsigned long long)host.steps());
    QCOMPARE(failures.load(), 0);
    QCOMPARE(posted.load(), 600);
    QVERIFY(host.steps() > 0);
    QVERIFY(host.lastError().empty());
}

void TestSolverHost::divergencePausesAndReports() {
    World w = scenes::hexSheet(50);
    w.springs().push_back({w.particles().id[0], Vec3(1e300, 0, 0), 1e300});
    SolverHost host(std::move(w));
    host.start();
    host.setRunning(true);
    QTRY_VERIFY_WITH_TIMEOUT(!host.lastError().empty(), 60000);   // generous: sanitizer builds on busy machines
    QVERIFY(!host.running());
    for (const Vec3& p : host.snapshot()->p) QVERIFY(p.allFinite());
}

void TestSolverHost::oldSnapshotsDieWithTheirLastReader() {
    // over a long run only the newest snapshot (and the one a reader holds) lives
    SolverHost host(scenes::hexSheet(400));
    host.setPublishInterval(0);
    host.start();
    host.setRunning(true);
    std::vector<std::weak_ptr<const Snapshot>> seen;
    SnapshotPtr held = host.snapshot();   // a reader that keeps one
    std::uint64_t last = 0;
    while (seen.size() < 300) {
        const SnapshotPtr s = host.snapshot();
        if (s->revision != last) seen.push_back(s);
        last = s->revision;
    }
    host.setRunning(false);
    host.sync();
    int alive = 0;
    for (const auto& w : seen) alive += !w.expired();
    QVERIFY2(alive <= 2, qPrintable(QString("%1 of 300 snapshots alive").arg(alive)));
    QVERIFY(held->revision < last);   // the held one is still whole
    QCOMPARE(held->id.size(), std::size_t(400));
    host.shutdown();
}

// The README's "at most every 8 ms while running": a 100-particle sheet steps
// far faster than that, so without the throttle every step would publish.
// Each publication takes the next revision, so the revisions spanned count
// every snapshot published, seen by the sampler or not. No edits are posted
// while it runs (an edit publishes at once, see the next test).
void TestSolverHost::publishesAtMostEvery8MsWhileRunning() {
    using Clock = std::chrono::steady_clock;
    SolverHost host(scenes::hexSheet(100));   // the default interval
    host.start();
    host.setRunning(true);
    QTRY_VERIFY(host.steps() > 0);
    const std::uint64_t firstRevision = host.snapshot()->revision, firstStep = host.steps();
    const auto start = Clock::now();
    std::set<std::uint64_t> seen;
    while (Clock::now() - start < std::chrono::seconds(1)) {
        seen.insert(host.snapshot()->revision);
        std::this_thread::sleep_for(std::chrono::microseconds(500));   // sampling pace only
    }
    const std::uint64_t published = host.snapshot()->revision - firstRevision, steps = host.steps() - firstStep;
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    host.setRunning(false);
    host.shutdown();
    qInfo("%llu snapshots published (%zu seen) over %llu steps in %.3f s: %.2f ms apart",
          (unsigned long long)published, seen.size(), (unsigned long long)steps, elapsed, 1000 * elapsed / published);
    QVERIFY2(double(published) <= elapsed / 0.008 + 2,
             qPrintable(QString("%1 snapshots in %2 s").arg(published).arg(elapsed)));
    QVERIFY(published >= 1);   // very loose: it does publish while running
}

// An edit is published right after it is applied, not at the next interval:
// with an interval of an hour the only way a snapshot can show it is that.
void TestSolverHost::editsPublishWithoutWaitingForTheInterval() {
    SolverHost host(scenes::hexSheet(100));
    host.setPublishInterval(3600);
    host.start();
    host.setRunning(true);
    QTRY_VERIFY(host.steps() > 10);
    const SnapshotPtr before = host.snapshot();
    QVERIFY(host.post([](World& w) {
        ParticleInit far;
        far.p = Vec3(0, 0, 100);
        w.add(far);
    }));
    QTRY_VERIFY_WITH_TIMEOUT(host.snapshot()->revision > before->revision, 5000);
    QCOMPARE(host.snapshot()->size(), before->size() + 1);
    QVERIFY(host.running());
    host.setRunning(false);
    host.shutdown();
}

QTEST_GUILESS_MAIN(TestSolverHost)
#include "test_solver_host.moc"
