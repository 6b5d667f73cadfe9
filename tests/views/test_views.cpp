// SPDX-License-Identifier: GPL-3.0-or-later
// The view layer without a display: camera math, the background mesh
// worker, and the live view degrading gracefully when there is no OpenGL.
#include "model/scenes/generators.h"
#include "model/solver_host.h"
#include "views/camera.h"
#include "views/mesh_worker.h"
#include "views/particle_view.h"
#include "views/picking.h"

#include <QtTest>
#include <chrono>
#include <thread>

using namespace surfel;
using namespace surfel::model;

class TestViews : public QObject {
    Q_OBJECT
private slots:
    void cameraProjectsAndCastsRays();
    void frameAllKeepsTheBoxInView();
    void meshWorkerTriangulatesTheNewest();
    void meshWorkerTriangulatesAtMostTwentyASecond();
    void liveViewFollowsTheSolverWithoutGl();
    void aNewSourceDropsTheOldMesh();
    void surfaceUnderIsOnTheSurfaceOrNone();
};

// The point of the surface under a pixel lies on the sheet (z = 0) when the
// pixel shows the sheet, seen obliquely; beside the sheet there is none,
// also where the plane through the nearest particles would still give a
// depth (within 40 px of them, but farther than r0 from any).
void TestViews::surfaceUnderIsOnTheSurfaceOrNone() {
    World w = scenes::hexSheet(400);
    const SnapshotPtr s = Snapshot::of(w, 1);
    views::Camera c;
    c.width = 600;
    c.height = 450;
    c.yaw = 0.5;
    c.pitch = 0.45;
    Vec3 lo = Vec3::Constant(1e9), hi = -lo;
    for (const Vec3& p : s->p) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    c.frame(lo, hi);
    for (const Vec3& aim : {Vec3(0.3, 0.2, 0), Vec3(-4.1, 3.3, 0), Vec3(hi.x() - 0.3, 0.1, 0)}) {
        const Vec3 q = c.project(aim);
        const std::optional<Vec3> under = views::surfaceUnder(*s, c, q.x(), q.y());
        QVERIFY(under.has_value());
        QVERIFY2(std::abs(under->z()) < 1e-6 && (*under - aim).norm() < 1e-6, "not on the sheet under the pixel");
    }
    // beside the sheet: 1.5 r0 off its edge (drawn within 40 px of it), and 8 r0 off
    for (double off : {1.5, 8.0}) {
        const Vec3 q = c.project(Vec3(hi.x() + off, 0.1, 0));
        QVERIFY(!views::surfaceUnder(*s, c, q.x(), q.y()).has_value());
    }
    QVERIFY(views::surfaceDepth(*s, c, c.project(Vec3(hi.x() + 1.5, 0.1, 0)).x(), c.project(Vec3(hi.x() + 1.5, 0.1, 0)).y()));
}

void TestViews::cameraProjectsAndCastsRays() {
    views::Camera c;
    c.width = 640;
    c.height = 480;
    c.target = Vec3(1, 2, 3);
    c.distance = 7;
    const Vec3 centre = c.project(c.target);
    QVERIFY(std::abs(centre.x() - 320) < 1e-9 && std::abs(centre.y() - 240) < 1e-9);
    QVERIFY(std::abs(centre.z() - 7) < 1e-9);   // view depth
    const Vec3 p(1.5, 1.2, 3.4);
    const Vec3 s = c.project(p);
    Vec3 o, d;
    c.ray(s.x(), s.y(), o, d);
    QVERIFY(((o + (p - o).dot(d) * d) - p).norm() < 1e-9);   // the ray passes through p
    c.orbit(0, 10);   // pitch is clamped short of the poles
    QVERIFY(c.pitch < 1.56);
}

void TestViews::frameAllKeepsTheBoxInView() {
    views::Camera c;
    c.width = 400;
    c.height = 300;
    const Vec3 lo(-3, -1, -2), hi(5, 4, 1);
    c.frame(lo, hi);
    for (int k = 0; k < 8; ++k) {
        const Vec3 corner((k & 1 ? hi : lo).x(), (k & 2 ? hi : lo).y(), (k & 4 ? hi : lo).z());
        const Vec3 s = c.project(corner);
        QVERIFY(s.x() >= 0 && s.x() <= 400 && s.y() >= 0 && s.y() <= 300 && s.z() > 0);
    }
}

