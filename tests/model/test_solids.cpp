// SPDX-License-Identifier: GPL-3.0-or-later
// Solids as tools (paper section 6.2) and heat (6.4-6.5): signed distances
// checked against finite differences and against each other, and each role's
// effect on particles measured.
#include "test_util.h"

#include "model/scenes/figures.h"
#include "model/scenes/generators.h"
#include "model/spatial_index.h"

#include <QtTest>

using namespace surfel::model;
using namespace surfel::test;

namespace {

Solid solidOf(SolidShape shape, SolidRole role, const Vec3& at, const Vec3& size) {
    Solid s;
    s.shape = shape;
    s.role = role;
    s.position = at;
    s.size = size;
    return s;
}

/// The unit cube [-1, 1]^3 as 12 outward-wound triangles.
std::shared_ptr<TriangleMesh> cubeMesh() {
    std::vector<Vec3> v;
    for (int i = 0; i < 8; ++i) v.emplace_back(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1);
    const std::vector<Eigen::Vector3i> t = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                                            {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
    return std::make_shared<TriangleMesh>(v, t);
}

std::vector<Solid> everyShape() {
    const Quat turned = Quat(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
    std::vector<Solid> out;
    for (SolidShape shape : {SolidShape::Plane, SolidShape::Sphere, SolidShape::Cylinder, SolidShape::Box, SolidShape::Mesh}) {
        Solid s = solidOf(shape, SolidRole::Shaper, Vec3(0.3, -0.2, 0.5), Vec3(1.5, 1.0, 2.0));
        s.frame = turned;
        if (shape == SolidShape::Mesh) {
            s.mesh = cubeMesh();
            s.size = Vec3(1.5, 1.5, 1.5);
        }
        out.push_back(s);
    }
    return out;
}

}  // namespace

class TestSolids : public QObject {
    Q_OBJECT
private slots:
    void gradientsMatchFiniteDifferences();
    void meshDistanceMatchesTheBox();
    void badMeshesAreRefused();
    void shaperIsImpenetrable();
    void attractorPullsParticlesOntoItsSurface();
    void moverCarriesWhatIsInside();
    void eraserDeletesWhatIsInside();
    void coldRegionsDoNotMove();
    void heatDecays();
    void moltenBondsKeepOnlyTheRepulsiveCore();
    void timelineInterpolatesAndActs();
};

void TestSolids::gradientsMatchFiniteDifferences() {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-4, 4);
    for (const Solid& s : everyShape()) {
        int checked = 0;
        for (int trial = 0; trial < 400; ++trial) {
            const Vec3 x = s.position + Vec3(u(rng), u(rng), u(rng));
            Vec3 g;
            const double d = s.signedDistance(x, g);
            const double h = 1e-6;
            Vec3 fd;
            for (int k = 0; k < 3; ++k)
                fd[k] = (s.signedDistance(x + h * Vec3::Unit(k)) - s.signedDistance(x - h * Vec3::Unit(k))) / (2 * h);
            // the distance is not differentiable on the medial axis (ridges inside
            // boxes, the axis of a cylinder): skip points where the two sides disagree
            if (std::abs(fd.norm() - 1) > 1e-4) continue;
            ++checked;
            QVERIFY2((g - fd).norm() < 1e-5, qPrintable(QString("%1 at d = %2: |g - fd| = %3")
                                                            .arg(toString(s.shape)).arg(d).arg((g - fd).norm())));
            QVERIFY(std::abs(g.norm() - 1) < 1e-9);
        }
        QVERIFY2(checked > 300, toString(s.shape));
        QVERIFY(s.signedDistance(s.position) <= 0);   // the centre is inside (on, for the plane)
    }
}

void TestSolids::meshDistanceMatchesTheBox() {
    Solid box = solidOf(SolidShape::Box, SolidRole::Shaper, Vec3(1, 2, 3), Vec3(2, 2, 2));
    Solid mesh = box;
    mesh.shape = SolidShape::Mesh;
    mesh.mesh = cubeMesh();
    std::mt19937_64 rng(8);
    std::uniform_real_distribution<double> u(-5, 5);
    // the same cube wound inside out measures the same
    std::vector<Eigen::Vector3i> flipped = cubeMesh()->triangles();
    for (auto& t : flipped) std::swap(t[0], t[1]);
    Solid inverted = mesh;
    inverted.mesh = std::make_shared<TriangleMesh>(cubeMesh()->vertices(), flipped);
    for (int trial = 0; trial < 2000; ++trial) {
        const Vec3 x = box.position + Vec3(u(rng), u(rng), u(rng));
        QCOMPARE(inverted.signedDistance(x), mesh.signedDistance(x));
        QVERIFY2(std::abs(box.signedDistance(x) - mesh.signedDistance(x)) < 1e-9,
                 qPrintable(QString("box %1 mesh %2 at %3 %4 %5").arg(box.signedDistance(x)).arg(mesh.signedDistance(x)).arg(x.x()).arg(x.y()).arg(x.z())));
    }
}

void TestSolids::badMeshesAreRefused() {
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, TriangleMesh({}, {}));
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, TriangleMesh({Vec3::Zero()}, {{0, 1, 2}}));
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument,
                             TriangleMesh({Vec3(NAN, 0, 0), Vec3::UnitX(), Vec3::UnitY()}, {{0, 1, 2}}));
    Solid s = solidOf(SolidShape::Sphere, SolidRole::Shaper, Vec3::Zero(), Vec3(-1, 1, 1));
    QVERIFY(!s.problems().empty());
}

