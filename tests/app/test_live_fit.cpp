// SPDX-License-Identifier: GPL-3.0-or-later
// A fitted surface is there to be edited: opened in the editor and left to
// the live simulation for a minute (the solver on its thread, the view
// drawing it), the fit of the shipped torus sample and of three real scans keep
// their components, boundary loops and genus. A minute, not a number of
// steps: that is what a user sees, and how many steps it holds depends on
// the machine (the fits make 8,500 to 290,000 steps a minute by hand).
#include "app/main_window.h"
#include "model/fit.h"
#include "model/io/mesh_io.h"
#include "model/io/scene_file.h"
#include "model/triangulate.h"

#include <QAction>
#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>

using namespace surfel;
using namespace surfel::model;

namespace {
const char* kArchive = "/usr/share/doc/libcgal-dev/data.tar.gz";
constexpr int kLiveMs = 60'000;
}  // namespace

class TestLiveFit : public QObject {
    Q_OBJECT
private slots:
    void fitsHoldTheirTopologyForAMinuteLive_data();
    void fitsHoldTheirTopologyForAMinuteLive();

private:
    QTemporaryDir m_dir;
};

void TestLiveFit::fitsHoldTheirTopologyForAMinuteLive_data() {
    QTest::addColumn<QString>("points");
    // the shipped sample, then three of CGAL's real scans as they are: the
    // kitten (5,210 points with normals, closed, genus 1), the fin (757
    // points with normals, open) and half a face (325 points, open)
    QTest::newRow("torus-3k") << QString(SURFEL_SAMPLES "/torus-3k.xyz");
    QTest::newRow("kitten") << QString("cgal:data/points_3/kitten.xyz");
    QTest::newRow("fin") << QString("cgal:data/points_3/fin90_with_PCA_normals.xyz");
    QTest::newRow("half") << QString("cgal:data/points_3/half.xyz");
}

void TestLiveFit::fitsHoldTheirTopologyForAMinuteLive() {
    QFETCH(QString, points);
    if (points.startsWith("cgal:")) {
        if (!QFileInfo::exists(kArchive)) QSKIP("CGAL's test data is not installed (apt install libcgal-demo)");
        const QString member = points.mid(5);
        QCOMPARE(QProcess::execute("tar", {"xzf", kArchive, "-C", m_dir.path(), member}), 0);
        points = m_dir.filePath(member);
    }
    const Mesh samples = io::importPoints(points);
    FitOptions o;
    o.normals.assign(samples.normals.begin(), samples.normals.end());
    const FitResult fitted = fit(std::vector<Vec3>(samples.vertices.begin(), samples.vertices.end()), o);
    const TopologyReport before = fitted.topology;
    const QString scene = m_dir.filePath(QFileInfo(points).completeBaseName() + ".surfel");
    io::saveScene(fitted.world, scene);

    app::MainWindow window;
    window.setAskBeforeClosing(false);
    window.resize(1024, 700);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QVERIFY(window.openScene(scene));
    app::Document& doc = window.document();
    if (!doc.host().running()) window.action("sim.run")->trigger();
    QVERIFY(doc.host().running());
    const std::uint64_t start = doc.host().steps();
    QTest::qWait(kLiveMs);   // the claim is about a minute of the editor
    window.action("sim.run")->trigger();
    QVERIFY(!doc.host().running());
    QVERIFY2(doc.host().lastError().empty(), doc.host().lastError().c_str());
    const World after = doc.worldNow();
    const std::uint64_t steps = doc.host().steps() - start;
    const TopologyReport t = analyze(triangulate(after));
    qInfo("%s: %d particles; components, loops, genus %d, %d, %d fitted and %d, %d, %d after %llu steps in a minute",
          qPrintable(QFileInfo(points).fileName()), after.particles().size(), before.components, before.boundaryLoops,
          before.genus, t.components, t.boundaryLoops, t.genus, static_cast<unsigned long long>(steps));
    QVERIFY2(steps >= 1000, "the solver hardly ran");   // beside a busy process it still makes thousands
    QCOMPARE(t.components, before.components);
    QCOMPARE(t.boundaryLoops, before.boundaryLoops);
    QCOMPARE(t.genus, before.genus);
}

QTEST_MAIN(TestLiveFit)
#include "test_live_fit.moc"
