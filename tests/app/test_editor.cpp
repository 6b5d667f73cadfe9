// SPDX-License-Identifier: GPL-3.0-or-later
// The editor driven as a person drives it, offscreen: mouse events on the
// real view (the software view draws OSMesa images there), menus by name.
#include "app/jobs.h"
#include "app/main_window.h"
#include "app/solver_panel.h"
#include "app/undo_state.h"
#include "editor_harness.h"
#include "model/io/scene_file.h"
#include "model/scenes/generators.h"
#include "views/picking.h"
#include "views/software_view.h"

#include <QCheckBox>
#include <QComboBox>
#include <QSpinBox>
#include <QStatusBar>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QTemporaryDir>
#include <QTextStream>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <QtTest>
#include <sys/stat.h>

using namespace surfel;
using namespace surfel::model;

using namespace surfel::test;

class TestEditor : public QObject {
    Q_OBJECT
private slots:
    void init();
    void cleanup();
    void dockEditsKeepOtherParametersExact();
    void viewWorksWithoutGl();
    void clickAddsAtTheInferredDepth();
    void dragMovesTheSelection();
    void deleteUndoRedoRestoreExactly();
    void saveOpenRoundTrip();
    void renderModesSwitch();
    void badParametersAreRejected();
    void everyDockFieldRefusesInvalidValues_data();
    void everyDockFieldRefusesInvalidValues();
    void dockEnterOnAnUnchangedBoxIsNoEdit();
    void dockTakesTypedNumbersWhole();
    void undoHistoryIsCapped();
    void theNewestUndoStepStaysOverBudget();
    void undoKeepsWhatAStrokeChanged();
    void exportRunsInTheBackgroundAndCancels();
    void importPointsFitUndo();
    void badFilesGiveAnErrorAndKeepTheScene();
    void solverPanelPlotsAndTheAdaptiveStepFollowsTheLimit();
    void adaptiveSpacingIsSetInTheWorldDockAndUndone();
    void releaseHoldsLetsTheSelectionGo();

private:
    /// Applies pending edits and lets the view take the newest snapshot.
    SnapshotPtr settle();
    QPointF pixelOf(int index) const;
    std::unique_ptr<app::MainWindow> m_window;
    QTemporaryDir m_dir;
};

void TestEditor::init() {
    m_window = std::make_unique<app::MainWindow>();
    m_window->setAskBeforeClosing(false);
    m_window->show();
    QVERIFY(QTest::qWaitForWindowExposed(m_window.get()));
    m_window->action("sim.run")->trigger();   // pause: edits alone move particles
    QVERIFY(!m_window->document().host().running());
    settle();
}

void TestEditor::cleanup() { m_window.reset(); }

SnapshotPtr TestEditor::settle() { return surfel::test::settle(*m_window); }

QPointF TestEditor::pixelOf(int index) const {
    const Vec3 s = m_window->view().camera().project(m_window->view().currentSnapshot()->p[index]);
    return QPointF(s.x(), s.y()) / m_window->view().widget()->devicePixelRatioF();
}

void TestEditor::viewWorksWithoutGl() {
    auto* sw = dynamic_cast<views::SoftwareView*>(&m_window->view());
    QVERIFY2(sw, "offscreen has no GL: the editor must use the software view");
    QTRY_VERIFY(!sw->image().isNull());
    QVERIFY(sw->status().isEmpty());
    QCOMPARE(settle()->size(), 400);
}

void TestEditor::clickAddsAtTheInferredDepth() {
    const SnapshotPtr before = settle();
    QVERIFY(m_window->selectTool("add"));
    const QPointF at = pixelOf(210) + QPointF(6, 4);   // between particles near the middle
    click(m_window->view().widget(), at);
    const SnapshotPtr after = settle();
    QCOMPARE(after->size(), before->size() + 1);
    const std::set<ParticleId> old(before->id.begin(), before->id.end());
    int added = -1;
    for (int i = 0; i < after->size(); ++i)
        if (!old.count(after->id[i])) added = i;
    QVERIFY(added >= 0);
    // its depth agrees with its screen neighbours' (the nearest six)
    const views::Camera& cam = m_window->view().camera();
    std::vector<std::pair<double, double>> near;   // screen distance, depth
    const Vec3 a = cam.project(after->p[added]);
    for (int i = 0; i < before->size(); ++i) {
        const Vec3 q = cam.project(before->p[i]);
        near.push_back({std::hypot(q.x() - a.x(), q.y() - a.y()), q.z()});
    }
    std::sort(near.begin(), near.end());
    double mean = 0;
    for (int k = 0; k < 6; ++k) mean += near[k].second / 6;
    const double dpr = m_window->view().widget()->devicePixelRatioF();
    qInfo("added at depth %.4f, neighbours at %.4f; pixel %.2f %.2f vs click %.2f %.2f; inferred %.4f; cam %dx%d widget %dx%d",
          a.z(), mean, a.x(), a.y(), at.x() * dpr, at.y() * dpr,
          views::inferDepth(*before, cam, at.x() * dpr, at.y() * dpr), cam.width, cam.height,
          m_window->view().widget()->width(), m_window->view().widget()->height());
    // it lies on the surface: within 0.05 r0 of the plane through the six
    // particles nearest to it (the depth is fitted through the six nearest
    // on screen; their mean depth, used before, put it 0.11 r0 off this
    // oblique view's sheet when they did not surround the click)
    std::vector<std::pair<double, Vec3>> around;
    for (const Vec3& p : before->p) around.push_back({(p - after->p[added]).norm(), p});
    std::sort(around.begin(), around.end(), [](const auto& l, const auto& r) { return l.first < r.first; });
    Vec3 centre = Vec3::Zero();
    for (int k = 0; k < 6; ++k) centre += around[k].second / 6;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int k = 0; k < 6; ++k) cov += (around[k].second - centre) * (around[k].second - centre).transpose();
    const Vec3 normal = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
    const double off = std::abs((after->p[added] - centre).dot(normal));
    qInfo("added %.4f r0 off the plane of its six nearest", off);
    QVERIFY(off < 0.05 * after->params.r0);
    QVERIFY(m_window->isWindowModified());
}