void TestSolids::shaperIsImpenetrable() {
    // a ball driven up through a pinned sheet: no particle ever ends a step inside its margin
    World w = scenes::hexSheet(400);
    for (int i = 0; i < w.particles().size(); ++i)
        if (w.particles().p[i].head<2>().norm() > 7) w.particles().flags[i] |= ParticleFlag::Fixed;
    Solid ball = solidOf(SolidShape::Sphere, SolidRole::Shaper, Vec3(0, 0, -3), Vec3(2, 2, 2));
    const std::uint32_t id = w.addSolid(ball);
    double worst = 1e9;
    for (int k = 0; k < 300; ++k) {   // up to z = 0: the ball's top 2 r0 above the rim
        w.placeSolid(id, w.solid(id)->position + Vec3(0, 0, 0.01), Quat::Identity());
        QVERIFY(w.step().ok);
        for (const Vec3& p : w.particles().p) worst = std::min(worst, w.solid(id)->signedDistance(p));
    }
    qInfo("closest approach to the ball: %.4f r0 (margin %.2f)", worst, ball.margin);
    QVERIFY(worst >= ball.margin * w.params().r0 - 1e-9);
    // and the sheet was really pushed: a tent of particles rides on the ball
    int lifted = 0;
    for (const Vec3& p : w.particles().p) lifted += p.z() > 1;
    qInfo("%d particles lifted above z = 1", lifted);
    QVERIFY(lifted >= 10);
}

void TestSolids::attractorPullsParticlesOntoItsSurface() {
    World w = scenes::hexSheet(200);
    scenes::perturb(w, 0.05, 3);
    for (int i = 0; i < w.particles().size(); ++i) {
        w.particles().p[i].z() += 0.8;   // hovering above the plane, tilted frames
        w.particles().q[i] = rotateBy(w.particles().q[i], Vec3(0.3, 0, 0));
    }
    Solid plane = solidOf(SolidShape::Plane, SolidRole::Attractor, Vec3::Zero(), Vec3::Ones());
    w.addSolid(plane);
    for (int k = 0; k < 1500; ++k) QVERIFY(w.step().ok);
    double worstZ = 0, worstTilt = 0;
    for (int i = 0; i < w.particles().size(); ++i) {
        worstZ = std::max(worstZ, std::abs(w.particles().p[i].z()));
        worstTilt = std::max(worstTilt, std::acos(std::min(1.0, std::abs(w.particles().normal(i).z()))));
    }
    qInfo("after attraction: |z| <= %.4f r0, tilt <= %.4f rad", worstZ, worstTilt);
    QVERIFY(worstZ < 0.02);
    QVERIFY(worstTilt < 0.02);
}

void TestSolids::moverCarriesWhatIsInside() {
    World w = scenes::hexSheet(100);
    const Solid box = solidOf(SolidShape::Box, SolidRole::Mover, Vec3(-2, 0, 0), Vec3(2, 10, 1));
    const std::uint32_t id = w.addSolid(box);
    const ParticleSet before = w.particles();
    const Quat turn(Eigen::AngleAxisd(0.5, Vec3::UnitZ()));
    const Vec3 to(3, 1, 2);
    w.placeSolid(id, to, turn);
    int carried = 0;
    for (int i = 0; i < before.size(); ++i) {
        const int k = w.particles().indexOf(before.id[i]);
        const bool inside = box.signedDistance(before.p[i]) < 0;
        const Vec3 expect = inside ? Vec3(to + turn * (before.p[i] - box.position)) : before.p[i];
        QVERIFY((w.particles().p[k] - expect).norm() < 1e-12);
        if (inside) {
            ++carried;
            QVERIFY(w.particles().normal(k).isApprox(turn * before.normal(i), 1e-12));
        }
    }
    QVERIFY(carried > 10 && carried < before.size());
    // it holds exactly what was inside, and what it holds does not move by itself
    QCOMPARE(int(w.solid(id)->held.size()), carried);
    const ParticleId heldId = w.solid(id)->held.front();
    const Vec3 held = w.particles().p[w.particles().indexOf(heldId)];
    for (int k = 0; k < 50; ++k) w.step();
    QCOMPARE(w.particles().p[w.particles().indexOf(heldId)], held);
    // released, it is free again
    w.releaseSolid(id);
    w.particles().p[w.particles().indexOf(heldId)].z() += 0.3;   // out of equilibrium
    w.touch();
    for (int k = 0; k < 50; ++k) w.step();
    QVERIFY(w.particles().p[w.particles().indexOf(heldId)].z() < held.z() + 0.3 - 1e-3);
}

