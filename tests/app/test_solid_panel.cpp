// SPDX-License-Identifier: GPL-3.0-or-later
// The chosen solid's numbers in the Tool dock, on the offscreen editor: a
// solid placed by the mouse is shown; a typed position, rotation or size is
// the solid's exactly, as one undo step; undo and the mouse change the
// fields; values the solid cannot have are refused.
#include "app/main_window.h"
#include "app/solid_panel.h"
#include "editor_harness.h"
#include "model/io/scene_file.h"
#include "model/scenes/generators.h"

#include <Eigen/Geometry>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QTemporaryDir>
#include <QtTest>
#include <numbers>

using namespace surfel;
using namespace surfel::model;
using namespace surfel::test;

class TestSolidPanel : public QObject {
    Q_OBJECT
private slots:
    void init();
    void cleanup();
    void eulerAnglesAreXThenYThenZ();
    void typedTransformIsTheSolids();
    void fieldsFollowTheMouseAndUndo();
    void sizeFieldsFitTheShape();
    void undoKeyInABoxUndoesTheDocument();

private:
    void open(const World& w);
    QPointF pixelOf(const Vec3& p) const;
    QWidget* view() const { return m_window->view().widget(); }
    QDoubleSpinBox* box(const QString& name) const {
        auto* b = m_window->findChild<QDoubleSpinBox*>(name);
        if (!b) qWarning("no box %s", qPrintable(name));
        return b;
    }
    /// Places a solid of the palette's `shape` (its index) under `at`.
    Solid place(int shape, const Vec3& at, double size = 2);
    /// The chosen solid as the world has it (the solver is paused).
    Solid worldSolid(std::uint32_t id) {
        for (const Solid& so : m_window->document().solidsNow())
            if (so.id == id) return so;
        qWarning("no solid %u", id);
        return {};
    }
    int steps() { return m_window->document().undoStack().count(); }
    /// The box shows v as far as its decimals do.
    static bool shows(QDoubleSpinBox* b, double v) { return std::abs(b->value() - v) <= 0.5e-3 + 1e-9; }
    QByteArray worldBytes() {
        World w = m_window->document().worldNow();
        w.setStepCount(0);
        return io::serializeScene(w);
    }

    std::unique_ptr<app::MainWindow> m_window;
    QTemporaryDir m_dir;
    int m_opened = 0;
};

/// Types into a box as a person does, and presses Enter.
void type(QDoubleSpinBox* box, const QString& text) {
    box->setFocus();
    box->selectAll();
    QTest::keyClicks(box, text);
    QTest::keyClick(box, Qt::Key_Return);
}

bool samePose(const Solid& a, const Solid& b) {
    return a.position == b.position && a.frame.coeffs() == b.frame.coeffs() && a.size == b.size;
}

void TestSolidPanel::init() {
    m_window = std::make_unique<app::MainWindow>();
    m_window->setAskBeforeClosing(false);
    m_window->resize(1100, 760);
    m_window->show();
    QVERIFY(QTest::qWaitForWindowExposed(m_window.get()));
    m_window->action("sim.run")->trigger();   // paused: only the test changes the world
    QVERIFY(!m_window->document().host().running());
}

void TestSolidPanel::cleanup() { m_window.reset(); }

void TestSolidPanel::open(const World& w) {
    const QString path = m_dir.filePath(QString("scene%1.surfel").arg(m_opened++));
    io::saveScene(w, path);
    QVERIFY(m_window->openScene(path));
    QVERIFY(!m_window->document().host().running());
    views::Camera& cam = m_window->view().camera();
    cam.yaw = -M_PI / 2;
    cam.pitch = 1.55;   // from above
    m_window->view().frameAll();
    m_window->view().refresh();
    settle(*m_window);
}

QPointF TestSolidPanel::pixelOf(const Vec3& p) const {
    const Vec3 s = m_window->view().camera().project(p);
    return QPointF(s.x(), s.y()) / view()->devicePixelRatioF();
}

