// SPDX-License-Identifier: GPL-3.0-or-later
// The headless command line, run as a user would: exit codes, JSON, errors.
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>

namespace {

struct Run {
    int code;
    QString out, err;
};

Run surfel(const QStringList& args) {
    QProcess p;
    p.start(SURFEL_EXE, args);
    if (!p.waitForFinished(120000)) qFatal("surfel did not finish");
    return {p.exitCode(), QString::fromUtf8(p.readAllStandardOutput()),
            QString::fromUtf8(p.readAllStandardError())};
}

}  // namespace

class TestCli : public QObject {
    Q_OBJECT
private slots:
    void newInfoRelax();
    void everyGenerator();
    void defaultSceneIsEmbedded();
    void exportAndTopology();
    void runPlaysAFigureToItsEnd();
    void badInputExitsTwoWithOneLine_data();
    void badInputExitsTwoWithOneLine();

private:
    QTemporaryDir m_dir;
};

void TestCli::newInfoRelax() {
    const QString scene = m_dir.filePath("sheet.surfel"), out = m_dir.filePath("relaxed.surfel");
    Run r = surfel({"new", "sheet", "--count", "400", "--r0", "0.5", "-o", scene});
    QCOMPARE(r.code, 0);
    r = surfel({"info", scene, "--json"});
    QCOMPARE(r.code, 0);
    QJsonParseError err;
    const QJsonObject info = QJsonDocument::fromJson(r.out.toUtf8(), &err).object();
    QCOMPARE(err.error, QJsonParseError::NoError);
    QCOMPARE(info["particles"].toInt(), 400);
    QCOMPARE(info["r0"].toDouble(), 0.5);
    QVERIFY(std::abs(info["mean_nearest_spacing"].toDouble() - 0.5) < 1e-9);
    r = surfel({"relax", scene, "--steps", "200", "-o", out});
    QCOMPARE(r.code, 0);
    QVERIFY(r.out.contains("steps/s"));
    QVERIFY(r.out.contains("energy"));
    QVERIFY(r.out.contains("max force"));
    r = surfel({"info", out, "--json"});
    const QJsonObject relaxed = QJsonDocument::fromJson(r.out.toUtf8()).object();
    QVERIFY(relaxed["potential_energy"].toDouble() < info["potential_energy"].toDouble());
    r = surfel({"info", out});
    QVERIFY(r.out.contains("particles: 400"));
}

void TestCli::everyGenerator() {
    for (const char* shape : {"sheet", "sphere", "cylinder", "torus"}) {
        const QString f = m_dir.filePath(QString(shape) + ".surfel");
        QCOMPARE(surfel({"new", shape, "--count", "600", "-o", f}).code, 0);
        const QJsonObject o = QJsonDocument::fromJson(surfel({"info", f, "--json"}).out.toUtf8()).object();
        QVERIFY2(std::abs(o["particles"].toInt() - 600) <= 60, shape);
        QVERIFY2(std::abs(o["mean_nearest_spacing"].toDouble() - 1) < 0.15, shape);
    }
}

void TestCli::defaultSceneIsEmbedded() {
    const Run r = surfel({"info", ":default", "--json"});
    QCOMPARE(r.code, 0);
    QVERIFY(QJsonDocument::fromJson(r.out.toUtf8()).object()["particles"].toInt() > 100);
}

void TestCli::exportAndTopology() {
    const QString torus = m_dir.filePath("torus.surfel"), mesh = m_dir.filePath("torus.glb");
    QCOMPARE(surfel({"new", "torus", "--count", "1200", "-o", torus}).code, 0);
    const QJsonObject scene = QJsonDocument::fromJson(surfel({"info", torus, "--json"}).out.toUtf8()).object();
    for (const char* key : {"components", "boundary_loops", "genus", "euler_characteristic", "non_manifold_edges",
                            "flipped_faces", "faces", "vertices"})
        QVERIFY2(scene.contains(key), key);
    QCOMPARE(scene["genus"].toInt(), 1);
    QCOMPARE(scene["components"].toInt(), 1);
    const Run r = surfel({"export", torus, "-o", mesh});
    QCOMPARE(r.code, 0);
    QVERIFY(r.out.contains("genus 1"));
    const QJsonObject back = QJsonDocument::fromJson(surfel({"info", mesh, "--json"}).out.toUtf8()).object();
    QCOMPARE(back["kind"].toString(), QString("mesh"));
    QCOMPARE(back["genus"].toInt(), 1);
    QCOMPARE(back["faces"].toInt(), scene["faces"].toInt());
    QCOMPARE(back["flipped_faces"].toInt(), 0);
}

