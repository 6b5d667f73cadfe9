// SPDX-License-Identifier: GPL-3.0-or-later
// Never losing the user's work: processes killed with SIGKILL at random
// moments while they save and autosave leave the old file or the new one,
// never a broken one, and the next editor offers what was autosaved.
#include "app/main_window.h"
#include "model/io/scene_file.h"
#include "model/scenes/generators.h"

#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>
#include <random>

using namespace surfel;
using namespace surfel::model;

namespace {

/// Starts the helper and waits for its "ready".
bool startHelper(QProcess& p, const QStringList& args, const QString& recoveryDir = {}) {
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.insert("QT_QPA_PLATFORM", "offscreen");
    if (!recoveryDir.isEmpty()) {
        env.insert("SURFEL_RECOVERY_DIR", recoveryDir);
        env.insert("SURFEL_AUTOSAVE_MS", "15");
    }
    p.setProcessEnvironment(env);
    p.start(SURFEL_CRASH_HELPER, args);
    return p.waitForStarted(10000) && p.waitForReadyRead(60000) && p.readAll().contains("ready");
}

void killNow(QProcess& p) {
    p.kill();   // SIGKILL: no handler, no cleanup
    p.waitForFinished(10000);
}

QStringList sessionFileNames(const QString& dir) {
    return QDir(dir).entryList({"session-*"}, QDir::Files | QDir::Hidden);
}

int sessionFiles(const QString& dir) {
    const QStringList names = sessionFileNames(dir);
    if (!names.isEmpty()) qInfo("left in %s: %s", qPrintable(dir), qPrintable(names.join(' ')));
    return int(names.size());
}

void writeFile(const QString& path, const QByteArray& bytes) {
    QFile f(path);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write(bytes);
}

}  // namespace

class TestRecovery : public QObject {
    Q_OBJECT
private slots:
    void killedDuringSavesLeavesOldOrNew();
    void killedEditorLeavesALoadableAutosave();
    void recoveryOpensTheAutosaveAsUnsaved();
    void cleanExitLeavesNothing();
    void deadSessionsLeaveNoDebris();

private:
    QTemporaryDir m_dir;
    std::mt19937 m_rng{20261213};
};

void TestRecovery::killedDuringSavesLeavesOldOrNew() {
    const QByteArray a = io::serializeScene(scenes::hexSheet(3000)), b = io::serializeScene(scenes::hexSheet(3100));
    const QString file = m_dir.filePath("scene.surfel");
    std::uniform_int_distribution<int> delay(0, 120);
    int sawA = 0, sawB = 0;
    for (int round = 0; round < 25; ++round) {
        QProcess p;
        QVERIFY(startHelper(p, {"saves", file}));
        QTest::qWait(delay(m_rng));
        killNow(p);
        const QByteArray now = io::serializeScene(io::loadScene(file));   // throws if broken
        QVERIFY2(now == a || now == b, "the file is neither the old nor the new scene");
        (now == a ? sawA : sawB)++;
    }
    qInfo("25 kills: %d left the first scene, %d the second", sawA, sawB);
    QVERIFY(sawA + sawB == 25);
}

void TestRecovery::killedEditorLeavesALoadableAutosave() {
    const QString dir = m_dir.filePath("recovery-kill");
    std::uniform_int_distribution<int> delay(0, 300);
    const int base = io::loadScene(":/scenes/default.surfel").particles().size();
    for (int round = 0; round < 8; ++round) {
        QProcess p;
        QVERIFY(startHelper(p, {"editor"}, dir));
        QTest::qWait(delay(m_rng));
        killNow(p);
        const std::vector<app::Recovery> left = app::Autosaver::orphans(dir);
        QCOMPARE(int(left.size()), 1);
        const World w = io::loadScene(left[0].scenePath);   // whole, whenever the kill came
        QVERIFY(w.particles().size() >= base + 3);   // the first three edits at least
        QVERIFY(left[0].originalPath.isEmpty());     // the embedded scene is untitled
        app::Autosaver::remove(left[0]);
        QCOMPARE(sessionFiles(dir), 0);
    }
}