Solid TestSolidPanel::place(int shape, const Vec3& at, double size) {
    m_window->findChild<QComboBox*>("tool.solid.shape")->setCurrentIndex(shape);
    m_window->findChild<QDoubleSpinBox*>("tool.solid.size")->setValue(size);
    const std::size_t before = m_window->document().solidsNow().size();
    settle(*m_window);   // the tool picks in what the view shows
    click(view(), pixelOf(at));
    settle(*m_window);
    const std::vector<Solid> solids = m_window->document().solidsNow();
    if (solids.size() != before + 1) qWarning("no solid was placed");
    return solids.empty() ? Solid() : solids.back();
}

void TestSolidPanel::eulerAnglesAreXThenYThenZ() {
    using Eigen::AngleAxisd;
    const double d = std::numbers::pi / 180;
    // about the fixed world axes, x first: a quarter turn about x takes y to z
    QVERIFY((app::frameFromEuler(Vec3(90, 0, 0)) * Vec3::UnitY() - Vec3::UnitZ()).norm() < 1e-12);
    QVERIFY((app::frameFromEuler(Vec3(0, 90, 0)) * Vec3::UnitZ() - Vec3::UnitX()).norm() < 1e-12);
    QVERIFY((app::frameFromEuler(Vec3(0, 0, 90)) * Vec3::UnitX() - Vec3::UnitY()).norm() < 1e-12);
    // x then y: the x turn is applied first (y after it, about the world's y)
    QVERIFY((app::frameFromEuler(Vec3(90, 90, 0)) * Vec3::UnitY() - Vec3::UnitX()).norm() < 1e-12);
    const Quat byHand(AngleAxisd(45 * d, Vec3::UnitZ()) * AngleAxisd(-20 * d, Vec3::UnitY()) * AngleAxisd(30 * d, Vec3::UnitX()));
    QVERIFY(app::frameFromEuler(Vec3(30, -20, 45)).angularDistance(byHand) < 1e-12);
    // the angles back, in their ranges
    for (const Vec3& a : {Vec3(30, -20, 45), Vec3(-170, 80, 179), Vec3(0, 0, 0), Vec3(120, -45, -90)})
        QVERIFY2((app::eulerOf(app::frameFromEuler(a)) - a).norm() < 1e-9, qPrintable(QString("%1 %2 %3").arg(a.x()).arg(a.y()).arg(a.z())));
    // gimbal lock: x is 0 and the frame is kept
    const Quat locked = app::frameFromEuler(Vec3(25, 90, 10));
    const Vec3 back = app::eulerOf(locked);
    QCOMPARE(back.x(), 0.0);
    QVERIFY(app::frameFromEuler(back).angularDistance(locked) < 1e-9);
}