void TestEditor::dragMovesTheSelection() {
    const SnapshotPtr before = settle();
    const int i = 150;
    const ParticleId id = before->id[i];
    QVERIFY(m_window->selectTool("select"));
    click(m_window->view().widget(), pixelOf(i));
    QCOMPARE(m_window->document().selection(), std::set<ParticleId>{id});
    QVERIFY(m_window->selectTool("move"));
    const QPointF from = pixelOf(i), to = from + QPointF(40, -15);
    drag(m_window->view().widget(), from, to);
    const SnapshotPtr after = settle();
    const views::Camera& cam = m_window->view().camera();
    const double depth = cam.project(before->p[i]).z(), dpr = m_window->view().widget()->devicePixelRatioF();
    const Vec3 expected = views::pointAtDepth(cam, to.x() * dpr, to.y() * dpr, depth) -
                          views::pointAtDepth(cam, from.x() * dpr, from.y() * dpr, depth);
    int j = -1;
    for (int k = 0; k < after->size(); ++k)
        if (after->id[k] == id) j = k;
    const Vec3 moved = after->p[j] - before->p[i];
    qInfo("moved by %.4f %.4f %.4f, expected %.4f %.4f %.4f", moved.x(), moved.y(), moved.z(), expected.x(),
          expected.y(), expected.z());
    QVERIFY((moved - expected).norm() < 1e-9);
    QVERIFY(!(after->flags[j] & ParticleFlag::Fixed));   // unpinned after the stroke
    QCOMPARE(m_window->document().undoStack().count(), 1);   // one step per stroke
}

void TestEditor::deleteUndoRedoRestoreExactly() {
    app::Document& doc = m_window->document();
    const QByteArray start = io::serializeScene(doc.worldNow());
    // add, move, delete
    m_window->selectTool("add");
    click(m_window->view().widget(), pixelOf(100) + QPointF(5, 5));
    settle();
    m_window->selectTool("move");
    drag(m_window->view().widget(), pixelOf(20), pixelOf(20) + QPointF(30, 0));
    settle();
    doc.selection() = {settle()->id[60]};
    m_window->action("edit.delete")->trigger();
    const SnapshotPtr end = settle();
    QCOMPARE(end->size(), 400);
    const QByteArray finish = io::serializeScene(doc.worldNow());
    QCOMPARE(doc.undoStack().count(), 3);
    for (int k = 0; k < 3; ++k) m_window->action("edit.undo")->trigger();
    QCOMPARE(io::serializeScene(doc.worldNow()), start);
    for (int k = 0; k < 3; ++k) m_window->action("edit.redo")->trigger();
    QCOMPARE(io::serializeScene(doc.worldNow()), finish);
}

// Stretch leaves what it pulled held by springs; Surface > Release Holds
// lets the selection's go, then (nothing selected) every one, each one
// undo step, and the particles let go move again with the solver.
void TestEditor::releaseHoldsLetsTheSelectionGo() {
    app::Document& doc = m_window->document();
    m_window->selectTool("stretch");
    drag(m_window->view().widget(), pixelOf(210), pixelOf(210) + QPointF(0, -60));
    settle();
    const std::vector<Spring> held = doc.worldNow().springs();
    QVERIFY(held.size() > 10);
    doc.selection() = {held[3].id, held[4].id};
    m_window->action("surface.releaseHolds")->trigger();
    std::vector<Spring> left = doc.worldNow().springs();
    QCOMPARE(left.size(), held.size() - 2);
    for (const Spring& sp : left) QVERIFY(sp.id != held[3].id && sp.id != held[4].id);
    doc.selection().clear();
    m_window->action("surface.releaseHolds")->trigger();
    QVERIFY(doc.worldNow().springs().empty());
    QCOMPARE(doc.undoStack().count(), 3);   // the pull and the two releases
    m_window->action("surface.releaseHolds")->trigger();   // nothing held: no step
    QCOMPARE(doc.undoStack().count(), 3);
    // let go, the pulled sheet moves again: its top sinks
    auto top = [&] {
        const World w = doc.worldNow();
        double z = -1e300;
        for (const Vec3& p : w.particles().p) z = std::max(z, p.z());
        return z;
    };
    const double topHeld = top();
    doc.host().runSteps(300);
    QVERIFY(top() < topHeld - 0.1);
    for (int k = 0; k < 2; ++k) m_window->action("edit.undo")->trigger();
    QCOMPARE(int(doc.worldNow().springs().size()), int(held.size()));
}