void TestRecovery::recoveryOpensTheAutosaveAsUnsaved() {
    const QString dir = m_dir.filePath("recovery-open");
    QProcess p;
    QVERIFY(startHelper(p, {"editor"}, dir));
    QTest::qWait(100);
    killNow(p);
    const std::vector<app::Recovery> left = app::Autosaver::orphans(dir);
    QCOMPARE(int(left.size()), 1);
    const QByteArray saved = io::serializeScene(io::loadScene(left[0].scenePath));

    qputenv("SURFEL_RECOVERY_DIR", dir.toLocal8Bit());
    {
        app::MainWindow window;
        window.setAskBeforeClosing(false);
        window.action("sim.run")->trigger();   // paused: the recovered world stays as it was saved
        // this window's own session is alive: only the killed one is offered
        QCOMPARE(int(window.recoverableSessions().size()), 1);
        QVERIFY(window.recover(window.recoverableSessions()[0]));
        QVERIFY(window.document().modified());
        QCOMPARE(io::serializeScene(window.document().worldForFile()), saved);
        QCOMPARE(int(window.recoverableSessions().size()), 0);
        // it is this session's work now: kept safe by this session's autosave
        window.autosaver().wait();
        QVERIFY(QFileInfo::exists(window.autosaver().scenePath()));
        // saving it makes the recovery file unnecessary: the save removes it
        // (kept until the next autosave, a session killed meanwhile offered
        // the changes just saved, under the name the scene had before)
        QVERIFY(window.saveTo(m_dir.filePath("recovered.surfel")));
        QVERIFY(!window.document().modified());
        QVERIFY(!QFileInfo::exists(window.autosaver().scenePath()));
        QCOMPARE(int(app::Autosaver::orphans(dir).size()), 0);
    }
    QCOMPARE(sessionFiles(dir), 0);
}

void TestRecovery::cleanExitLeavesNothing() {
    const QString dir = m_dir.filePath("recovery-clean");
    qputenv("SURFEL_RECOVERY_DIR", dir.toLocal8Bit());
    {
        app::MainWindow window;
        window.setAskBeforeClosing(false);
        window.document().commit("nudge", [](World& w) { w.particles().p[0].z() += 0.5; });
        window.autosaveNow();
        window.autosaver().wait();
        QVERIFY(QFileInfo::exists(window.autosaver().scenePath()));
        QCOMPARE(io::loadScene(window.autosaver().scenePath()).particles().size(),
                 window.document().worldNow().particles().size());
    }
    QCOMPARE(sessionFiles(dir), 0);
}

void TestRecovery::deadSessionsLeaveNoDebris() {
    // What a killed session leaves where QSaveFile falls back to named
    // temporaries (file systems without O_TMPFILE): a whole autosave beside
    // the half-written next one, or only a half-written first one.
    const QString dir = m_dir.filePath("recovery-debris");
    QVERIFY(QDir().mkpath(dir));
    const QByteArray scene = io::serializeScene(scenes::hexSheet(50));
    const QString killed = dir + "/session-999999-1", early = dir + "/session-999999-2",
                  neighbour = dir + "/session-999999-10";
    writeFile(killed + ".surfel", scene);
    writeFile(killed + ".json", R"({"original":"","saved":"2026-12-14T06:00:00.000Z"})");
    writeFile(killed + ".surfel.a1B2c3", scene.left(scene.size() / 2));
    writeFile(killed + ".json.Zy9x8W", "{\"orig");
    writeFile(early + ".surfel.Qw3eR4", scene.left(100));
    writeFile(neighbour + ".surfel", scene);

    std::vector<app::Recovery> left = app::Autosaver::orphans(dir);
    QCOMPARE(int(left.size()), 2);   // the two with a whole scene; the early one is swept
    QVERIFY(!QFileInfo::exists(early + ".surfel.Qw3eR4"));
    const auto it = std::find_if(left.begin(), left.end(), [&](const app::Recovery& r) { return r.scenePath == killed + ".surfel"; });
    QVERIFY(it != left.end());
    QCOMPARE(it->saved, QDateTime::fromString("2026-12-14T06:00:00.000Z", Qt::ISODateWithMs));
    app::Autosaver::remove(*it);
    QCOMPARE(sessionFileNames(dir), QStringList{"session-999999-10.surfel"});   // a neighbour's files stay
    app::Autosaver::remove(app::Autosaver::orphans(dir).at(0));
    QCOMPARE(sessionFiles(dir), 0);
}

QTEST_MAIN(TestRecovery)
#include "test_recovery.moc"