void TestSolidPanel::typedTransformIsTheSolids() {
    open(scenes::hexSheet(400));
    const QByteArray start = worldBytes();
    m_window->selectTool("solid");
    const Solid placed = place(3, Vec3(1, 1, 0));   // a box
    QCOMPARE(placed.shape, SolidShape::Box);
    // the dock shows it: what it is, where, and its half widths
    auto* what = m_window->findChild<QLabel*>("solid.what");
    QVERIFY(what && what->isVisible());
    QVERIFY2(what->text().contains("box") && what->text().contains("shaper"), qPrintable(what->text()));
    for (int a = 0; a < 3; ++a) {
        QVERIFY(shows(box(QString("solid.position.%1").arg("xyz"[a])), placed.position[a]));
        QVERIFY(shows(box(QString("solid.size.%1").arg(a)), 2));
    }
    QCOMPARE(steps(), 1);
    std::vector<Solid> states{placed};
    // the solid after a committed value, kept to undo back to
    auto changed = [&]() -> Solid {
        states.push_back(worldSolid(placed.id));
        return states.back();
    };

    // position: the typed coordinate, the others as they were
    type(box("solid.position.x"), "3.25");
    Solid now = changed();
    QCOMPARE(steps(), int(states.size()));   // one undo step: position x
    QCOMPARE(now.position, Vec3(3.25, placed.position.y(), placed.position.z()));
    QVERIFY(now.frame.angularDistance(placed.frame) < 1e-12);
    QCOMPARE(now.size, placed.size);
    type(box("solid.position.z"), "-1.5");
    now = changed();
    QCOMPARE(steps(), int(states.size()));   // one undo step: position z
    QCOMPARE(now.position, Vec3(3.25, placed.position.y(), -1.5));
    QCOMPARE(box("solid.position.x")->value(), 3.25);

    // rotation: x, then y, then z, each one step; the frame is Rz Ry Rx of the typed angles
    type(box("solid.rotation.x"), "30");
    changed();
    QCOMPARE(steps(), int(states.size()));   // one undo step: rotation x
    type(box("solid.rotation.y"), "-20");
    changed();
    QCOMPARE(steps(), int(states.size()));   // one undo step: rotation y
    type(box("solid.rotation.z"), "45");
    now = changed();
    QCOMPARE(steps(), int(states.size()));   // one undo step: rotation z
    using Eigen::AngleAxisd;
    const double d = std::numbers::pi / 180;
    const Quat expected(AngleAxisd(45 * d, Vec3::UnitZ()) * AngleAxisd(-20 * d, Vec3::UnitY()) * AngleAxisd(30 * d, Vec3::UnitX()));
    QVERIFY2(now.frame.angularDistance(expected) < 1e-12, qPrintable(QString("off by %1 rad").arg(now.frame.angularDistance(expected))));
    QCOMPARE(now.position, Vec3(3.25, placed.position.y(), -1.5));   // turned about its centre
    QCOMPARE(box("solid.rotation.x")->value(), 30.0);
    QCOMPARE(box("solid.rotation.y")->value(), -20.0);
    QCOMPARE(box("solid.rotation.z")->value(), 45.0);

    // size: half widths, each its own
    type(box("solid.size.0"), "1.5");
    changed();
    QCOMPARE(steps(), int(states.size()));   // one undo step: size x
    type(box("solid.size.2"), "0.75");
    now = changed();
    QCOMPARE(steps(), int(states.size()));   // one undo step: size z
    QCOMPARE(now.size, Vec3(1.5, 2, 0.75));
    QVERIFY(now.frame.angularDistance(expected) < 1e-12);

    // refused: no size of zero or less, no text that is not a number
    const int before = steps();
    for (const char* bad : {"0", "-0", "-", "nan", "abc", "0.0000"}) {
        type(box("solid.size.1"), bad);
        QVERIFY2(steps() == before, bad);
        QCOMPARE(worldSolid(placed.id).size, Vec3(1.5, 2, 0.75));
        QVERIFY2(box("solid.size.1")->value() == 2, bad);   // the box keeps the solid's value
    }
    QVERIFY(box("solid.size.1")->minimum() > 0);
    type(box("solid.position.y"), "nan");
    QCOMPARE(steps(), before);
    QTest::keyClick(box("solid.rotation.x"), Qt::Key_Return);   // Enter alone changes nothing
    QCOMPARE(steps(), before);
    QCOMPARE(worldSolid(placed.id).position, now.position);

    // undo goes back one value at a time, the fields with it; redo forward
    for (int k = int(states.size()) - 2; k >= 0; --k) {
        m_window->action("edit.undo")->trigger();
        const Solid back = worldSolid(placed.id);
        QVERIFY2(samePose(back, states[k]), qPrintable(QString("undo to state %1").arg(k)));
        for (int a = 0; a < 3; ++a) {
            QVERIFY(shows(box(QString("solid.position.%1").arg("xyz"[a])), back.position[a]));
            QVERIFY(shows(box(QString("solid.size.%1").arg(a)), back.size[a]));
        }
        const Vec3 angles = app::eulerOf(back.frame);
        for (int a = 0; a < 3; ++a) QVERIFY(shows(box(QString("solid.rotation.%1").arg("xyz"[a])), angles[a]));
    }
    m_window->action("edit.redo")->trigger();
    QVERIFY(samePose(worldSolid(placed.id), states[1]));
    QCOMPARE(box("solid.position.x")->value(), 3.25);
    // back to the start: the add undone too, and the dock says none is chosen
    m_window->action("edit.undo")->trigger();
    m_window->action("edit.undo")->trigger();
    QCOMPARE(worldBytes(), start);
    QVERIFY(!box("solid.position.x")->isVisible());
    QVERIFY(what->text().startsWith("No solid"));
}