void TestEditor::saveOpenRoundTrip() {
    m_window->selectTool("add");
    click(m_window->view().widget(), pixelOf(100) + QPointF(5, 5));
    settle();
    QVERIFY(m_window->isWindowModified());
    const QString path = m_dir.filePath("edited.surfel");
    QVERIFY(m_window->saveTo(path));
    QVERIFY(!m_window->isWindowModified());
    QVERIFY(m_window->windowTitle().startsWith("edited.surfel"));
    // compared with what the file holds (read on its own), not with a world
    // the solver may have stepped since the save; paused (init), the
    // reopened world is the one read
    const QByteArray saved = io::serializeScene(io::loadScene(path));
    QVERIFY(!m_window->document().host().running());
    QVERIFY(m_window->openScene(path));
    QVERIFY(!m_window->document().host().running());   // the run state carries over
    QCOMPARE(io::serializeScene(m_window->document().worldForFile()), saved);
    QCOMPARE(settle()->size(), 401);
    QVERIFY(!m_window->openScene(m_dir.filePath("missing.surfel")));   // a clear error, the scene stays
    QVERIFY(m_window->lastError().contains("missing.surfel"));
    QCOMPARE(settle()->size(), 401);
}

void TestEditor::renderModesSwitch() {
    auto* sw = dynamic_cast<views::SoftwareView*>(&m_window->view());
    QVERIFY(sw);
    QTRY_VERIFY(!sw->image().isNull());
    const QImage smooth = sw->image();
    m_window->action("view.wireframe")->trigger();
    QCOMPARE(m_window->view().mode(), render::RenderMode::Wireframe);
    QTRY_VERIFY(sw->image() != smooth);
    const QImage wire = sw->image();
    m_window->action("view.points")->trigger();
    QCOMPARE(m_window->view().mode(), render::RenderMode::Points);
    QTRY_VERIFY(sw->image() != wire);
}

void TestEditor::badParametersAreRejected() {
    auto* b = m_window->findChild<QDoubleSpinBox*>("param.psi_b");
    QVERIFY(b);
    b->setValue(3);   // b > a: invalid for the anisotropic weight
    emit b->editingFinished();
    QVERIFY(m_window->lastError().contains("b < a"));
    QCOMPARE(m_window->document().worldNow().params().psiB, 0.5);
    QCOMPARE(b->value(), 0.5);   // the field shows the value in force
}

// Every box of the World dock, typed into as a person does (select all,
// type, Enter). A box takes any number as typed; a value the world's
// validation refuses (Params::problems, which the scene reader and
// World::setParams share) leaves the parameters as they were, shows the
// reason and adds no undo step. `reason` empty: the box cannot hold the
// text at all (not a number), so nothing is reported.
void TestEditor::everyDockFieldRefusesInvalidValues_data() {
    QTest::addColumn<QString>("box");
    QTest::addColumn<QString>("typed");
    QTest::addColumn<QString>("reason");
    QTest::addColumn<bool>("floatKernel");   // a scene with the float kernel first
    const std::pair<const char*, const char*> positive[] = {
        {"param.r0", "r0 must be"}, {"param.psi_a", "psi_a must be"}, {"param.psi_b", "psi_b must be"},
        {"param.dt", "dt must be"}, {"param.spacing_min_scale", "spacing scales"},
        {"param.spacing_max_scale", "spacing scales"}, {"param.spacing_tolerance", "spacing tolerance"}};
    for (auto [box, reason] : positive) QTest::newRow(box) << box << "0" << reason << false;
    const std::pair<const char*, const char*> nonNegative[] = {
        {"param.alpha_lj", "potential weights"}, {"param.alpha_p", "potential weights"},
        {"param.alpha_n", "potential weights"},  {"param.alpha_c", "potential weights"},
        {"param.damping_v", "damping_v"},        {"param.damping_w", "damping_w"},
        {"param.heat_decay", "heat_decay"},      {"param.stretch_every", "creation intervals"},
        {"param.crowd_every", "creation intervals"}};
    for (auto [box, reason] : nonNegative) QTest::newRow(box) << box << "-1" << reason << false;
    QTest::newRow("param.gravity_z nan") << "param.gravity_z" << "nan" << QString() << false;
    QTest::newRow("psi b above a") << "param.psi_b" << "3" << "b < a" << false;
    QTest::newRow("psi a below b") << "param.psi_a" << "0.2" << "b < a" << false;
    QTest::newRow("finest above coarsest") << "param.spacing_min_scale" << "3" << "min_scale <= max_scale" << false;
    QTest::newRow("coarsest below finest") << "param.spacing_max_scale" << "0.3" << "min_scale <= max_scale" << false;
    QTest::newRow("implicit with the float kernel") << "param.integrator" << "implicit_euler" << "float_kernel" << true;
}

