// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The scenes, views and measures the tool outcome tests share: a document
// running a settled sheet or sphere, seen through a fake context in one view.
#include "fake_context.h"
#include "model/analysis.h"
#include "model/creation.h"
#include "model/scenes/generators.h"
#include "model/triangulate.h"
#include "model/mesh_checks.h"

#include <Eigen/Eigenvalues>
#include <QElapsedTimer>
#include <QThread>
#include <QtTest>

namespace surfel::test {

using namespace surfel::model;

enum class Shape { Sheet, Sphere };

/// A tool's outcome exports as other packages accept it (as test_exports
/// asks of the figures): its triangulation is edge- and vertex-manifold,
/// consistently wound, with no degenerate or duplicate face.
inline void verifyExportable(const World& w) { verifyCleanMesh(analyze(triangulate(w))); }

/// A document running a world, seen through one view.
struct Bench {
    std::unique_ptr<app::Document> doc;
    std::unique_ptr<FakeContext> ctx;
    std::vector<std::unique_ptr<tools::Tool>> tools = tools::makeTools();
    Shape shape = Shape::Sheet;
    Vec3 centre = Vec3::Zero();   // of the sphere, as built
    Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();   // the box of the scene, as built
    double radius = 0;

    tools::Tool& tool(const QString& name) {
        for (auto& t : tools)
            if (t->name() == name) return *t;
        qFatal("no tool %s", qPrintable(name));
    }
    /// Lets the solver run n steps (it is running); false on timeout.
    bool run(int n) {
        SolverHost& h = doc->host();
        const std::uint64_t target = h.steps() + std::uint64_t(n);
        if (!h.running()) {   // in lockstep
            h.runSteps(n);
            return h.lastError().empty();
        }
        QElapsedTimer t;
        t.start();
        while (h.steps() < target && t.elapsed() < 120000) QThread::msleep(2);
        return h.steps() >= target;
    }
    /// Pauses the solver and returns the world as it is.
    World pause() {
        doc->host().setRunning(false);
        doc->sync();
        return doc->worldNow();
    }
    void resume() { doc->host().setRunning(!lockstep); }
    bool lockstep = false;
    /// The point of the surface under a pixel, from the shape as built (the
    /// sheet's plane z = 0, the sphere's centre and radius): what the user
    /// aims at, worked out without the tools' depth inference.
    Vec3 aimed(double x, double y) const {
        const tools::ToolContext::Ray r = ctx->ray(x, y);
        if (shape == Shape::Sheet) {   // in the sheet's coordinates, its plane z = 0
            const Vec3 o = local(r.origin), d = local(r.direction);
            // a sheet seen edge on shows its near edge under the pointer
            if (std::abs(d.z()) < 0.05) return pose * (o + (local(lo).y() - o.y()) / d.y() * d);
            return pose * (o - o.z() / d.z() * d);
        }
        const Vec3 oc = r.origin - centre;
        const double b = oc.dot(r.direction), c = oc.squaredNorm() - radius * radius;
        return r.origin + (-b - std::sqrt(std::max(0.0, b * b - c))) * r.direction;
    }
    /// The particle nearest to a world point.
    static int nearest(const std::vector<Vec3>& p, const Vec3& at) {
        int best = 0;
        for (int i = 1; i < int(p.size()); ++i)
            if ((p[i] - at).norm() < (p[best] - at).norm()) best = i;
        return best;
    }
    /// How the sheet was turned when opened (stood up to face the Front
    /// view, or not at all); local() takes a world point into the sheet's own
    /// coordinates, in which it lies in z = 0.
    Quat pose = Quat::Identity();
    Vec3 local(const Vec3& p) const { return pose.conjugate() * p; }
    bool undoAllRestores() {
        pause();
        while (doc->canUndo()) doc->undo();
        doc->sync();
        const bool same = worldBytes(*doc) == ctx->startBytes();
        if (!same) qWarning("undo did not restore the world the first stroke started from");
        return same && !ctx->startBytes().isEmpty();
    }
};

/// How far the farthest particle lies from the least-squares plane of all.
inline double outOfPlane(const std::vector<Vec3>& p) {
    Vec3 c = Vec3::Zero();
    for (const Vec3& x : p) c += x / double(p.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const Vec3& x : p) cov += (x - c) * (x - c).transpose();
    const Vec3 n = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
    double worst = 0;
    for (const Vec3& x : p) worst = std::max(worst, std::abs((x - c).dot(n)));
    return worst;
}

inline World sheetWorld() { return scenes::hexSheet(400); }
inline World sphereWorld() { return scenes::sphere(400); }

/// The turn that stands a sheet in z = 0 up to face the Front view: a
/// quarter turn about x, to the plane y = 0, its normal towards the camera.
inline Quat standingPose() { return Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX())); }

