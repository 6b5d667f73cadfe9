// SPDX-License-Identifier: GPL-3.0-or-later
// Every tool does the same to a scene scaled by 1e-3 or 1e3 as to the scene
// itself: the same pointer events, drawn at the same pixels (the view frames
// the scene whatever its size), followed by the same solver steps, must leave
// the same particles with the same flags and heat, at the same places up to
// the scale, and the same solids. The solver runs in lockstep on one thread,
// so nothing but rounding differs between the scales (as in test_scale, for
// the model alone).
#include "outcome_bench.h"
#include "model/scenes/figures.h"

#include <QtTest>

using namespace surfel;
using namespace surfel::model;
using namespace surfel::test;

namespace {

enum class Op { Move, Add, Delete, Orient, Crease, Heat, Cut, Stretch, Solid, Weld };

const char* opName(Op op) {
    switch (op) {
    case Op::Move: return "select and move";
    case Op::Add: return "add";
    case Op::Delete: return "delete";
    case Op::Orient: return "orient";
    case Op::Crease: return "crease";
    case Op::Heat: return "heat";
    case Op::Cut: return "cut";
    case Op::Stretch: return "stretch";
    case Op::Solid: return "solid: place, move, turn, resize";
    case Op::Weld: return "weld";
    }
    return "";
}

/// The scene at scale 1: a 400-particle sheet, or for Weld two 8 x 8 sheets
/// 3 r0 apart in one plane.
World sceneFor(Op op, double scale) {
    World w;
    if (op == Op::Weld) {
        scenes::appendSheet(w, 8, 8, Vec3::Zero());
        scenes::appendSheet(w, 8, 8, Vec3(0, 8 * std::sqrt(3.0) / 2 + 3, 0));
    } else {
        w = scenes::hexSheet(400);
    }
    Params p = w.params();
    p.threads = 1;   // the same sums in the same order at every scale
    w.setParams(p);
    scenes::scaleScene(w, scale);
    return w;
}

/// Where the particle nearest to a point (given in r0 at scale 1) is now.
/// The point is off the sheet's symmetries: of two particles equally near,
/// rounding would choose one at one scale and the other at another.
Vec3 particleNear(Bench& b, const Vec3& at, double scale) {
    const SnapshotPtr s = b.doc->host().snapshot();
    return s->p[Bench::nearest(s->p, at * scale)];
}

/// Drives the tool as a person would, at points given in r0 at scale 1.
void drive(Bench& b, Op op, double s) {
    FakeContext& c = *b.ctx;
    auto at = [&](const Vec3& p) { return c.at(p * s); };
    switch (op) {
    case Op::Move: {
        c.drag(b.tool("select"), at(Vec3(-2, -2, 0)), at(Vec3(2, 1.5, 0)), 6);
        const tools::Pointer grab = c.at(particleNear(b, Vec3(0.2, 0.1, 0), s));
        c.drag(b.tool("move"), grab, {grab.x + 40, grab.y - 25}, 10);
        break;
    }
    case Op::Add: c.click(b.tool("add"), at(Vec3(0.5, 0.3, 0))); break;
    case Op::Delete: c.click(b.tool("delete"), c.at(particleNear(b, Vec3(1.1, 0.9, 0), s))); break;
    case Op::Orient: {
        const tools::Pointer grab = c.at(particleNear(b, Vec3(1.1, 0.1, 0), s));
        c.drag(b.tool("orient"), grab, {grab.x + 30, grab.y + 10}, 8);
        break;
    }
    case Op::Crease: c.drag(b.tool("crease"), at(Vec3(-6.5, 0, 0)), at(Vec3(6.5, 0, 0)), 20); break;
    case Op::Heat: c.drag(b.tool("heat"), at(Vec3(-4, -1, 0)), at(Vec3(4, 1, 0)), 20); break;
    case Op::Cut: c.drag(b.tool("cut"), at(Vec3(-12, 0.4, 0)), at(Vec3(12, 0.4, 0)), 24); break;
    case Op::Stretch: {
        const tools::Pointer grab = c.at(particleNear(b, Vec3(-0.3, 0.2, 0), s));
        c.drag(b.tool("stretch"), grab, {grab.x + 45, grab.y - 20}, 12);
        break;
    }
    case Op::Solid: {
        tools::Tool& solid = b.tool("solid");
        solid.setParam("shape", 3);   // a box
        solid.setParam("size", 2);
        const tools::Pointer place = at(Vec3(3, 2, 0));
        c.click(solid, place);
        const tools::Pointer c0 = c.at(b.doc->host().snapshot()->solids.front().position);
        c.drag(solid, c0, {c0.x + 60, c0.y + 15}, 12);
        const tools::Pointer c1 = c.at(b.doc->host().snapshot()->solids.front().position);
        c.drag(solid, {c1.x + 25, c1.y, true}, {c1.x, c1.y - 25, true}, 8);
        c.drag(solid, {c1.x + 30, c1.y, true, true}, {c1.x + 60, c1.y, true, true}, 8);
        break;
    }
    case Op::Weld: {
        const Vec3 grab = particleNear(b, Vec3(3.6, 8 * std::sqrt(3.0) / 2 + 4.1, 0), s);
        c.drag(b.tool("weld"), c.at(grab), c.at(grab - Vec3(0, 2.7, 0) * s), 12);
        break;
    }
    }
}

/// The world as the tool's last event left it and kAfter steps later.
struct Outcome {
    World released, settled;
    int strokes = 0, undoSteps = 0, steps = 0;   // steps: from the first event to the release
};

constexpr int kSettle = 50, kPace = 10, kAfter = 200;

/// The tool driven on the scene at a scale, then kAfter steps.
Outcome runAt(Op op, ViewKind view, double scale) {
    auto b = open(sceneFor(op, scale), Shape::Sheet, view, kSettle, kPace);
    const std::uint64_t from = b->doc->host().steps();
    drive(*b, op, scale);
    Outcome out;
    out.released = b->pause();
    out.steps = int(b->doc->host().steps() - from);
    if (!b->run(kAfter)) qWarning("the solver failed: %s", b->doc->host().lastError().c_str());
    out.settled = b->pause();
    out.strokes = b->ctx->strokes();
    out.undoSteps = int(b->doc->undoStack().count());
    if (!b->undoAllRestores()) out.strokes = -1;   // undo must walk back at every scale too
    return out;
}

/// The scene left to the solver for as many steps, no tool used.
World untouched(Op op, ViewKind view, int steps) {
    auto b = open(sceneFor(op, 1), Shape::Sheet, view, kSettle, kPace);
    b->run(steps);
    return b->pause();
}

/// What differs between two outcomes, `scaled` at `s` times the size of
/// `base`; empty when nothing but rounding. `moved` is set to how far the
/// base's particles moved from where they began (so that agreement is not
/// that of two still worlds).
QString difference(const World& base, const World& scaled, double s, double tolerance) {
    const ParticleSet &a = base.particles(), &b = scaled.particles();
    if (a.id != b.id) return QString("the particles (%1 against %2)").arg(b.size()).arg(a.size());
    double worst = 0;
    for (int i = 0; i < a.size(); ++i) {
        if (a.flags[i] != b.flags[i]) return QString("the flags of particle %1").arg(a.id[i]);
        if (std::abs(a.heat[i] - b.heat[i]) > 1e-9) return QString("the heat of particle %1").arg(a.id[i]);
        worst = std::max(worst, (b.p[i] / s - a.p[i]).norm());
        worst = std::max(worst, (b.normal(i) - a.normal(i)).norm());
    }
    if (worst > tolerance) return QString("a particle's place or frame, by %1 r0").arg(worst);
    if (base.solids().size() != scaled.solids().size()) return "the solids";
    for (std::size_t k = 0; k < base.solids().size(); ++k) {
        const Solid &x = base.solids()[k], &y = scaled.solids()[k];
        if ((y.position / s - x.position).norm() > tolerance || (y.size / s - x.size).norm() > tolerance ||
            !y.frame.isApprox(x.frame, 1e-9))
            return QString("solid %1's pose or size").arg(k);
    }
    return {};
}

}  // namespace

