// SPDX-License-Identifier: GPL-3.0-or-later
// Every shaping tool driven end to end through mouse events on the
// offscreen editor: the outcome each tool promises, and undo restoring the
// world exactly (ids, flags, heat and solids included).
#include "app/main_window.h"
#include "editor_harness.h"
#include "model/analysis.h"
#include "model/io/scene_file.h"
#include "model/scenes/figures.h"
#include "model/scenes/generators.h"
#include "views/picking.h"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QTemporaryDir>
#include <QtTest>

using namespace surfel;
using namespace surfel::model;

using namespace surfel::test;

class TestTools : public QObject {
    Q_OBJECT
private slots:
    void init();
    void cleanup();
    void everyToolHasAnIconAndSettings();
    void solidToolPlacesMovesAndRemoves();
    void solidToolTurnsAndResizes();
    void torusFromThePalette();
    void moverSolidCarriesParticles();
    void weldJoinsTwoSheets();
    void cutSplitsASheet();
    void creaseMarksTheStroke();
    void stretchGrowsTheSheet();
    void heatPaintsUnderTheBrush();
    void playTimelineRunsAFigure();

private:
    /// Opens a world in the editor, paused, seen from above.
    void open(const World& w, bool fromAbove = true);
    SnapshotPtr settle();
    /// Runs n solver steps and waits for them.
    void run(int n);
    QPointF pixelOf(const Vec3& p) const;
    QWidget* view() const { return m_window->view().widget(); }
    /// The world as a file, less its step counter: undo restores what a stroke
    /// changed, while the simulation's count of steps goes on.
    QByteArray worldBytes() {
        model::World w = m_window->document().worldNow();
        w.setStepCount(0);
        return io::serializeScene(w);
    }
    /// Undoes everything and checks the world is `start` again.
    void undoAllRestores(const QByteArray& start);

    std::unique_ptr<app::MainWindow> m_window;
    QTemporaryDir m_dir;
    int m_opened = 0;
};

void TestTools::init() {
    m_window = std::make_unique<app::MainWindow>();
    m_window->setAskBeforeClosing(false);
    m_window->resize(900, 700);
    m_window->show();
    QVERIFY(QTest::qWaitForWindowExposed(m_window.get()));
    m_window->action("sim.run")->trigger();   // paused: only the tools move particles
    QVERIFY(!m_window->document().host().running());
}

void TestTools::cleanup() { m_window.reset(); }

void TestTools::open(const World& w, bool fromAbove) {
    const QString path = m_dir.filePath(QString("scene%1.surfel").arg(m_opened++));
    io::saveScene(w, path);
    QVERIFY(m_window->openScene(path));
    QVERIFY(!m_window->document().host().running());
    settle();
    views::Camera& cam = m_window->view().camera();
    cam.yaw = -M_PI / 2;
    cam.pitch = fromAbove ? 1.55 : 0.0;
    m_window->view().frameAll();
    m_window->view().refresh();
    settle();
}

SnapshotPtr TestTools::settle() { return surfel::test::settle(*m_window); }

void TestTools::run(int n) {
    model::SolverHost& host = m_window->document().host();
    const std::uint64_t target = host.steps() + std::uint64_t(n);
    host.stepOnce(n);
    QTRY_VERIFY_WITH_TIMEOUT(host.steps() >= target, 60000);
    settle();
}

QPointF TestTools::pixelOf(const Vec3& p) const {
    const Vec3 s = m_window->view().camera().project(p);
    return QPointF(s.x(), s.y()) / view()->devicePixelRatioF();
}

void TestTools::undoAllRestores(const QByteArray& start) {
    QUndoStack& undo = m_window->document().undoStack();
    QVERIFY(undo.count() > 0);
    while (undo.canUndo()) m_window->action("edit.undo")->trigger();
    QCOMPARE(worldBytes(), start);
}

void TestTools::everyToolHasAnIconAndSettings() {
    for (const char* name : {"solid", "weld", "cut", "crease", "stretch", "heat"}) {
        QVERIFY2(m_window->selectTool(name), name);
        QAction* a = m_window->action(QString("tool.") + name);
        QVERIFY2(a && !a->icon().isNull(), name);
        QCOMPARE(m_window->currentTool()->name(), QString(name));
        for (const tools::ToolParam& p : m_window->currentTool()->params()) {
            const QString widget = QString("tool.%1.%2").arg(name, p.key);
            QVERIFY2(m_window->findChild<QWidget*>(widget), qPrintable(widget));
        }
    }
    // the dock edits the tool's settings
    m_window->selectTool("heat");
    auto* radius = m_window->findChild<QDoubleSpinBox*>("tool.heat.radius");
    QVERIFY(radius);
    radius->setValue(4.5);
    QCOMPARE(m_window->currentTool()->param("radius"), 4.5);
}

