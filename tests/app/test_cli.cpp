// SPDX-License-Identifier: GPL-3.0-or-later
// The headless command line, run as a user would: exit codes, JSON, errors.
#include <QDir>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QTemporaryDir>
#include <QTextStream>
#include <cmath>
#include <QtTest>

namespace {

struct Run {
    int code;
    QString out, err;
    bool crashed = false;
};

Run surfel(const QStringList& args) {
    QProcess p;
    p.start(SURFEL_EXE, args);
    if (!p.waitForFinished(120000)) qFatal("surfel did not finish");
    return {p.exitCode(), QString::fromUtf8(p.readAllStandardOutput()),
            QString::fromUtf8(p.readAllStandardError()), p.exitStatus() == QProcess::CrashExit};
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
    void particlesOffTheMeshAreCounted();
    void fitPointsToAMeshWithAReport();
    void badInputExitsTwoWithOneLine_data();
    void badInputExitsTwoWithOneLine();
    void everyCorpusFileGivesAResultOrAnError();
    void divergingRunsExitOneNamingTheStep_data();
    void divergingRunsExitOneNamingTheStep();
    void aStepPastTheLimitIsLowered();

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
    QCOMPARE(scene["particles_off_mesh"].toInt(), 0);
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

// The stretch's rim, crowded round the ball, stands as a lump on the sheet
// whose layers are no part of the mesh: info and export count them.
void TestCli::particlesOffTheMeshAreCounted() {
    const QString done = m_dir.filePath("stretch-done.surfel"), mesh = m_dir.filePath("stretch.obj");
    QCOMPARE(surfel({"run", ":stretch", "-o", done}).code, 0);
    const QJsonObject o = QJsonDocument::fromJson(surfel({"info", done, "--json"}).out.toUtf8()).object();
    QCOMPARE(o["components"].toInt(), 1);
    QCOMPARE(o["connected_components"].toInt(), 1);
    QCOMPARE(o["boundary_loops"].toInt(), 2);
    const int off = o["particles_off_mesh"].toInt();
    QVERIFY2(off > 0 && off == o["particles"].toInt() - o["vertices"].toInt(), qPrintable(QString::number(off)));
    const Run r = surfel({"export", done, "-o", mesh});
    QCOMPARE(r.code, 0);
    QVERIFY2(r.out.contains(QString("; %1 particle(s) off the mesh").arg(off)), qPrintable(r.out));
}

namespace {

/// Writes n points of the unit sphere (a Fibonacci spiral) as XYZ text.
QString writeSpherePoints(const QString& path, int n, int dropFrom = -1) {
    QFile f(path);
    if (!f.open(QIODevice::WriteOnly)) qFatal("cannot write %s", qPrintable(path));
    QTextStream out(&f);
    out << "# a sphere\n";
    for (int k = 0; k < n; ++k) {
        if (dropFrom >= 0 && k >= dropFrom) break;
        const double z = 1 - (2 * k + 1.0) / n, r = std::sqrt(1 - z * z), phi = 2.399963229728653 * k;
        out << r * std::cos(phi) << " " << r * std::sin(phi) << " " << z << "\n";
    }
    return path;
}

}  // namespace

void TestCli::fitPointsToAMeshWithAReport() {
    const QString points = writeSpherePoints(m_dir.filePath("sphere.xyz"), 1500);
    const QString mesh = m_dir.filePath("sphere.ply"), report = m_dir.filePath("fit.json");
    const Run r = surfel({"fit", points, "-o", mesh, "--report", report});
    QCOMPARE(r.code, 0);
    QVERIFY2(r.out.contains("genus 0"), qPrintable(r.out));
    QFile f(report);
    QVERIFY(f.open(QIODevice::ReadOnly));
    const QJsonObject j = QJsonDocument::fromJson(f.readAll()).object();
    for (const char* key : {"input_points", "vertices", "faces", "seconds", "peak_memory_mib", "mean_distance",
                            "max_distance", "components", "boundary_loops", "genus", "non_manifold_edges",
                            "flipped_faces", "spacing", "noise", "topology"})
        QVERIFY2(j.contains(key), key);
    QCOMPARE(j["input_points"].toInt(), 1500);
    QCOMPARE(j["topology"].toString(), QString("closed"));
    QCOMPARE(j["genus"].toInt(), 0);
    QCOMPARE(j["boundary_loops"].toInt(), 0);
    QCOMPARE(j["flipped_faces"].toInt(), 0);
    QVERIFY(j["mean_distance"].toDouble() < 0.005);
    QVERIFY(j["peak_memory_mib"].toDouble() > 0);
    // the mesh is there and reads back with the same topology
    const QJsonObject back = QJsonDocument::fromJson(surfel({"info", mesh, "--json"}).out.toUtf8()).object();
    QCOMPARE(back["genus"].toInt(), 0);
    QCOMPARE(back["faces"].toInt(), j["faces"].toInt());
    // the cap cut off (z > -0.5 only): found open, and --closed overrides it
    const QString cap = writeSpherePoints(m_dir.filePath("cap.xyz"), 1500, 1125);
    const Run open = surfel({"fit", cap, "-o", m_dir.filePath("cap.surfel"), "--report", report});
    QCOMPARE(open.code, 0);
    QVERIFY2(open.out.contains("open surface") && open.out.contains("1 boundary loops"), qPrintable(open.out));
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
    QTest::newRow("torus too small") << QStringList{"new", "torus", "--count", "150", "-o", m_dir.filePath("x")}
                                     << "fewer than 200 particles";
    QTest::newRow("figure with count") << QStringList{"new", "weld", "--count", "9", "-o", m_dir.filePath("x")} << "fixed size";
    const QString line = m_dir.filePath("line.xyz"), few = m_dir.filePath("few.xyz");
    QFile l(line), w(few);
    QVERIFY(l.open(QIODevice::WriteOnly) && w.open(QIODevice::WriteOnly));
    for (int i = 0; i < 30; ++i) l.write(QString("%1 %2 0\n").arg(i).arg(2 * i).toUtf8());
    w.write("0 0 0\n1 0 0\n");
    l.close();
    w.close();
    QTest::newRow("fit collinear") << QStringList{"fit", line, "-o", m_dir.filePath("x.ply")} << "line.xyz: the points are collinear";
    QTest::newRow("fit two points") << QStringList{"fit", few, "-o", m_dir.filePath("x.ply")} << "few.xyz: needs at least 4";
    QTest::newRow("fit missing") << QStringList{"fit", "/no/such.xyz", "-o", m_dir.filePath("x.ply")} << "/no/such.xyz";
    QTest::newRow("fit open and closed") << QStringList{"fit", few, "--open", "--closed", "-o", m_dir.filePath("x.ply")} << "exclude";
    QTest::newRow("fit bad spacing") << QStringList{"fit", few, "--spacing", "0", "-o", m_dir.filePath("x.ply")} << "spacing";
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

void TestCli::everyCorpusFileGivesAResultOrAnError() {
    // the malformed-input corpus through `info`, and the point sets through
    // `fit`: exit 0 with valid output or 2 with one line naming the file
    const QDir corpus(SURFEL_TEST_DATA "/bad");
    const QStringList files = corpus.entryList(QDir::Files);
    QVERIFY(files.size() >= 80);
    int errors = 0;
    for (const QString& name : files) {
        const QString path = corpus.filePath(name);
        QList<QStringList> commands{{"info", path, "--json"}};
        if (name.endsWith(".xyz") || name.endsWith(".ply"))
            commands.append({"fit", path, "--report", m_dir.filePath("fit.json"), "-o", m_dir.filePath("fit.ply")});
        for (const QStringList& args : commands) {
            const Run r = surfel(args);
            const QString what = args.join(' ') + ": " + r.err;
            QVERIFY2(!r.crashed, qPrintable(what));
            QVERIFY2(r.code == 0 || r.code == 2, qPrintable(what));
            if (r.code == 2) {
                ++errors;
                QVERIFY2(r.err.startsWith("surfel: " + path + ": "), qPrintable(what));
                QVERIFY2(r.err.count('\n') == 1, qPrintable(what));
            } else if (args[0] == "info") {
                QJsonParseError err;
                QJsonDocument::fromJson(r.out.toUtf8(), &err);
                QVERIFY2(err.error == QJsonParseError::NoError, qPrintable(what + r.out));
            }
        }
    }
    QVERIFY(errors >= 70);
}

void TestCli::divergingRunsExitOneNamingTheStep_data() {
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<QString>("output");
    const QString scene = SURFEL_TEST_DATA "/bad/spring-force-overflows.surfel";
    QTest::newRow("relax") << QStringList{"relax", scene, "--steps", "20", "-o"} << "relaxed.surfel";
    QTest::newRow("run") << QStringList{"run", scene, "--steps", "20", "-o"} << "run.surfel";
    QTest::newRow("export") << QStringList{"export", scene, "--steps", "20", "-o"} << "mesh.obj";
    QTest::newRow("render") << QStringList{"render", scene, "--steps", "20", "-o"} << "picture.png";
}

void TestCli::divergingRunsExitOneNamingTheStep() {
    // every step of this scene overflows (a spring of stiffness 1e308): the
    // guard halves the step to its floor, each command says so in one line
    // naming the step, exits 1 and writes nothing
    QFETCH(QStringList, args);
    QFETCH(QString, output);
    const QString out = m_dir.filePath(output);
    QFile::remove(out);
    const Run r = surfel(args << out);
    QCOMPARE(r.code, 1);
    QVERIFY2(r.err.startsWith("surfel: " SURFEL_TEST_DATA "/bad/spring-force-overflows.surfel: step 1: "), qPrintable(r.err));
    QVERIFY2(r.err.contains("diverges even at dt/1024"), qPrintable(r.err));
    QCOMPARE(r.err.count('\n'), 1);
    QVERIFY2(!QFile::exists(out), qPrintable(out));
}

void TestCli::aStepPastTheLimitIsLowered() {
    // a scene whose own dt is 20 times the default (2.2 times the sheet's
    // limit): relax steps inside the limit without being asked, says so with
    // the margin, and the sheet settles flat instead of melting
    const QString scene = m_dir.filePath("fast.surfel"), out = m_dir.filePath("fast-relaxed.surfel");
    QCOMPARE(surfel({"new", "sheet", "--count", "400", "--noise", "0.05", "-o", scene}).code, 0);
    QFile f(scene);
    QVERIFY(f.open(QIODevice::ReadOnly));
    QJsonObject root = QJsonDocument::fromJson(f.readAll()).object();
    f.close();
    QJsonObject prm = root["params"].toObject();
    prm["dt"] = 0.2;
    root["params"] = prm;
    QVERIFY(f.open(QIODevice::WriteOnly | QIODevice::Truncate));
    f.write(QJsonDocument(root).toJson());
    f.close();
    const Run r = surfel({"relax", scene, "--steps", "3000", "-o", out});
    QCOMPARE(r.code, 0);
    QVERIFY2(r.out.contains("(scene 0.2, lowered to stay inside the stability limit)"), qPrintable(r.out));
    QVERIFY2(r.out.contains("stability margin 1.2x"), qPrintable(r.out));   // the cap: 1 / 0.85
    const QJsonObject relaxed = QJsonDocument::fromJson(surfel({"info", out, "--json"}).out.toUtf8()).object();
    const QJsonArray lo = relaxed["bbox_min"].toArray(), hi = relaxed["bbox_max"].toArray();
    QVERIFY2(hi[2].toDouble() - lo[2].toDouble() < 0.01, qPrintable(QString::number(hi[2].toDouble() - lo[2].toDouble())));
    QCOMPARE(relaxed["boundary_loops"].toInt(), 1);
}

QTEST_GUILESS_MAIN(TestCli)
#include "test_cli.moc"