void TestCli::runPlaysAFigureToItsEnd() {
    const QString scene = m_dir.filePath("cut.surfel"), done = m_dir.filePath("cut-done.surfel");
    Run r = surfel({"new", "cut", "-o", scene});
    QCOMPARE(r.code, 0);
    QJsonObject o = QJsonDocument::fromJson(surfel({"info", scene, "--json"}).out.toUtf8()).object();
    QCOMPARE(o["connected_components"].toInt(), 1);
    QCOMPARE(o["solids"].toInt(), 1);
    const int length = o["timeline_steps"].toInt();
    QVERIFY(length > 100);
    r = surfel({"run", scene, "-o", done});
    QCOMPARE(r.code, 0);
    QVERIFY2(r.out.startsWith(QString("%1 steps").arg(length)), qPrintable(r.out));
    o = QJsonDocument::fromJson(surfel({"info", done, "--json"}).out.toUtf8()).object();
    QCOMPARE(o["connected_components"].toInt(), 2);   // the knife went through
    QCOMPARE(o["components"].toInt(), 2);             // and the triangulation agrees
    QCOMPARE(o["timeline_clock"].toInt(), length);
    // played out: running again needs --steps; with it, the result renders and exports
    r = surfel({"run", done, "-o", done});
    QCOMPARE(r.code, 2);
    QVERIFY(r.err.contains("already been played"));
    QCOMPARE(surfel({"run", done, "--steps", "10", "-o", done}).code, 0);
    QCOMPARE(surfel({"render", done, "-o", m_dir.filePath("cut.png"), "--size", "64x48"}).code, 0);
    QCOMPARE(surfel({"export", done, "-o", m_dir.filePath("cut.ply")}).code, 0);
}

void TestCli::badInputExitsTwoWithOneLine_data() {
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<QString>("mention");
    const QString garbage = m_dir.filePath("garbage.surfel");
    QFile f(garbage);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write("not json at all");
    f.close();
    QTest::newRow("missing file") << QStringList{"info", "/no/such.surfel"} << "/no/such.surfel";
    QTest::newRow("garbage file") << QStringList{"relax", garbage, "--steps", "3"} << "garbage.surfel";
    QTest::newRow("unknown shape") << QStringList{"new", "cube", "-o", m_dir.filePath("x")} << "cube";
    QTest::newRow("negative r0") << QStringList{"new", "sheet", "--r0", "-1", "-o", m_dir.filePath("x")} << "r0";
    QTest::newRow("bad steps") << QStringList{"relax", garbage, "--steps", "ten"} << "steps";
    QTest::newRow("no output") << QStringList{"new", "sheet"} << "-o";
    QTest::newRow("unknown command") << QStringList{"frobnicate"} << "frobnicate";
    QTest::newRow("bad mesh extension") << QStringList{"export", ":default", "-o", m_dir.filePath("x.xyz1")} << "extension";
    QTest::newRow("missing mesh") << QStringList{"info", "/no/such/mesh.obj"} << "/no/such/mesh.obj";
    QTest::newRow("run without timeline") << QStringList{"run", ":default", "-o", m_dir.filePath("x")} << "no timeline";
    QTest::newRow("figure with count") << QStringList{"new", "weld", "--count", "9", "-o", m_dir.filePath("x")} << "fixed size";
    QTest::newRow("unwritable output") << QStringList{"new", "sheet", "-o", "/no/such/dir/x.surfel"} << "x.surfel";
}

void TestCli::badInputExitsTwoWithOneLine() {
    QFETCH(QStringList, args);
    QFETCH(QString, mention);
    const Run r = surfel(args);
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.startsWith("surfel: "), qPrintable(r.err));
    QVERIFY2(r.err.contains(mention), qPrintable(r.err));
    QCOMPARE(r.err.count('\n'), 1);
}

QTEST_GUILESS_MAIN(TestCli)
#include "test_cli.moc"