void TestViews::meshWorkerTriangulatesTheNewest() {
    views::MeshWorker worker;
    World w = scenes::torus(900);
    std::uint64_t revision = 0;
    for (int k = 0; k < 5; ++k) worker.submit(Snapshot::of(w, ++revision));   // older ones may be skipped
    worker.waitFor(revision);
    const auto mesh = worker.latest();
    QCOMPARE(mesh->revision, revision);
    const TopologyReport t = analyze(mesh->mesh);
    QCOMPARE(t.genus, 1);
    QCOMPARE(t.components, 1);
    // stale: ignored. The worker starts a job no sooner than kMinInterval
    // after the last, so the check waits ten of those (and a triangulation
    // of these 900 particles takes a few ms): a worker that took the stale
    // snapshot would have replaced the mesh by then.
    worker.submit(Snapshot::of(scenes::sphere(300), 2));
    QTest::qWait(int(10 * views::MeshWorker::kMinInterval.count()));
    QCOMPARE(worker.latest()->revision, revision);
    QCOMPARE(int(worker.latest()->mesh.vertices.size()), w.particles().size());
}

// The README's "at most 20 a second": snapshots come every 2 ms (ten times
// faster than the worker may take them) for 2 s. Jobs start at least
// kMinInterval apart, so over t seconds at most 20 t + 1 can have finished,
// however busy the machine is. The lower bound is only that submissions
// arriving all the time never starve the worker (a new one replaces the
// pending one, it does not postpone it).
void TestViews::meshWorkerTriangulatesAtMostTwentyASecond() {
    using Clock = std::chrono::steady_clock;
    QCOMPARE(views::MeshWorker::kMinInterval.count(), 50);
    views::MeshWorker worker;
    const World w = scenes::hexSheet(100);   // a few ms to triangulate: the interval is what limits
    std::uint64_t revision = 0;
    const auto start = Clock::now();
    while (Clock::now() - start < std::chrono::seconds(2)) {
        worker.submit(Snapshot::of(w, ++revision));
        std::this_thread::sleep_for(std::chrono::milliseconds(2));   // pacing only
    }
    const std::uint64_t done = worker.triangulations();
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    qInfo("%llu snapshots submitted, %llu triangulated in %.2f s (%.1f a second)", (unsigned long long)revision,
          (unsigned long long)done, elapsed, double(done) / elapsed);
    QVERIFY2(double(done) <= 20 * elapsed + 1,
             qPrintable(QString("%1 triangulations in %2 s").arg(done).arg(elapsed)));
    QVERIFY(done >= 2);
    // the newest is triangulated once submissions stop
    QTRY_VERIFY_WITH_TIMEOUT(worker.latest() && worker.latest()->revision == revision, 10000);
}

void TestViews::liveViewFollowsTheSolverWithoutGl() {
    SolverHost host(scenes::hexSheet(300));
    host.start();
    host.setRunning(true);
    views::ParticleView view;
    view.resize(320, 240);
    view.setSource([&] { return host.snapshot(); });
    view.setMode(render::RenderMode::Wireframe);
    QString why;
    const bool gl = views::openGlAvailable(&why);
    if (QGuiApplication::platformName() == "offscreen") QVERIFY(!gl && !why.isEmpty());
    if (gl) {   // under a display (xvfb-run): the view draws the solver's snapshots
        view.show();
        QTRY_VERIFY(view.drawnRevision() > 0);
        QVERIFY(view.glStatus().isEmpty());
        // pixels: the wireframe of the framed sheet, on the clear colour
        const QImage frame = view.grabFramebuffer();
        if (qEnvironmentVariableIsSet("SURFEL_SAVE_VIEW")) frame.save(qEnvironmentVariable("SURFEL_SAVE_VIEW"));
        const QRgb corner = frame.pixel(2, 2);
        QCOMPARE(qRed(corner), 33);
        int drawn = 0;
        for (int y = 0; y < frame.height(); ++y)
            for (int x = 0; x < frame.width(); ++x) drawn += frame.pixel(x, y) != corner;
        QVERIFY(drawn > frame.width() * frame.height() / 20);
    } else {    // without: it still follows the solver, and says why it cannot draw
        QTest::qWait(100);
        QVERIFY(!view.glStatus().isEmpty());
    }
    host.shutdown();
}

// File > New in Smooth mode: the new document's solver counts revisions from
// 1 again, and the view must neither keep the old snapshot (same revision)
// nor the old mesh (its revision higher than any the new source has yet).
void TestViews::aNewSourceDropsTheOldMesh() {
    const World crumpled = scenes::torus(900), sheet = scenes::hexSheet(300), small = scenes::hexSheet(120);
    views::ParticleView view;
    view.setMode(render::RenderMode::Smooth);
    auto show = [&](const SnapshotPtr& s) {
        view.setSource([s] { return s; });
        QCOMPARE(view.currentSnapshot(), s);
        QTRY_VERIFY(view.mesh() && view.mesh()->revision == s->revision);
        QCOMPARE(view.mesh()->mesh.vertices.size(), s->p.size());
    };
    show(Snapshot::of(crumpled, 40));
    show(Snapshot::of(sheet, 40));   // the same revision of another world
    show(Snapshot::of(small, 1));    // a lower one
}

QTEST_MAIN(TestViews)
#include "test_views.moc"
