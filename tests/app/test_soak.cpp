// SPDX-License-Identifier: GPL-3.0-or-later
// Soak: ten thousand random edits, undos and redos posted to a document
// while its solver thread runs a few thousand particles. Invariants are
// checked on the solver thread between steps and on the snapshots readers
// see; at intervals the solver pauses and one undo and redo must restore
// the world exactly. Runs under ThreadSanitizer in CI (label stress).
#include "app/document.h"
#include "model/io/scene_file.h"
#include "model/scenes/generators.h"

#include <QtTest>
#include <atomic>
#include <random>
#include <unordered_set>

using namespace surfel;
using namespace surfel::model;

namespace {

/// What must hold for any world: unique ids that index back to their
/// particle, arrays of one length, finite state, unit quaternions.
std::string worldProblem(const World& w) {
    const ParticleSet& s = w.particles();
    const std::size_t n = std::size_t(s.size());
    if (s.id.size() != n || s.p.size() != n || s.q.size() != n || s.v.size() != n || s.flags.size() != n)
        return "array lengths differ";
    std::unordered_set<ParticleId> seen;
    for (int i = 0; i < s.size(); ++i) {
        if (!seen.insert(s.id[i]).second) return "id used twice";
        if (s.indexOf(s.id[i]) != i) return "id does not index its particle";
        if (!s.p[i].allFinite() || !s.v[i].allFinite() || !s.q[i].coeffs().allFinite()) return "non-finite state";
        if (std::abs(s.q[i].norm() - 1) > 1e-6) return "orientation not a unit quaternion";
        if (s.id[i] >= s.nextId()) return "id not below next_id";
    }
    return {};
}

std::string snapshotProblem(const Snapshot& s) {
    const std::size_t n = s.id.size();
    if (s.p.size() != n || s.q.size() != n) return "snapshot arrays differ";
    std::unordered_set<ParticleId> seen(s.id.begin(), s.id.end());
    if (seen.size() != n) return "snapshot id used twice";
    for (std::size_t i = 0; i < n; ++i)
        if (!s.p[i].allFinite()) return "snapshot position not finite";
    return {};
}

/// A random edit; its choices come from its own seed, so it does the same
/// whichever state of the world it meets.
Edit randomEdit(std::uint32_t seed) {
    return [seed](World& w) {
        std::mt19937 rng(seed);
        ParticleSet& s = w.particles();
        const int kind = int(rng() % 5);
        if (kind == 0 || s.size() < 100) {   // add near an existing particle
            ParticleInit init;
            init.p = s.size() ? Vec3(s.p[rng() % s.size()] + Vec3(0.3, 0.2, 0.5)) : Vec3(Vec3::Zero());
            w.add(init);
        } else if (kind == 1) {
            w.remove(s.id[rng() % s.size()]);
        } else if (kind == 2) {
            const int i = int(rng() % s.size());
            s.p[i] += Vec3(0.05, -0.05, 0.1);
            w.touch();
        } else if (kind == 3) {
            s.heat[rng() % s.size()] = 0.5;
        } else {
            const int i = int(rng() % s.size());
            s.flags[i] ^= std::uint8_t(ParticleFlag::Fixed);
        }
    };
}

}  // namespace

class TestSoak : public QObject {
    Q_OBJECT
private slots:
    void randomEditsUndosAndRedos();
};

void TestSoak::randomEditsUndosAndRedos() {
    app::Document doc(scenes::hexSheet(3000));
    doc.setUndoBudget(std::size_t(64) << 20);
    doc.host().setRunning(true);
    std::mt19937 rng(8);
    std::atomic<int> worldFailures{0};
    std::string firstProblem;   // written by the solver thread only before the first failure is counted
    int snapshotsChecked = 0, exactChecks = 0, undos = 0, redos = 0, edits = 0;
    // half as many under the thread sanitizer (CI), whose every access is checked
    const int operations = qEnvironmentVariableIsSet("SURFEL_QUICK_TESTS") ? 5000 : 10000;
    for (int op = 0; op < operations; ++op) {
        const int roll = int(rng() % 100);
        if (roll < 45) {
            doc.commit("edit", randomEdit(std::uint32_t(rng())));
            ++edits;
        } else if (roll < 65) {
            doc.undo();
            ++undos;
        } else if (roll < 80) {
            doc.redo();
            ++redos;
        } else if (roll < 95) {
            const SnapshotPtr snap = doc.host().snapshot();
            const std::string problem = snapshotProblem(*snap);
            QVERIFY2(problem.empty(), problem.c_str());
            ++snapshotsChecked;
        } else {
            doc.edit([&worldFailures, &firstProblem](World& w) {
                const std::string problem = worldProblem(w);
                if (!problem.empty() && worldFailures++ == 0) firstProblem = problem;
            });
        }
        if (op % 10 == 9) {
            // let the solver step between bursts, as a person's edits are spaced
            const std::uint64_t at = doc.host().steps();
            QVERIFY(QTest::qWaitFor([&] { return doc.host().steps() > at; }, 20000));
        }
        if (op % 1000 == 999) {
            // paused, one stroke, its undo and its redo are exact
            doc.host().setRunning(false);
            doc.sync();
            const QByteArray before = io::serializeScene(doc.worldNow());
            doc.commit("edit", randomEdit(std::uint32_t(rng())));
            const QByteArray after = io::serializeScene(doc.worldNow());
            doc.undo();
            QCOMPARE(io::serializeScene(doc.worldNow()), before);
            doc.redo();
            QCOMPARE(io::serializeScene(doc.worldNow()), after);
            ++exactChecks;
            doc.host().setRunning(true);
        }
    }
    doc.sync();
    QVERIFY2(worldFailures == 0, firstProblem.c_str());
    QVERIFY2(worldProblem(doc.worldNow()).empty(), "the final world");
    QVERIFY(doc.host().lastError().empty());
    QVERIFY(doc.host().steps() > 0);
    QVERIFY(doc.undoBytes() <= (std::size_t(64) << 20) + (std::size_t(8) << 20));
    qInfo("%d operations: %d edits, %d undos, %d redos, %d snapshots checked, %d exact undo/redo checks; %llu solver steps",
          operations, edits, undos, redos, snapshotsChecked, exactChecks, (unsigned long long)doc.host().steps());
}

QTEST_GUILESS_MAIN(TestSoak)
#include "test_soak.moc"