void TestEditor::everyDockFieldRefusesInvalidValues() {
    QFETCH(QString, box);
    QFETCH(QString, typed);
    QFETCH(QString, reason);
    QFETCH(bool, floatKernel);
    app::Document& doc = m_window->document();
    doc.host().setRunning(false);   // compare parameters, never a world the solver keeps stepping
    if (floatKernel) {
        doc.commit("float kernel", [](World& w) {
            Params p = w.params();
            p.floatKernel = true;
            w.setParams(p);
        }, true);
        QVERIFY(doc.worldNow().params().problems().empty());
    }
    const Params before = doc.worldNow().params();
    const int steps = doc.undoStack().count();
    QWidget* w = m_window->findChild<QWidget*>(box);
    QVERIFY2(w, qPrintable(box));
    if (auto* combo = qobject_cast<QComboBox*>(w)) {
        combo->setCurrentIndex(combo->findText(typed));   // a choice, as a click in its list makes it
    } else {
        auto* spin = qobject_cast<QAbstractSpinBox*>(w);
        QVERIFY(spin);
        spin->setFocus();
        spin->selectAll();
        QTest::keyClicks(spin, typed);
        QTest::keyClick(spin, Qt::Key_Return);
    }
    const Params after = doc.worldNow().params();
    QVERIFY2(after.problems().empty(), "an invalid value reached the world");
    if (reason.isEmpty()) {
        // kept out by the box: whatever it shows is what the world has
        if (auto* d = qobject_cast<QDoubleSpinBox*>(w)) QVERIFY(d->value() != typed.toDouble());
        return;
    }
    // (each row starts with a new window: init)
    QVERIFY2(m_window->lastError().contains(reason), qPrintable(m_window->lastError()));
    QVERIFY(m_window->statusBar()->currentMessage().contains(reason));   // where a person sees it
    QCOMPARE(doc.undoStack().count(), steps);
    QCOMPARE(after.psiA, before.psiA);
    QCOMPARE(after.psiB, before.psiB);
    QCOMPARE(after.spacingRule.minScale, before.spacingRule.minScale);
    QCOMPARE(after.spacingRule.maxScale, before.spacingRule.maxScale);
    QCOMPARE(int(after.integrator), int(before.integrator));
    QVERIFY2(after == before, "a refused edit changed a parameter");
    // and the dock shows the values in force again
    if (auto* d = qobject_cast<QDoubleSpinBox*>(w)) QVERIFY(d->value() != typed.toDouble());
    if (auto* i = qobject_cast<QSpinBox*>(w)) QVERIFY(i->value() != typed.toInt());
    if (auto* c = qobject_cast<QComboBox*>(w)) QCOMPARE(c->currentIndex(), int(before.integrator));
}

void TestEditor::dockEnterOnAnUnchangedBoxIsNoEdit() {
    app::Document& doc = m_window->document();
    doc.host().setRunning(false);
    const int steps = doc.undoStack().count();
    for (const char* name : {"param.damping_v", "param.r0", "param.stretch_every"}) {
        auto* spin = m_window->findChild<QAbstractSpinBox*>(name);
        QVERIFY2(spin, name);
        spin->setFocus();
        QTest::keyClick(spin, Qt::Key_Return);
        QCOMPARE(doc.undoStack().count(), steps);
    }
    // a typed change is one step, and typing the same value again none
    auto* damping = m_window->findChild<QDoubleSpinBox*>("param.damping_v");
    for (int round = 0; round < 2; ++round) {
        damping->setFocus();
        damping->selectAll();
        QTest::keyClicks(damping, "3");
        QTest::keyClick(damping, Qt::Key_Return);
        QCOMPARE(doc.worldNow().params().dampingV, 3.0);
        QCOMPARE(doc.undoStack().count(), steps + 1);
    }
}

void TestEditor::dockTakesTypedNumbersWhole() {
    // values the world accepts go in as typed: a box ranged [0, 100] used to
    // keep out the last "0" of "150" and apply 15, and the "-" of "-2000"
    app::Document& doc = m_window->document();
    doc.host().setRunning(false);
    const std::tuple<const char*, const char*, double Params::*> typed[] = {
        {"param.alpha_lj", "150", &Params::alphaLJ},
        {"param.psi_a", "6", &Params::psiA},
        {"param.dt", "2.5", &Params::dt}};
    for (auto [name, text, member] : typed) {
        auto* box = m_window->findChild<QDoubleSpinBox*>(name);
        QVERIFY2(box, name);
        box->setFocus();
        box->selectAll();
        QTest::keyClicks(box, text);
        QTest::keyClick(box, Qt::Key_Return);
        QCOMPARE(doc.worldNow().params().*member, QString(text).toDouble());
    }
    auto* gravity = m_window->findChild<QDoubleSpinBox*>("param.gravity_z");
    gravity->setFocus();
    gravity->selectAll();
    QTest::keyClicks(gravity, "-2000");
    QTest::keyClick(gravity, Qt::Key_Return);
    QCOMPARE(doc.worldNow().params().gravity.z(), -2000.0);
    auto* steps = m_window->findChild<QSpinBox*>("param.stretch_every");
    steps->setFocus();
    steps->selectAll();
    QTest::keyClicks(steps, "200000");
    QTest::keyClick(steps, Qt::Key_Return);
    QCOMPARE(doc.worldNow().params().stretchEvery, 200000);
    QCOMPARE(steps->text(), QString("200000"));
    steps->setValue(0);
    QCOMPARE(steps->text(), QString("off"));   // 0 is shown as off
}