// Shift+drag turns a solid about the view direction by the angle the
// pointer sweeps round its centre; Ctrl+Shift+drag scales it by the ratio of
// the pointer's distances from the centre; each is one undo step.
void TestTools::solidToolTurnsAndResizes() {
    open(scenes::hexSheet(400));
    const QByteArray start = worldBytes();
    m_window->selectTool("solid");
    m_window->findChild<QComboBox*>("tool.solid.shape")->setCurrentIndex(3);   // box
    m_window->findChild<QDoubleSpinBox*>("tool.solid.size")->setValue(2);
    click(view(), pixelOf(Vec3(0, 0, 0)));
    const Solid placed = settle()->solids.front();
    const views::Camera& cam = m_window->view().camera();
    const double dpr = view()->devicePixelRatioF(), depth = cam.project(placed.position).z();
    auto onPlane = [&](QPointF px) -> Vec3 { return views::pointAtDepth(cam, px.x() * dpr, px.y() * dpr, depth) - placed.position; };
    // grab a point of the box off its centre and sweep it a quarter turn
    const QPointF centre = pixelOf(placed.position), from = centre + QPointF(12, 0), to = centre + QPointF(0, -12);
    drag(view(), from, to, 8, Qt::ShiftModifier);
    const Solid turned = settle()->solids.front();
    const Quat expected = (Quat::FromTwoVectors(onPlane(from), onPlane(to)) * placed.frame).normalized();
    QVERIFY2(turned.frame.angularDistance(expected) < 1e-9, qPrintable(QString("off by %1 rad").arg(turned.frame.angularDistance(expected))));
    QVERIFY(turned.frame.angularDistance(placed.frame) > 1.0);   // about a quarter turn
    QVERIFY((turned.position - placed.position).norm() < 1e-12);
    QCOMPARE(turned.size, placed.size);
    // drag away from the centre to twice the distance
    const QPointF near = centre + QPointF(10, 0), far = centre + QPointF(20, 0);
    drag(view(), near, far, 8, Qt::ShiftModifier | Qt::ControlModifier);
    const Solid resized = settle()->solids.front();
    const double factor = onPlane(far).norm() / onPlane(near).norm();
    QVERIFY((resized.size - factor * placed.size).norm() < 1e-9);
    QVERIFY(factor > 1.9 && factor < 2.1);
    QVERIFY(resized.frame.angularDistance(turned.frame) < 1e-12);
    QVERIFY((resized.position - placed.position).norm() < 1e-12);
    QCOMPARE(m_window->document().undoStack().count(), 3);   // add, turn, resize
    m_window->action("edit.undo")->trigger();
    QCOMPARE(settle()->solids.front().size, placed.size);
    undoAllRestores(start);
}

void TestTools::solidToolPlacesMovesAndRemoves() {
    open(scenes::hexSheet(400));
    const QByteArray start = worldBytes();
    m_window->selectTool("solid");
    m_window->findChild<QComboBox*>("tool.solid.shape")->setCurrentIndex(1);   // sphere
    m_window->findChild<QDoubleSpinBox*>("tool.solid.size")->setValue(1.5);
    click(view(), pixelOf(Vec3(1, 1, 0)));
    SnapshotPtr s = settle();
    QCOMPARE(int(s->solids.size()), 1);
    const Solid placed = s->solids.front();
    QVERIFY(placed.shape == SolidShape::Sphere && placed.role == SolidRole::Shaper);
    QVERIFY((placed.position - Vec3(1, 1, 0)).norm() < 0.3);   // on the sheet under the click
    QCOMPARE(placed.size.x(), 1.5);
    // drag it: it follows the pointer in the view plane through its centre
    const QPointF from = pixelOf(placed.position), to = from + QPointF(60, 0);
    drag(view(), from, to, 12);
    s = settle();
    const views::Camera& cam = m_window->view().camera();
    const double dpr = view()->devicePixelRatioF(), depth = cam.project(placed.position).z();
    const Vec3 expected = placed.position + views::pointAtDepth(cam, to.x() * dpr, to.y() * dpr, depth) -
                          views::pointAtDepth(cam, from.x() * dpr, from.y() * dpr, depth);
    QVERIFY((s->solids.front().position - expected).norm() < 1e-9);
    // a shaper: no particle stays inside it after a step
    run(1);
    for (const Vec3& p : settle()->p) QVERIFY(s->solids.front().signedDistance(p) >= 0);
    // Ctrl+click removes it
    click(view(), pixelOf(s->solids.front().position), Qt::ControlModifier);
    QCOMPARE(int(settle()->solids.size()), 0);
    QCOMPARE(m_window->document().undoStack().count(), 3);   // add, move, remove
    undoAllRestores(start);
}