/// The world turned by q about the origin: its particles' places, frames
/// and velocities, its springs and its solids.
inline World turned(World w, const Quat& q) {
    ParticleSet& s = w.particles();
    for (int i = 0; i < s.size(); ++i) {
        s.p[i] = q * s.p[i];
        s.v[i] = q * s.v[i];
        s.omega[i] = q * s.omega[i];
        s.q[i] = (q * s.q[i]).normalized();
    }
    for (Vec3& x : s.restP) x = q * x;
    for (Spring& sp : w.springs()) sp.anchor = q * sp.anchor;
    std::vector<Solid> solids = w.solids();
    for (Solid& so : solids) {
        so.position = q * so.position;
        so.frame = (q * so.frame).normalized();
    }
    w.setSolids(std::move(solids));
    w.touch();
    return w;
}

/// Opens a world in a document, the solver running, and lets it settle.
/// With `lockstep` the solver steps only between pointer events, a fixed
/// number each (FakeContext::setLockstep), and in Bench::run. `standing`
/// stands the sheet up to face the Front view (standingPose).
inline std::unique_ptr<Bench> open(World w, Shape shape, ViewKind v, int settle = 200, int lockstep = 0,
                                   bool standing = false) {
    auto b = std::make_unique<Bench>();
    if (standing) {
        b->pose = standingPose();
        w = turned(std::move(w), b->pose);
    }
    b->lockstep = lockstep > 0;
    b->shape = shape;
    Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
    for (const Vec3& p : w.particles().p) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
        b->centre += p;
    }
    b->centre /= double(w.particles().size());
    for (const Vec3& p : w.particles().p) b->radius += (p - b->centre).norm() / double(w.particles().size());
    b->lo = lo;
    b->hi = hi;
    b->doc = std::make_unique<app::Document>(std::move(w));
    b->ctx = std::make_unique<FakeContext>(*b->doc, cameraFor(v, lo, hi));
    b->ctx->setLockstep(lockstep);
    b->resume();
    if (!b->run(settle)) qWarning("the solver did not settle the scene in time");
    return b;
}

/// The widest angular opening (degrees) among the neighbours within 2 r0
/// of any free particle within `reach` of `at` (all when reach is 0), as in
/// the stretch figure's test: above ~150 degrees the particle borders a
/// hole more than 2 r0 across.
inline double widestOpening(const World& w, const Vec3& at = Vec3::Zero(), double reach = 0) {
    double worst = 0;
    for (int i = 0; i < w.particles().size(); ++i) {
        if (w.particles().has(i, ParticleFlag::Fixed) || (reach > 0 && (w.particles().p[i] - at).norm() > reach)) continue;
        const std::vector<double> gaps = neighbourGaps(w, i, 2.0);
        worst = std::max(worst, gaps.empty() ? 360.0 : *std::max_element(gaps.begin(), gaps.end()));
    }
    return worst;
}

/// The widest hole (its diameter): the largest circle through three
/// particles (pairwise under 3 r0 apart) whose centre lies inside their
/// triangle and which holds no other particle. On a surface at spacing r0
/// it is about 1.15 r0; a rim's circles have their centres outside and do
/// not count.
inline double widestHole(const std::vector<Vec3>& p, Vec3* where = nullptr) {
    const int n = int(p.size());
    std::vector<std::vector<int>> near(n);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            if (j != i && (p[i] - p[j]).squaredNorm() < 9) near[i].push_back(j);
    double widest = 0;
    for (int i = 0; i < n; ++i)
        for (int j : near[i]) {
            if (j < i) continue;
            for (int k : near[i]) {
                if (k <= j || (p[j] - p[k]).squaredNorm() >= 9) continue;
                const Vec3 a = p[j] - p[i], b = p[k] - p[i], axb = a.cross(b);
                if (axb.squaredNorm() < 1e-12) continue;
                const Vec3 off = (b.squaredNorm() * axb.cross(a) + a.squaredNorm() * b.cross(axb)) / (2 * axb.squaredNorm());
                const Vec3 c = p[i] + off;
                const double rho = off.norm();
                if (2 * rho <= widest) continue;
                // inside the triangle: its barycentric coordinates are positive
                const double u = (p[k] - p[j]).cross(c - p[j]).dot(axb), v = (p[i] - p[k]).cross(c - p[k]).dot(axb),
                             w = a.cross(c - p[i]).dot(axb);
                if (u <= 0 || v <= 0 || w <= 0) continue;
                bool empty = true;
                if (rho < 1.5) {   // then whatever is inside is within 3 r0 of i
                    for (int m : near[i]) empty = empty && (m == j || m == k || (p[m] - c).norm() >= rho - 1e-9);
                } else {
                    for (int m = 0; m < n; ++m) empty = empty && (m == i || m == j || m == k || (p[m] - c).norm() >= rho - 1e-9);
                }
                if (empty) {
                    widest = 2 * rho;
                    if (where) *where = c;
                }
            }
        }
    return widest;
}