void TestEditor::dockEditsKeepOtherParametersExact() {
    // a fitted scene at r0 = 0.07705 (shown rounded to 9 decimals): an edit
    // of another field changes that field only; r0 = 1e-5 stays too (the
    // dock's range used to stop at 0.001)
    for (double r0 : {0.0770467732554842, 1e-5}) {
        Params p;
        p.r0 = r0;
        const QString path = m_dir.filePath("scaled.surfel");
        io::saveScene(scenes::hexSheet(100, p), path);
        QVERIFY(m_window->openScene(path));
        auto* damping = m_window->findChild<QDoubleSpinBox*>("param.damping_v");
        QVERIFY(damping);
        damping->setValue(3);
        emit damping->editingFinished();
        const Params now = m_window->document().worldNow().params();
        QCOMPARE(now.dampingV, 3.0);
        QCOMPARE(now.r0, r0);
        QCOMPARE(now.dt, Params().dt);
    }
}

namespace {

/// A stroke that adds `n` particles in a row beside the sheet.
void grow(app::Document& doc, int n) {
    doc.commit("grow", [n](World& w) {
        for (int i = 0; i < n; ++i) {
            ParticleInit p;
            p.p = Vec3(0.01 * w.particles().size(), 5, 0);
            w.add(p);
        }
    });
}

/// Waits for the stroke's end to be captured on the solver thread, then
/// lets the interface thread run what that capture queued (the budget).
/// grow(), and every particle moved: the stroke changes the whole world, so
/// its undo step holds a whole copy.
void growAndShift(app::Document& doc, int n) {
    doc.commit("grow", [n](World& w) {
        for (Vec3& x : w.particles().p) x.z() += 1e-3;
        for (int i = 0; i < n; ++i) {
            ParticleInit p;
            p.p = Vec3(0.01 * w.particles().size(), 5, 0);
            w.add(p);
        }
    });
}

void landed(app::Document& doc) {
    doc.host().sync();
    QCoreApplication::processEvents();
}

/// The world's particles, ids and positions, as one number (the solver is
/// paused in these tests, so equal worlds give equal sums).
double fingerprint(const World& w) {
    const ParticleSet& s = w.particles();
    double sum = 0;
    for (int i = 0; i < s.size(); ++i) sum += double(s.id[i]) * (1 + s.p[i].x() + 2 * s.p[i].y() + 3 * s.p[i].z());
    return sum;
}

}  // namespace

void TestEditor::undoHistoryIsCapped() {
    // the README's 512 MiB is the default
    QCOMPARE(app::Document::kUndoBudget, std::size_t(512) << 20);
    QCOMPARE(m_window->document().undoBudget(), std::size_t(512) << 20);
    // a scene that grows and moves stroke by stroke under a 16 MiB budget: the
    // history's bytes never pass it, the oldest steps give up their states
    // first, and the kept ones undo exactly
    app::Document doc(scenes::hexSheet(400));
    doc.host().setRunning(false);
    const std::size_t budget = std::size_t(16) << 20;
    doc.setUndoBudget(budget);
    const int strokes = 40, size = 250;
    std::vector<double> after{fingerprint(doc.worldNow())};   // after[k]: the world after k strokes
    std::size_t most = 0;
    for (int k = 0; k < strokes; ++k) {
        growAndShift(doc, size);
        landed(doc);
        const std::size_t held = doc.undoBytes();   // the newest step's states measured and the budget applied
        most = std::max(most, held);
        QVERIFY2(held <= budget, qPrintable(QString("%1 bytes held, budget %2").arg(held).arg(budget)));
        after.push_back(fingerprint(doc.worldNow()));
    }
    int undone = 0;
    while (doc.canUndo()) {
        doc.undo();
        ++undone;
        // the kept steps are the newest: each undo lands on the world before it
        QCOMPARE(fingerprint(doc.worldNow()), after[strokes - undone]);
    }
    qInfo("%d particles at the end: %d of %d steps kept, at most %.1f of %zu MiB held", 400 + strokes * size, undone,
          strokes, double(most) / (1 << 20), budget >> 20);
    QVERIFY(undone >= 1 && undone < strokes);
    doc.undo();   // past the kept steps: nothing happens
    QCOMPARE(fingerprint(doc.worldNow()), after[strokes - undone]);
    for (int k = 0; k < undone; ++k) doc.redo();
    QCOMPARE(fingerprint(doc.worldNow()), after[strokes]);
}

void TestEditor::theNewestUndoStepStaysOverBudget() {
    // a budget smaller than one step: only the newest keeps its states, and it undoes exactly
    app::Document doc(scenes::hexSheet(400));
    doc.host().setRunning(false);
    doc.setUndoBudget(1024);
    grow(doc, 100);
    grow(doc, 100);
    const double two = fingerprint(doc.worldNow());
    grow(doc, 100);
    landed(doc);
    QVERIFY(doc.undoBytes() > 1024);   // the newest alone passes the budget, and stays
    QVERIFY(doc.canUndo());
    doc.undo();
    QCOMPARE(fingerprint(doc.worldNow()), two);
    QCOMPARE(doc.worldNow().particles().size(), 600);
    QVERIFY(!doc.canUndo());   // the older two gave theirs up
}