void TestTools::torusFromThePalette() {
    open(scenes::hexSheet(400));
    const QByteArray start = worldBytes();
    m_window->selectTool("solid");
    auto* shape = m_window->findChild<QComboBox*>("tool.solid.shape");
    QCOMPARE(shape->itemText(4), QString("torus"));
    shape->setCurrentIndex(4);
    m_window->findChild<QDoubleSpinBox*>("tool.solid.size")->setValue(3);
    m_window->findChild<QDoubleSpinBox*>("tool.solid.tube")->setValue(1);
    m_window->findChild<QDoubleSpinBox*>("tool.solid.sweep")->setValue(180);
    click(view(), pixelOf(Vec3::Zero()));
    const Solid placed = settle()->solids.front();
    QVERIFY(placed.shape == SolidShape::Torus);
    QVERIFY((placed.size - Vec3(3, 1, M_PI)).norm() < 1e-12);   // r0 = 1: centre radius, tube, half a turn
    QVERIFY(placed.problems().empty());
    // its ring faces the camera, so it lies across the sheet seen from above
    QVERIFY(std::abs((placed.frame * Vec3::UnitZ()).dot(-m_window->view().camera().forward())) > 1 - 1e-9);
    // a shaper: after a step no particle is inside its tube
    run(1);
    int near = 0;
    for (const Vec3& p : settle()->p) {
        QVERIFY(placed.signedDistance(p) >= 0);
        near += placed.signedDistance(p) < 1;
    }
    QVERIFY(near > 5);   // and the half ring did reach the sheet
    undoAllRestores(start);
}

void TestTools::moverSolidCarriesParticles() {
    open(scenes::hexSheet(400));
    const QByteArray start = worldBytes();
    m_window->selectTool("solid");
    m_window->findChild<QComboBox*>("tool.solid.shape")->setCurrentIndex(3);   // box
    m_window->findChild<QComboBox*>("tool.solid.role")->setCurrentIndex(2);    // mover
    m_window->findChild<QDoubleSpinBox*>("tool.solid.size")->setValue(2);
    click(view(), pixelOf(Vec3::Zero()));
    const SnapshotPtr before = settle();
    const Solid box = before->solids.front();
    std::set<ParticleId> inside;
    for (int i = 0; i < before->size(); ++i)
        if (box.signedDistance(before->p[i]) < 0) inside.insert(before->id[i]);
    QVERIFY(inside.size() > 5);
    drag(view(), pixelOf(box.position), pixelOf(box.position) + QPointF(80, 0), 12);
    const SnapshotPtr after = settle();
    const Vec3 shift = after->solids.front().position - box.position;
    QVERIFY(shift.norm() > 2);
    for (int i = 0; i < after->size(); ++i) {
        const int k = int(std::find(before->id.begin(), before->id.end(), after->id[i]) - before->id.begin());
        const Vec3 expect = inside.count(after->id[i]) ? Vec3(before->p[k] + shift) : before->p[k];
        QVERIFY((after->p[i] - expect).norm() < 1e-9);
    }
    undoAllRestores(start);
}

void TestTools::weldJoinsTwoSheets() {
    World w;
    scenes::appendSheet(w, 8, 8, Vec3::Zero());
    scenes::appendSheet(w, 8, 8, Vec3(0, 8 * std::sqrt(3.0) / 2 + 3, 0));   // 3 r0 beyond the lattice
    open(w);
    const QByteArray start = worldBytes();
    QCOMPARE(connectedComponents(settle()->p, 1.5), 2);
    m_window->selectTool("weld");
    const Vec3 grab = settle()->p[100];   // a particle of the second sheet
    drag(view(), pixelOf(grab), pixelOf(grab - Vec3(0, 2.7, 0)), 12);
    QCOMPARE(m_window->document().undoStack().count(), 1);
    run(600);
    const SnapshotPtr s = settle();
    const SpacingStats st = spacingStats(nearestDistances(s->p));
    qInfo("welded: %d components, spacing %.3f +- %.3f, widest %.3f", connectedComponents(s->p, 1.5), st.mean, st.stddev,
          st.max);
    QCOMPARE(connectedComponents(s->p, 1.5), 1);
    QVERIFY(st.max < 1.5 && st.stddev < 0.1);
    for (std::uint8_t f : s->flags) QVERIFY(!(f & ParticleFlag::Fixed));   // released after the stroke
    undoAllRestores(start);
}