void TestSolids::eraserDeletesWhatIsInside() {
    World w = scenes::hexSheet(400);
    const Solid eraser = solidOf(SolidShape::Sphere, SolidRole::Eraser, Vec3::Zero(), Vec3(3, 3, 3));
    int inside = 0;
    for (const Vec3& p : w.particles().p) inside += eraser.signedDistance(p) < 0;
    w.addSolid(eraser);
    const StepResult r = w.step();
    QCOMPARE(r.deleted, inside);
    QCOMPARE(w.particles().size(), 400 - inside);
    for (const Vec3& p : w.particles().p) QVERIFY(eraser.signedDistance(p) >= 0);
}

void TestSolids::coldRegionsDoNotMove() {
    Params p;
    p.heatGating = true;
    World w = scenes::hexSheet(400, p);
    scenes::perturb(w, 0.05, 9);   // out of equilibrium everywhere, so only the gate keeps the cold still
    TimelineAction heat;
    heat.kind = ActionKind::Heat;
    heat.region = solidOf(SolidShape::Sphere, SolidRole::Shaper, Vec3(3, 0, 0), Vec3(3, 3, 3));
    const int hot = w.apply(heat);
    QVERIFY(hot > 20);
    const ParticleSet before = w.particles();
    // work the hot region: drag one of its particles with a spring
    const int grabbed = SpatialIndex(w.particles().p).nearest(Vec3(3, 0, 0));
    w.springs().push_back({w.particles().id[grabbed], Vec3(3, 0, 3), 5});
    for (int k = 0; k < 400; ++k) QVERIFY(w.step().ok);
    int moved = 0;
    for (int i = 0; i < before.size(); ++i) {
        const int k = w.particles().indexOf(before.id[i]);
        if (before.heat[i] < p.coldBelow) {
            QCOMPARE(w.particles().p[k], before.p[i]);   // exactly
            QVERIFY(w.particles().q[k].coeffs() == before.q[i].coeffs());
        } else {
            moved += (w.particles().p[k] - before.p[i]).norm() > 0.05;
        }
    }
    QVERIFY(moved > hot / 2);
}

void TestSolids::heatDecays() {
    Params p;
    p.heatDecay = 2;
    World w = scenes::hexSheet(20, p);
    for (double& h : w.particles().heat) h = 1;
    for (int k = 0; k < 100; ++k) w.step();   // 100 dt = 1 time unit
    for (double h : w.particles().heat) QVERIFY(std::abs(h - std::exp(-0.5)) < 1e-12);
}

void TestSolids::moltenBondsKeepOnlyTheRepulsiveCore() {
    World w;
    ParticleInit a, b;
    b.p = Vec3(1.5, 0, 0);   // in the attractive range
    a.heat = b.heat = 2;     // above melt_full
    w.add(a);
    w.add(b);
    ForceResult r;
    w.forces(r);
    QCOMPARE(r.f[0].norm(), 0.0);
    w.particles().p[1] = Vec3(0.9, 0, 0);   // inside r0: still pushed apart
    w.touch();
    w.forces(r);
    QVERIFY(r.f[0].x() < -1);
    w.particles().heat.assign(2, 0.0);   // cold again: attraction
    w.particles().p[1] = Vec3(1.5, 0, 0);
    w.touch();
    w.forces(r);
    QVERIFY(r.f[0].x() > 0.1);
}

void TestSolids::timelineInterpolatesAndActs() {
    World w = scenes::hexSheet(100);
    const std::uint32_t id = w.addSolid(solidOf(SolidShape::Sphere, SolidRole::Shaper, Vec3(0, 0, 5), Vec3::Ones()));
    w.timeline().keys.push_back({id, 10, Vec3(0, 0, 5), Quat::Identity()});
    w.timeline().keys.push_back({id, 30, Vec3(2, 0, 5), Quat::Identity()});
    TimelineAction crease;
    crease.step = 20;
    crease.kind = ActionKind::Crease;
    crease.region = solidOf(SolidShape::Box, SolidRole::Shaper, Vec3::Zero(), Vec3(20, 0.5, 1));   // the two middle rows
    w.timeline().actions.push_back(crease);
    w.timeline().length = 40;
    w.setPlaying(true);
    int unoriented = 0;
    for (int k = 0; k < 20; ++k) w.step();   // clock 0..19 applied
    for (int i = 0; i < w.particles().size(); ++i) unoriented += w.particles().has(i, ParticleFlag::Unoriented);
    QCOMPARE(unoriented, 0);
    QVERIFY(w.solid(id)->position.isApprox(Vec3(0.9, 0, 5), 1e-12));   // step 19 of 10..30
    w.step();
    for (int i = 0; i < w.particles().size(); ++i) unoriented += w.particles().has(i, ParticleFlag::Unoriented);
    QVERIFY(unoriented >= 9);
    while (w.playing()) w.step();
    QCOMPARE(w.timelineClock(), std::uint64_t(41));
    QCOMPARE(w.solid(id)->position, Vec3(2, 0, 5));
}

QTEST_GUILESS_MAIN(TestSolids)
#include "test_solids.moc"