void TestEditor::undoKeepsWhatAStrokeChanged() {
    // Ten strokes that each heat 20 of 10,000 particles keep one copy of the
    // world (the first stroke's world before) and the records they touched,
    // not a copy or two per stroke; undo and redo still give every world
    // back whole, in the same order.
    const int n = 10000, strokes = 10;
    app::Document doc(scenes::hexSheet(n));
    doc.host().setRunning(false);
    std::vector<QByteArray> worlds{io::serializeScene(doc.worldNow())};   // worlds[k]: after k strokes
    for (int k = 0; k < strokes; ++k) {
        doc.commit("heat", [k](World& w) {
            for (int i = 0; i < 20; ++i) w.particles().heat[20 * k + i] = 1;
        });
        worlds.push_back(io::serializeScene(doc.worldNow()));
    }
    landed(doc);
    const std::size_t copy = std::size_t(n) * sizeof(app::ParticleRecord);
    const std::size_t held = doc.undoBytes();
    qInfo("%d strokes of 20 particles on %d hold %.3f copies of the world", strokes, n, double(held) / copy);
    QVERIFY2(held >= copy && held < copy + copy / 20, qPrintable(QString("%1 bytes, a copy is %2").arg(held).arg(copy)));

    // a stroke that removes some, adds some and reorders the rest: the
    // order of ids is kept, and the worlds come back byte for byte
    doc.commit("shuffle", [](World& w) {
        ParticleSet& s = w.particles();
        for (int k = 0; k < 50; ++k) s.remove(s.id[k * 7]);
        for (int k = 0; k < 30; ++k) {
            ParticleInit p;
            p.p = Vec3(0.1 * k, 0, 3);
            w.add(p);
        }
        std::vector<int> reversed(s.size());
        for (int i = 0; i < s.size(); ++i) reversed[i] = s.size() - 1 - i;
        s.permute(reversed);
    });
    const World shuffled = doc.worldNow();
    worlds.push_back(io::serializeScene(shuffled));
    for (int k = strokes; k >= 0; --k) {
        doc.undo();
        QCOMPARE(io::serializeScene(doc.worldNow()), worlds[k]);
    }
    for (int k = 1; k <= strokes + 1; ++k) {
        doc.redo();
        QCOMPARE(io::serializeScene(doc.worldNow()), worlds[k]);
    }
    const World again = doc.worldNow();
    QCOMPARE(again.particles().id, shuffled.particles().id);
    QCOMPARE(again.particles().nextId(), shuffled.particles().nextId());

    // a stroke after undoing some keeps against the step below: undoing the
    // new stroke and the older ones still lands on their worlds
    for (int k = 0; k < 4; ++k) doc.undo();
    doc.commit("heat again", [](World& w) { w.particles().heat[9000] = 2; });
    const QByteArray branched = io::serializeScene(doc.worldNow());
    doc.undo();
    QCOMPARE(io::serializeScene(doc.worldNow()), worlds[strokes + 1 - 4]);
    doc.undo();
    QCOMPARE(io::serializeScene(doc.worldNow()), worlds[strokes - 4]);
    doc.redo();
    doc.redo();
    QCOMPARE(io::serializeScene(doc.worldNow()), branched);


    // an empty world after a stroke is a world too, not "the order as before"
    app::Document small(scenes::hexSheet(100));
    small.host().setRunning(false);
    small.commit("clear", [](World& w) {
        w.particles().clear();
        w.touch();
    });
    small.undo();
    QCOMPARE(small.worldNow().particles().size(), 100);
    small.redo();
    QCOMPARE(small.worldNow().particles().size(), 0);

    // a rule a tool left running (Stretch's, after its release) and the ties
    // it holds particles by belong to the world the tool left: undo ends them
    small.undo();
    small.commit("pull", [](World& w) {
        w.setLocalStretch({.around = w.particles().id[0], .from = Vec3::Zero(), .reach = 3, .rule = {}, .until = 1000000});
        w.tethers().push_back({w.particles().id[1], w.particles().p[1], 200});
        w.fadeTethers(1000000);
    });
    QCOMPARE(int(small.worldNow().localStretches().size()), 1);
    QCOMPARE(int(small.worldNow().tethers().size()), 1);
    small.undo();
    QVERIFY(small.worldNow().localStretches().empty());
    QVERIFY(small.worldNow().tethers().empty());
    QCOMPARE(small.worldNow().tetherStrength(), 1.0);
}

void TestEditor::exportRunsInTheBackgroundAndCancels() {
    const QString path = m_dir.filePath("sheet.ply");
    QSignalSpy done(&m_window->jobs(), &app::Jobs::exportFinished);
    m_window->jobs().exportMeshTo(path);
    QVERIFY(done.wait(30000));
    QCOMPARE(done.takeFirst().at(0).toString(), QString());
    QVERIFY(QFileInfo(path).size() > 1000);
    // cancelled before it could write: the old file stays as it was. The
    // world is 40,000 particles, so that its triangulation (a few hundred ms)
    // is still running when the cancel comes right after the start: an
    // export that ignored the cancel would write the new mesh.
    const QByteArray before = [&] { QFile f(path); f.open(QIODevice::ReadOnly); return f.readAll(); }();
    m_window->document().commit("grow", [](World& w) { w = scenes::hexSheet(40000); });
    m_window->jobs().exportMeshTo(path);
    m_window->jobs().cancelExport();
    QVERIFY(done.wait(30000));
    QCOMPARE(done.takeFirst().at(0).toString(), QString("cancelled"));
    QFile f(path);
    QVERIFY(f.open(QIODevice::ReadOnly));
    QCOMPARE(f.readAll(), before);
    // a folder at the path is refused before the triangulation starts
    const QString folder = m_dir.filePath("folder.ply");
    QVERIFY(QDir().mkpath(folder));
    m_window->jobs().exportMeshTo(folder);
    QCOMPARE(done.size(), 1);
    QVERIFY2(done.takeFirst().at(0).toString().startsWith(folder + ": is a folder"), qPrintable(m_window->lastError()));
}

