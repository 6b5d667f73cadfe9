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
    for (SolidShape shape : {SolidShape::Plane, SolidShape::Sphere, SolidShape::Cylinder, SolidShape::Box, SolidShape::Mesh,
                             SolidShape::Torus}) {
        Solid s = solidOf(shape, SolidRole::Shaper, Vec3(0.3, -0.2, 0.5), Vec3(1.5, 1.0, 2.0));
        if (shape == SolidShape::Torus) s.size = Vec3(2.0, 0.6, 4.0);   // an arc of 229 degrees with round ends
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
    void torusDistanceMatchesTheSampledArc();
    void frictionFollowsATurningSolid();
    void badMeshesAreRefused();
    void shaperIsImpenetrable();
    void shapersClosingTrapWhatLiesBetween();
    void shapersSideBySideTrapNothing();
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
        // the centre is inside (on, for the plane; a torus's centre is the hole of its ring)
        if (s.shape == SolidShape::Torus) QVERIFY(s.signedDistance(s.toWorld(Vec3(2.0, 0, 0))) < 0);
        else QVERIFY(s.signedDistance(s.position) <= 0);
    }
}

// The torus arc's distance is the distance to the nearest of many points on
// its centre arc, less the tube radius: checked everywhere around it, the
// round ends and the gap between them included.
void TestSolids::torusDistanceMatchesTheSampledArc() {
    constexpr double radius = 3, tube = 0.8;
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-5, 5);
    for (double sweep : {1.0, 3.5, 6.283185307179586}) {
        Solid s = solidOf(SolidShape::Torus, SolidRole::Shaper, Vec3(1, 2, 3), Vec3(radius, tube, sweep));
        s.frame = Quat(Eigen::AngleAxisd(0.9, Vec3(1, -1, 2).normalized()));
        std::vector<Vec3> arc;
        for (int k = 0; k <= 20000; ++k) {
            const double t = sweep * k / 20000;
            arc.push_back(s.toWorld(Vec3(radius * std::cos(t), radius * std::sin(t), 0)));
        }
        double worst = 0;
        for (int trial = 0; trial < 300; ++trial) {
            const Vec3 x = s.position + Vec3(u(rng), u(rng), u(rng));
            double nearest = 1e9;
            for (const Vec3& a : arc) nearest = std::min(nearest, (x - a).norm());
            worst = std::max(worst, std::abs(s.signedDistance(x) - (nearest - tube)));
        }
        // the samples are 1e-3 apart along the arc at most: their error is below 1e-6
        QVERIFY2(worst < 1e-5, qPrintable(QString("sweep %1: off by %2").arg(sweep).arg(worst)));
    }
    // its display mesh is wound outwards and encloses the tube and its two round ends
    const Solid arc = solidOf(SolidShape::Torus, SolidRole::Shaper, Vec3(1, 2, 3), Vec3(radius, tube, 3.5));
    const Mesh m = solidMesh(arc);
    double volume = 0;
    for (const auto& f : m.faces)
        volume += (m.vertices[f[0]] - arc.position).dot((m.vertices[f[1]] - arc.position).cross(m.vertices[f[2]] - arc.position)) / 6;
    const double exact = std::numbers::pi * tube * tube * radius * 3.5 + 4.0 / 3 * std::numbers::pi * std::pow(tube, 3);
    qInfo("torus arc display mesh: volume %.3f, exact %.3f", volume, exact);
    QVERIFY(std::abs(volume / exact - 1) < 0.05);   // positive: outwards; 5%: the facets
    Solid tooFar = solidOf(SolidShape::Torus, SolidRole::Shaper, Vec3::Zero(), Vec3(3, 1, 7));
    QVERIFY(!tooFar.problems().empty());   // more than a full turn
    QVERIFY(solidOf(SolidShape::Torus, SolidRole::Shaper, Vec3::Zero(), Vec3(3, 1, 6)).problems().empty());
}