void TestSolidPanel::fieldsFollowTheMouseAndUndo() {
    open(scenes::hexSheet(400));
    m_window->selectTool("solid");
    const Solid first = place(1, Vec3(-4, 0, 0), 1.5);   // a sphere
    const Solid second = place(2, Vec3(4, 0, 0), 1.5);   // a cylinder, chosen as placed
    QVERIFY(first.id && second.id && first.id != second.id);
    QVERIFY(shows(box("solid.position.x"), second.position.x()));
    QVERIFY(m_window->findChild<QLabel*>("solid.what")->text().contains("cylinder"));
    // a click on the first chooses it and makes no undo step
    QCOMPARE(steps(), 2);
    settle(*m_window);
    click(view(), pixelOf(first.position));
    QCOMPARE(steps(), 2);
    QVERIFY(samePose(worldSolid(first.id), first));
    QVERIFY(m_window->findChild<QLabel*>("solid.what")->text().contains("sphere"));
    QVERIFY(shows(box("solid.position.x"), first.position.x()));
    QVERIFY(shows(box("solid.size.0"), 1.5));
    // dragged: the fields show where it went
    settle(*m_window);
    drag(view(), pixelOf(first.position), pixelOf(first.position) + QPointF(0, 50), 8);
    const Solid moved = worldSolid(first.id);
    QVERIFY((moved.position - first.position).norm() > 1);
    QCOMPARE(steps(), 3);
    for (int a = 0; a < 3; ++a) QVERIFY(shows(box(QString("solid.position.%1").arg("xyz"[a])), moved.position[a]));
    // dragging the second chooses it: turned with Shift, the rotation fields follow
    const QPointF centre = pixelOf(second.position);
    settle(*m_window);
    drag(view(), centre + QPointF(14, 0), centre + QPointF(0, -14), 8, Qt::ShiftModifier);
    const Solid turned = worldSolid(second.id);
    QVERIFY(turned.frame.angularDistance(second.frame) > 1);
    const Vec3 angles(box("solid.rotation.x")->value(), box("solid.rotation.y")->value(), box("solid.rotation.z")->value());
    QVERIFY2(app::frameFromEuler(angles).angularDistance(turned.frame) < 1e-4, "the rotation fields name the frame");
    // resized with Ctrl+Shift: radius and half length follow
    settle(*m_window);
    drag(view(), centre + QPointF(10, 0), centre + QPointF(20, 0), 8, Qt::ShiftModifier | Qt::ControlModifier);
    const Solid resized = worldSolid(second.id);
    QVERIFY(resized.size.x() > 2.5);
    QVERIFY(shows(box("solid.size.0"), resized.size.x()));
    QVERIFY(shows(box("solid.size.1"), resized.size.z()));
    // undo shows the cylinder as it was before the resize
    m_window->action("edit.undo")->trigger();
    QVERIFY(shows(box("solid.size.0"), 1.5));
    QVERIFY(shows(box("solid.size.1"), 3));   // the palette's cylinder: half length twice the radius
    // removed: none is chosen; undo brings it back into the dock
    settle(*m_window);
    click(view(), centre, Qt::ControlModifier);
    QVERIFY(m_window->findChild<QLabel*>("solid.what")->text().startsWith("No solid"));
    QVERIFY(!box("solid.position.x")->isVisible());
    m_window->action("edit.undo")->trigger();
    QVERIFY(m_window->findChild<QLabel*>("solid.what")->text().contains("cylinder"));
    QVERIFY(box("solid.position.x")->isVisible());
    // another tool hides the panel; the Solid tool shows it again
    m_window->selectTool("heat");
    QVERIFY(!m_window->findChild<QLabel*>("solid.what")->isVisible());
    m_window->selectTool("solid");
    QVERIFY(m_window->findChild<QLabel*>("solid.what")->isVisible());
}