void TestEditor::importPointsFitUndo() {
    // 1200 points of a sphere of radius 3 as XYZ text
    const QString path = m_dir.filePath("ball.xyz");
    {
        QFile f(path);
        QVERIFY(f.open(QIODevice::WriteOnly));
        QTextStream out(&f);
        for (int k = 0; k < 1200; ++k) {
            const double z = 1 - (2 * k + 1.0) / 1200, r = std::sqrt(1 - z * z), phi = 2.399963229728653 * k;
            out << 3 * r * std::cos(phi) + 10 << " " << 3 * r * std::sin(phi) << " " << 3 * z << "\n";
        }
    }
    app::Document& doc = m_window->document();
    // on an empty world the fit takes the points' own spacing
    doc.commit("clear", [](World& w) {
        w.particles().clear();
        w.touch();
    });
    const int before = 0;
    QVERIFY(m_window->jobs().importPointsFrom(path));
    const World imported = doc.worldNow();
    QCOMPARE(imported.particles().size(), before + 1200);
    int markers = 0;
    for (int i = 0; i < imported.particles().size(); ++i) markers += imported.particles().has(i, ParticleFlag::Fixed);
    QCOMPARE(markers, 1200);

    // cancelled: the world is left as it was
    QSignalSpy done(&m_window->jobs(), &app::Jobs::fitFinished);
    m_window->jobs().fitPoints();
    m_window->jobs().cancelFit();
    QVERIFY(done.wait(60000));
    QCOMPARE(done.takeFirst().at(0).toString(), QString("cancelled"));
    QCOMPARE(doc.worldNow().particles().size(), imported.particles().size());

    // fitted: the markers give way to one closed surface near radius 3
    m_window->jobs().fitPoints();
    QVERIFY(done.wait(120000));
    QCOMPARE(done.takeFirst().at(0).toString(), QString());
    const World fitted = doc.worldNow();
    std::vector<Vec3> surface;
    for (int i = 0; i < fitted.particles().size(); ++i) {
        QVERIFY(!fitted.particles().has(i, ParticleFlag::Fixed));
        if ((fitted.particles().p[i] - Vec3(10, 0, 0)).norm() < 4) surface.push_back(fitted.particles().p[i]);
    }
    QCOMPARE(int(surface.size()), fitted.particles().size() - before);
    for (const Vec3& p : surface) QVERIFY(std::abs((p - Vec3(10, 0, 0)).norm() - 3) < 0.05);
    QVERIFY(std::abs(fitted.params().r0 - imported.params().r0) > 1e-6);   // the fit's spacing

    // one undo brings back the markers and the old spacing exactly
    doc.undoStack().undo();
    const World undone = doc.worldNow();
    QCOMPARE(undone.particles().size(), imported.particles().size());
    QCOMPARE(undone.params().r0, imported.params().r0);
    for (int i = 0; i < undone.particles().size(); ++i) {
        const int j = imported.particles().indexOf(undone.particles().id[i]);
        QVERIFY(j >= 0);
        if (imported.particles().has(j, ParticleFlag::Fixed)) QCOMPARE(undone.particles().p[i], imported.particles().p[j]);
    }
    // Import Points undone too: nothing is left to fit, and Fit says so
    doc.undoStack().undo();
    QCOMPARE(doc.worldNow().particles().size(), 0);
    m_window->jobs().fitPoints();
    QCOMPARE(done.takeFirst().at(0).toString(), QString("no points"));
    QVERIFY(m_window->lastError().contains("File > Import Points"));
}

void TestEditor::badFilesGiveAnErrorAndKeepTheScene() {
    // a sample of the malformed-input corpus through the editor's own paths
    settle();
    const QByteArray before = io::serializeScene(m_window->document().worldNow());
    const QString dir = SURFEL_TEST_DATA "/bad/";
    for (const char* name : {"truncated.surfel", "deeply-nested.surfel", "negative-r0.surfel", "duplicate-id.surfel"}) {
        QVERIFY(!m_window->openScene(dir + name));
        QVERIFY2(m_window->lastError().startsWith(dir + name + ": "), qPrintable(m_window->lastError()));
    }
    for (const char* name : {"nan.xyz", "binary-truncated.ply", "damaged-crc.3mf", "header-unknown-keyword.ply"}) {
        QVERIFY(!m_window->jobs().importPointsFrom(dir + name));
        QVERIFY2(m_window->lastError().startsWith(dir + name + ": "), qPrintable(m_window->lastError()));
    }
    // an endless device and a FIFO are refused before a byte is read (a FIFO would block the editor)
    const QString fifo = m_dir.filePath("pipe.surfel");
    QCOMPARE(::mkfifo(QFile::encodeName(fifo).constData(), 0644), 0);
    for (const QString& path : {QString("/dev/zero"), fifo}) {
        QVERIFY(!m_window->openScene(path));
        QVERIFY2(m_window->lastError().startsWith(path + ": is a "), qPrintable(m_window->lastError()));
        QVERIFY(!m_window->jobs().importPointsFrom(path));
        QVERIFY2(m_window->lastError().startsWith(path + ": is a "), qPrintable(m_window->lastError()));
    }
    // a read-only file is not saved over, even by root
    const QString readOnly = m_dir.filePath("read-only.surfel");
    QFile ro(readOnly);
    QVERIFY(ro.open(QIODevice::WriteOnly));
    ro.write("kept");
    ro.close();
    QVERIFY(QFile::setPermissions(readOnly, QFile::ReadOwner));
    QVERIFY(!m_window->saveTo(readOnly));
    QVERIFY2(m_window->lastError().startsWith(readOnly + ": is read-only"), qPrintable(m_window->lastError()));
    QVERIFY(ro.open(QIODevice::ReadOnly));
    QCOMPARE(ro.readAll(), QByteArray("kept"));
    QCOMPARE(io::serializeScene(m_window->document().worldNow()), before);   // the open scene is untouched
    QVERIFY(!m_window->document().modified());
}