class TestToolScale : public QObject {
    Q_OBJECT
private slots:
    void toolsDoTheSameAtAnyScale_data();
    void toolsDoTheSameAtAnyScale();
};

void TestToolScale::toolsDoTheSameAtAnyScale_data() {
    QTest::addColumn<int>("op");
    QTest::addColumn<int>("view");
    for (Op op : {Op::Move, Op::Add, Op::Delete, Op::Orient, Op::Crease, Op::Heat, Op::Cut, Op::Stretch, Op::Solid,
                  Op::Weld})
        for (ViewKind v : {ViewKind::Top, ViewKind::Orbit})
            QTest::newRow(qPrintable(QString("%1, %2").arg(opName(op), viewName(v)))) << int(op) << int(v);
}

void TestToolScale::toolsDoTheSameAtAnyScale() {
    QFETCH(int, op);
    QFETCH(int, view);
    const Outcome base = runAt(Op(op), ViewKind(view), 1);
    QVERIFY(base.strokes > 0);
    QVERIFY(base.undoSteps > 0);
    // not vacuous: the tool did something the solver alone would not have
    const QString did = difference(untouched(Op(op), ViewKind(view), base.steps), base.released, 1, 1e-3);
    QVERIFY2(!did.isEmpty(), "the tool changed nothing");
    verifyExportable(base.settled);
    for (double s : {1e-3, 1e3}) {
        const Outcome scaled = runAt(Op(op), ViewKind(view), s);
        const QString atRelease = difference(base.released, scaled.released, s, 1e-6);
        const QString d = atRelease.isEmpty() ? difference(base.settled, scaled.settled, s, 1e-6) : atRelease;
        qInfo("%s x%g: %d particles, %d strokes, %d undo steps; %s", QTest::currentDataTag(), s,
              scaled.settled.particles().size(), scaled.strokes, scaled.undoSteps,
              d.isEmpty() ? "the same as at x1 at the release and 200 steps on" : qPrintable("differs in " + d));
        QVERIFY2(d.isEmpty(), qPrintable(QString("x%1 differs in %2").arg(s).arg(d)));
        QCOMPARE(scaled.strokes, base.strokes);
        QCOMPARE(scaled.undoSteps, base.undoSteps);
        verifyExportable(scaled.settled);
    }
}

QTEST_GUILESS_MAIN(TestToolScale)
#include "test_tool_scale.moc"