// A shaper with friction carries what touches it along its own motion,
// turns included: a rod spun about its axis takes a particle pressed onto
// its side (gravity towards the axis) round with it; without friction the
// particle stays where gravity holds it.
void TestSolids::frictionFollowsATurningSolid() {
    for (double friction : {0.0, 1.0}) {
        Params p;
        p.gravity = Vec3(-0.2, 0, 0);
        World w(p);
        w.setPlaying(true);
        ParticleInit init;
        init.p = Vec3(2.5, 0, 0);   // on the rod's margin
        init.mass = p.mass;
        init.inertia = p.inertia;
        w.add(init);
        Solid rod = solidOf(SolidShape::Cylinder, SolidRole::Shaper, Vec3::Zero(), Vec3(2, 2, 5));
        rod.friction = friction;
        const std::uint32_t id = w.addSolid(rod);
        // a quarter turn about its axis over 400 steps, in keys 30 degrees apart (slerp takes the short way)
        for (int k = 0; k <= 3; ++k)
            w.timeline().keys.push_back({id, std::uint64_t(400 * k / 3), Vec3::Zero(),
                                         Quat(Eigen::AngleAxisd(std::numbers::pi / 6 * k, Vec3::UnitZ()))});
        w.timeline().length = 401;
        while (w.playing()) QVERIFY(w.step().ok);
        const Vec3 at = w.particles().p[0];
        const double angle = std::atan2(at.y(), at.x()) * 180 / std::numbers::pi;
        qInfo("friction %.0f: the particle turned %.2f degrees, %.4f from the axis", friction, angle, at.head<2>().norm());
        QVERIFY(std::abs(at.head<2>().norm() - 2.5) < 1e-2);   // still on the margin
        if (friction > 0) QVERIFY(angle > 80 && angle < 90.5);   // gravity pulls it back a little once it is round
        else QVERIFY(std::abs(angle) < 1e-6);
    }
    // a solid placed once (a drag in the editor, no timeline) carries what it
    // touches once, not again on every later step
    Params p;
    p.gravity = Vec3(-0.2, 0, 0);
    World w(p);
    ParticleInit init;
    init.p = Vec3(2.5, 0, 0);
    init.mass = p.mass;
    init.inertia = p.inertia;
    w.add(init);
    Solid rod = solidOf(SolidShape::Cylinder, SolidRole::Shaper, Vec3::Zero(), Vec3(2, 2, 5));
    rod.friction = 1;
    const std::uint32_t id = w.addSolid(rod);
    w.placeSolid(id, Vec3::Zero(), Quat(Eigen::AngleAxisd(0.05, Vec3::UnitZ())));
    for (int k = 0; k < 50; ++k) QVERIFY(w.step().ok);
    const Vec3 at = w.particles().p[0];
    const double turned = std::atan2(at.y(), at.x());
    qInfo("one placement turned 0.05 rad: the particle turned %.4f rad in 50 steps", turned);
    QVERIFY(turned > 0.04 && turned < 0.055);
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

void TestSolids::shapersClosingTrapWhatLiesBetween() {
    // two balls close on a sheet from either side until their margins overlap
    // around the axis: what lies in both margins is deleted, nothing else is
    World w = scenes::hexSheet(400);
    const double r0 = w.params().r0;
    for (int i = 0; i < w.particles().size(); ++i)
        if (w.particles().p[i].head<2>().norm() > 7) w.particles().flags[i] |= ParticleFlag::Fixed;
    const std::uint32_t below = w.addSolid(solidOf(SolidShape::Sphere, SolidRole::Shaper, Vec3(0, 0, -3), Vec3(2, 2, 2)));
    const std::uint32_t above = w.addSolid(solidOf(SolidShape::Sphere, SolidRole::Shaper, Vec3(0, 0, 3), Vec3(2, 2, 2)));
    const double reach = 2 + 0.5 * r0;   // a ball's radius and its margin
    std::vector<ParticleId> trapped;
    double farthest = 0;
    for (int k = 1; k <= 80; ++k) {   // to 2.2 r0 from the sheet: the margins overlap within 1.19 r0 of the axis
        const double z = 3 - 0.01 * k;
        w.placeSolid(below, Vec3(0, 0, -z), Quat::Identity());
        w.placeSolid(above, Vec3(0, 0, z), Quat::Identity());
        const ParticleSet before = w.particles();
        QVERIFY(w.step().ok);
        for (int i = 0; i < before.size(); ++i) {
            if (w.particles().indexOf(before.id[i]) >= 0) continue;
            trapped.push_back(before.id[i]);
            const Vec3& p = before.p[i];   // where it was when the step began: in both margins
            QVERIFY((p - Vec3(0, 0, -z)).norm() < reach + 0.02 && (p - Vec3(0, 0, z)).norm() < reach + 0.02);
            farthest = std::max(farthest, p.head<2>().norm());
        }
    }
    qInfo("%zu particles trapped and deleted, the farthest %.2f r0 from the axis", trapped.size(), farthest);
    QVERIFY(trapped.size() >= 3);
    QCOMPARE(w.particles().size(), 400 - int(trapped.size()));
    QCOMPARE(w.deletedCount(), std::uint64_t(trapped.size()));
    QVERIFY(farthest < 1.25 * r0);
    // shapers that do not trap squeeze the same particles out instead
    World squeezed = scenes::hexSheet(400);
    for (int i = 0; i < squeezed.particles().size(); ++i)
        if (squeezed.particles().p[i].head<2>().norm() > 7) squeezed.particles().flags[i] |= ParticleFlag::Fixed;
    for (double side : {-1.0, 1.0}) {
        Solid ball = solidOf(SolidShape::Sphere, SolidRole::Shaper, Vec3(0, 0, side * 2.2), Vec3(2, 2, 2));
        ball.traps = false;
        squeezed.addSolid(ball);
    }
    for (int k = 0; k < 80; ++k) QVERIFY(squeezed.step().ok);
    QCOMPARE(squeezed.deletedCount(), std::uint64_t(0));
    // an erase action deletes what lies in its region and nothing else, even
    // with two tools closed on the sheet (trapping is the step's, not the action's)
    World closed = scenes::hexSheet(400);
    for (double side : {-1.0, 1.0})
        closed.addSolid(solidOf(SolidShape::Sphere, SolidRole::Shaper, Vec3(0, 0, side * 2.2), Vec3(2, 2, 2)));
    TimelineAction erase;
    erase.kind = ActionKind::Erase;
    erase.region = solidOf(SolidShape::Sphere, SolidRole::Eraser, Vec3(0, 0, 50), Vec3(1, 1, 1));   // holds nothing
    QCOMPARE(closed.apply(erase), 0);
    QCOMPARE(closed.particles().size(), 400);
    QCOMPARE(closed.deletedCount(), std::uint64_t(0));
}

void TestSolids::shapersSideBySideTrapNothing() {
    // a sheet pressed onto two boxes that meet under it: over the seam it lies in
    // both margins, but both push it up, and it has a place clear of both
    World w = scenes::hexSheet(400);
    double seam = 1e9;   // under a column of particles
    for (const Vec3& p : w.particles().p) seam = std::abs(p.x()) < std::abs(seam) ? p.x() : seam;
    w.addSolid(solidOf(SolidShape::Box, SolidRole::Shaper, Vec3(seam - 11.8, 0, -1.4), Vec3(12, 12, 1)));
    w.addSolid(solidOf(SolidShape::Box, SolidRole::Shaper, Vec3(seam + 11.8, 0, -1.4), Vec3(12, 12, 1)));
    int overSeam = 0;
    for (const Vec3& p : w.particles().p) overSeam += std::abs(p.x() - seam) < 0.2;
    QVERIFY(overSeam >= 5);
    for (int k = 0; k < 50; ++k) QVERIFY(w.step().ok);
    QCOMPARE(w.deletedCount(), std::uint64_t(0));
    QCOMPARE(w.particles().size(), 400);
    double lowest = 1e9;
    for (const Vec3& p : w.particles().p) lowest = std::min(lowest, p.z());
    QVERIFY(lowest >= -0.4 + 0.5 - 1e-9);   // lifted onto the margin above the boxes' tops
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