void TestEditor::solverPanelPlotsAndTheAdaptiveStepFollowsTheLimit() {
    app::SolverPanel* panel = m_window->solverPanel();
    QVERIFY(panel);
    app::Document& doc = m_window->document();
    const double dt = doc.worldNow().params().dt;
    auto runSteps = [&](int n) {
        const std::uint64_t target = doc.host().steps() + n;
        doc.host().stepOnce(n);
        QTRY_VERIFY_WITH_TIMEOUT(doc.host().steps() >= target, 20000);
        doc.host().sync();
    };
    // steps while sampling: a history, a rate, and after the first estimate a margin
    for (int round = 0; round < 6; ++round) {
        runSteps(60);
        QTest::qWait(20);
        panel->sample();
    }
    QVERIFY(panel->samples() >= 5);
    QVERIFY(panel->marginText().contains("x (limit"));
    const SnapshotPtr before = doc.host().snapshot();
    QVERIFY(before->solver.limitKnown);
    QCOMPARE(before->dt, dt);
    const double margin = before->solver.stepLimit / before->dt;
    QVERIFY2(margin > 1, qPrintable(panel->marginText()));   // the default scene runs inside its limit
    // the adaptive step moves the step to 0.85 of the limit (near it, below it)
    auto* adaptive = m_window->findChild<QCheckBox*>("param.adaptive_dt");
    QVERIFY(adaptive);
    adaptive->setChecked(true);
    QVERIFY(doc.worldNow().params().adaptiveDt);
    runSteps(30);
    const SnapshotPtr after = doc.host().snapshot();
    qInfo("default scene: dt %.4g, margin %.2f; adaptive: dt %.4g, estimated limit %.4g", before->dt, margin, after->dt,
          after->solver.stepLimit);
    QVERIFY(after->dt > before->dt);
    QVERIFY(after->dt < after->solver.stepLimit);
    QVERIFY(after->dt > 0.7 * after->solver.stepLimit);
    // and undo takes the setting back, with the scene's own step
    m_window->action("edit.undo")->trigger();
    runSteps(2);
    QVERIFY(!doc.worldNow().params().adaptiveDt);
    QCOMPARE(doc.host().snapshot()->dt, dt);
}

// The World dock turns adaptive spacing on with the user's bounds; the flat
// default scene then coarsens towards the coarsest bound, the snapshot
// carries the factors the mesh worker triangulates with, and undo restores
// the uniform world.
void TestEditor::adaptiveSpacingIsSetInTheWorldDockAndUndone() {
    app::Document& doc = m_window->document();
    auto* on = m_window->findChild<QCheckBox*>("param.adaptive_spacing");
    auto* lo = m_window->findChild<QDoubleSpinBox*>("param.spacing_min_scale");
    auto* hi = m_window->findChild<QDoubleSpinBox*>("param.spacing_max_scale");
    QVERIFY(on && lo && hi);
    QVERIFY(!on->isChecked());
    lo->setValue(0.8);
    hi->setValue(1.3);
    emit hi->editingFinished();
    on->setChecked(true);
    const Params p = doc.worldNow().params();
    QVERIFY(p.adaptiveSpacing);
    QCOMPARE(p.spacingRule.minScale, 0.8);
    QCOMPARE(p.spacingRule.maxScale, 1.3);
    const std::uint64_t target = doc.host().steps() + 40;
    doc.host().stepOnce(40);
    QTRY_VERIFY_WITH_TIMEOUT(doc.host().steps() >= target, 20000);
    doc.host().sync();
    const SnapshotPtr s = doc.host().snapshot();
    QCOMPARE(int(s->scale.size()), s->size());
    double grown = 0;
    for (double f : s->scale) {
        QVERIFY(f >= 0.8 && f <= 1.3);
        grown = std::max(grown, f);
    }
    QVERIFY(grown > 1.05);   // flat: the factors head for the coarsest bound
    for (int k = 0; k < 2; ++k) m_window->action("edit.undo")->trigger();   // the check, then the bounds
    doc.host().sync();
    QVERIFY(!doc.worldNow().params().adaptiveSpacing);
    QCOMPARE(doc.worldNow().params().spacingRule.maxScale, SpacingRule().maxScale);
    QCOMPARE(hi->value(), SpacingRule().maxScale);
    QVERIFY(doc.host().snapshot()->scale.empty());
}

QTEST_MAIN(TestEditor)
#include "test_editor.moc"