void TestTools::cutSplitsASheet() {
    open(scenes::hexSheet(400));
    const QByteArray start = worldBytes();
    m_window->selectTool("cut");
    drag(view(), pixelOf(Vec3(0.3, -12, 0)), pixelOf(Vec3(0.3, 12, 0)), 24);
    run(300);
    const SnapshotPtr s = settle();
    std::vector<int> label;
    QCOMPARE(connectedComponents(s->p, 1.5, &label), 2);
    // the pieces lie either side of the stroke, apart by more than the cutoff
    double gap = 1e9;
    for (int i = 0; i < s->size(); ++i)
        for (int j = 0; j < s->size(); ++j)
            if (label[i] != label[j]) gap = std::min(gap, (s->p[i] - s->p[j]).norm());
    qInfo("cut: gap between the pieces %.3f r0", gap);
    QVERIFY(gap > 2.5);
    undoAllRestores(start);
}

void TestTools::creaseMarksTheStroke() {
    open(scenes::hexSheet(400));
    const QByteArray start = worldBytes();
    m_window->selectTool("crease");
    const Vec3 a(-6, 0.2, 0), b(6, 0.2, 0);
    drag(view(), pixelOf(a), pixelOf(b), 20);
    SnapshotPtr s = settle();
    int creased = 0;
    for (int i = 0; i < s->size(); ++i)
        if (s->flags[i] & ParticleFlag::Unoriented) {
            ++creased;
            QVERIFY(std::abs(s->p[i].y() - 0.2) < 0.6 + 0.05);   // within the half width of the line
            QVERIFY(std::abs(s->p[i].x()) < 6.7);
        }
    QVERIFY(creased >= 10);
    // Shift uncreases
    drag(view(), pixelOf(a), pixelOf(b), 20, Qt::ShiftModifier);
    s = settle();
    for (std::uint8_t f : s->flags) QVERIFY(!(f & ParticleFlag::Unoriented));
    undoAllRestores(start);
}

void TestTools::stretchGrowsTheSheet() {
    open(scenes::hexSheet(400), /*fromAbove=*/false);   // from the side: dragging up lifts the sheet
    const QByteArray start = worldBytes();
    const int before = settle()->size();
    m_window->selectTool("stretch");
    const Vec3 centre = settle()->p[210];
    drag(view(), pixelOf(centre), pixelOf(centre + Vec3(0, 0, 4)), 30);
    const SnapshotPtr s = settle();
    double top = -1e9;
    for (const Vec3& p : s->p) top = std::max(top, p.z());
    qInfo("stretch: %d -> %d particles, top at %.2f", before, s->size(), top);
    QVERIFY(top > 3.5);
    QVERIFY(s->size() > before + 5);
    QCOMPARE(connectedComponents(s->p, 1.5), 1);   // pulled, not torn
    QCOMPARE(m_window->document().undoStack().count(), 1);
    undoAllRestores(start);
}

void TestTools::heatPaintsUnderTheBrush() {
    open(scenes::hexSheet(400));
    const QByteArray start = worldBytes();
    m_window->selectTool("heat");
    m_window->findChild<QDoubleSpinBox*>("tool.heat.radius")->setValue(2);
    m_window->findChild<QDoubleSpinBox*>("tool.heat.amount")->setValue(0.8);
    drag(view(), pixelOf(Vec3(-3, 0, 0)), pixelOf(Vec3(3, 0, 0)), 12);
    const SnapshotPtr s = settle();
    int hot = 0;
    for (int i = 0; i < s->size(); ++i) {
        if (s->heat[i] <= 0) continue;
        ++hot;
        QCOMPARE(s->heat[i], 0.8f);
        QVERIFY(std::abs(s->p[i].y()) < 2.3 && std::abs(s->p[i].x()) < 5.3);   // under the brush's path
    }
    QVERIFY(hot > 20);
    undoAllRestores(start);
}

void TestTools::playTimelineRunsAFigure() {
    open(scenes::cutScene());
    m_window->action("sim.playTimeline")->setChecked(false);
    m_window->action("sim.playTimeline")->trigger();   // plays, and runs the solver
    QVERIFY(m_window->document().host().running());
    QTRY_VERIFY_WITH_TIMEOUT(!settle()->playing, 60000);
    const SnapshotPtr s = settle();
    QCOMPARE(s->timelineClock, s->timelineEnd + 1);
    QCOMPARE(connectedComponents(s->p, 1.5), 2);
}

QTEST_MAIN(TestTools)
#include "test_tools.moc"