inline double distanceToPolyline(const Vec3& p, const std::vector<Vec3>& line) {
    double best = 1e300;
    for (std::size_t k = 0; k + 1 < line.size(); ++k) {
        const Vec3 ab = line[k + 1] - line[k];
        const double t = ab.squaredNorm() > 0 ? std::clamp((p - line[k]).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
        best = std::min(best, (p - line[k] - t * ab).norm());
    }
    return line.size() == 1 ? (p - line[0]).norm() : best;
}

/// The pointer positions of FakeContext::drag, press to release.
inline std::vector<tools::Pointer> samples(const tools::Pointer& from, const tools::Pointer& to, int moves) {
    std::vector<tools::Pointer> out{from};
    for (int k = 1; k <= moves; ++k) out.push_back({from.x + (to.x - from.x) * k / moves, from.y + (to.y - from.y) * k / moves});
    return out;
}

/// The aimed path of a stroke (Bench::aimed at each pointer sample).
inline std::vector<Vec3> aimedPath(const Bench& b, const tools::Pointer& from, const tools::Pointer& to, int moves) {
    std::vector<Vec3> out;
    for (const tools::Pointer& p : samples(from, to, moves)) out.push_back(b.aimed(p.x, p.y));
    return out;
}

/// A stroke across the shape's visible face: on the sheet along the line
/// y = 0 from x = -6.5 to 6.5, on the sphere through the middle of its
/// drawn disc, across 60% of its radius either way.
inline std::pair<tools::Pointer, tools::Pointer> strokeAcross(const Bench& b) {
    if (b.shape == Shape::Sheet) return {b.ctx->at(b.pose * Vec3(-6.5, 0, 0)), b.ctx->at(b.pose * Vec3(6.5, 0, 0))};
    const views::Camera& cam = b.ctx->camera();
    const Vec3 c = cam.project(b.centre), right = cam.view().block<1, 3>(0, 0).transpose();
    const double r = (cam.project(b.centre + b.radius * right) - c).head<2>().norm();   // drawn radius
    return {{c.x() - 0.6 * r, c.y() + 0.1 * r}, {c.x() + 0.6 * r, c.y() - 0.1 * r}};
}

struct Case {
    Shape shape;
    ViewKind view;
    bool standing = false;   ///< the sheet stood up to face the Front view
};

inline QString caseName(const Case& c) {
    return QString("%1 %2%3").arg(c.shape == Shape::Sheet ? "sheet" : "sphere", viewName(c.view),
                                  c.standing ? ", standing" : "");
}

inline void addCases(const std::vector<Case>& cases) {
    QTest::addColumn<int>("shape");
    QTest::addColumn<int>("view");
    QTest::addColumn<bool>("standing");
    for (const Case& c : cases) QTest::newRow(qPrintable(caseName(c))) << int(c.shape) << int(c.view) << c.standing;
}

// Front sees the sheet in z = 0 edge on: a stroke there has no surface to
// follow, so the strokes on the sheet are drawn from Front on the sheet
// stood up to face it, and from the top and the orbited view as it lies.
inline const std::vector<Case> kStrokeCases = {{Shape::Sheet, ViewKind::Top},   {Shape::Sheet, ViewKind::Front, true},
                                                  {Shape::Sheet, ViewKind::Orbit}, {Shape::Sphere, ViewKind::Top},
                                                  {Shape::Sphere, ViewKind::Front}, {Shape::Sphere, ViewKind::Orbit}};
inline const std::vector<Case> kAllCases = {{Shape::Sheet, ViewKind::Top},   {Shape::Sheet, ViewKind::Front},
                                               {Shape::Sheet, ViewKind::Orbit}, {Shape::Sphere, ViewKind::Top},
                                               {Shape::Sphere, ViewKind::Front}, {Shape::Sphere, ViewKind::Orbit}};

}  // namespace surfel::test