void TestSolidPanel::sizeFieldsFitTheShape() {
    open(scenes::hexSheet(400));
    m_window->selectTool("solid");
    auto label = [&](int f) {
        QWidget* field = box(QString("solid.size.%1").arg(f));
        return field->isVisible() ? field->toolTip() : QString();
    };
    // a sphere has one size, its radius, and stays round
    place(1, Vec3(-5, 0, 0));
    QVERIFY(label(0).contains("radius") && label(1).isEmpty() && label(2).isEmpty());
    std::uint32_t id = m_window->findChild<app::SolidPanel*>()->shownSolid();
    type(box("solid.size.0"), "3");
    QCOMPARE(worldSolid(id).size, Vec3::Constant(3));
    // a cylinder: radius (its cross-section stays round) and half length
    place(2, Vec3(0, 0, 0));
    id = m_window->findChild<app::SolidPanel*>()->shownSolid();
    QVERIFY(label(0).contains("radius") && label(1).contains("length") && label(2).isEmpty());
    type(box("solid.size.0"), "0.5");
    type(box("solid.size.1"), "4");
    QCOMPARE(worldSolid(id).size, Vec3(0.5, 0.5, 4));
    // a torus: centre radius, tube radius and the sweep in degrees
    place(4, Vec3(5, 0, 0));
    id = m_window->findChild<app::SolidPanel*>()->shownSolid();
    QVERIFY(label(2).contains("degrees"));
    QCOMPARE(box("solid.size.2")->value(), 360.0);
    QCOMPARE(box("solid.size.2")->maximum(), 360.0);
    type(box("solid.size.2"), "180");
    type(box("solid.size.1"), "0.5");
    QCOMPARE(worldSolid(id).size, Vec3(2, 0.5, 180 * std::numbers::pi / 180));
    // a plane has no size
    place(0, Vec3(0, 5, 0));
    QVERIFY(label(0).isEmpty() && label(1).isEmpty() && label(2).isEmpty());
    QVERIFY(box("solid.position.x")->isVisible());
}

void TestSolidPanel::undoKeyInABoxUndoesTheDocument() {
    open(scenes::hexSheet(400));
    m_window->activateWindow();
    QVERIFY(QTest::qWaitForWindowActive(m_window.get()));   // the Edit menu's shortcuts need it
    m_window->selectTool("solid");
    const Solid placed = place(1, Vec3(0, 0, 0));
    QDoubleSpinBox* x = box("solid.position.x");
    type(x, "2.5");
    QCOMPARE(worldSolid(placed.id).position.x(), 2.5);
    QCOMPARE(m_window->document().undoStack().index(), 2);
    // the value is committed: Ctrl+Z in the box undoes the move, the field with it
    QTest::keyClick(x, Qt::Key_Z, Qt::ControlModifier);
    QCOMPARE(m_window->document().undoStack().index(), 1);
    QCOMPARE(worldSolid(placed.id).position, placed.position);
    QVERIFY(shows(x, placed.position.x()));
    // while a value is being typed, Ctrl+Z is the box's own
    x->selectAll();
    QTest::keyClicks(x, "7");
    QTest::keyClick(x, Qt::Key_Z, Qt::ControlModifier);
    QCOMPARE(m_window->document().undoStack().index(), 1);
}

QTEST_MAIN(TestSolidPanel)
#include "test_solid_panel.moc"
