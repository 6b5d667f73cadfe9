// SPDX-License-Identifier: GPL-3.0-or-later
// The whole chain on a real scan (issue 21): CGAL's kitten scan (5,210
// points with normals, from Debian's libcgal-demo; extracted here, never
// committed) is fitted, edited through the tool context as a user would (a
// crease stroke and a cut stroke from the orbited view, the solver
// running), relaxed, exported to OBJ and glTF, read back through assimp and
// checked from the raw faces: manifold, consistently oriented, with the
// components, loops and genus the surface should have.
#include "outcome_bench.h"
#include "model/fit.h"
#include "model/io/mesh_io.h"

#include <QFileInfo>
#include <array>
#include <set>
#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>

using namespace surfel;
using namespace surfel::model;
using namespace surfel::test;

namespace {

const char* kArchive = "/usr/share/doc/libcgal-dev/data.tar.gz";

/// A stroke across the middle of the surface as the view shows it: from
/// the particle under the pixel `across` to the left of the view's middle
/// to the one as far to the right, `down` pixels below the middle.
std::pair<tools::Pointer, tools::Pointer> strokeOver(Bench& b, double across, double down) {
    const views::Camera& cam = b.ctx->camera();
    const Vec3 mid = cam.project(b.centre);
    const SnapshotPtr s = b.doc->host().snapshot();
    auto on = [&](double x, double y) {
        const int i = b.ctx->pickParticle(*s, x, y);
        return i < 0 ? tools::Pointer{x, y} : b.ctx->at(s->p[i]);
    };
    return {on(mid.x() - across, mid.y() + down), on(mid.x() + across, mid.y() + down)};
}

/// How many separate layers of the surface lie within `reach` behind the
/// front one under a stroke: particles within a spacing of the rays through
/// its pixels, grouped by depth along each ray (a gap of 2 r0 parts two).
int layersUnder(Bench& b, const tools::Pointer& from, const tools::Pointer& to, double reach) {
    const SnapshotPtr s = b.doc->host().snapshot();
    const double r0 = b.doc->paramsNow().r0;
    int most = 0;
    for (int k = 0; k <= 20; ++k) {
        const double t = k / 20.0;
        const tools::ToolContext::Ray ray = b.ctx->ray(from.x + t * (to.x - from.x), from.y + t * (to.y - from.y));
        const Vec3 d = ray.direction.normalized();
        std::vector<double> along;
        for (const Vec3& p : s->p) {
            const double a = (p - ray.origin).dot(d);
            if ((p - ray.origin - a * d).norm() < r0) along.push_back(a);
        }
        std::sort(along.begin(), along.end());
        int layers = along.empty() ? 0 : 1;
        for (std::size_t i = 1; i < along.size() && along[i] - along.front() <= reach; ++i)
            layers += along[i] - along[i - 1] > 2 * r0;
        most = std::max(most, layers);
    }
    return most;
}

/// Faces with a repeated corner or no area, and faces on the corners of
/// another, counted from the raw faces.
std::pair<int, int> degenerateAndDuplicate(const Mesh& m, double r0) {
    int degenerate = 0, duplicate = 0;
    std::set<std::array<int, 3>> seen;
    for (const Face& f : m.faces) {
        const Vec3 &a = m.vertices[f[0]], &b = m.vertices[f[1]], &c = m.vertices[f[2]];
        degenerate += f[0] == f[1] || f[1] == f[2] || f[0] == f[2] || (b - a).cross(c - a).norm() < 1e-9 * r0 * r0;
        std::array<int, 3> key{f[0], f[1], f[2]};
        std::sort(key.begin(), key.end());
        duplicate += !seen.insert(key).second;
    }
    return {degenerate, duplicate};
}

}  // namespace

class TestChain : public QObject {
    Q_OBJECT
private slots:
    void initTestCase();
    void scanFittedEditedExportedIsManifold();

private:
    QTemporaryDir m_dir;
    QString m_data;
};

void TestChain::initTestCase() {
    if (!QFileInfo::exists(kArchive)) QSKIP("CGAL's test data is not installed (apt install libcgal-demo)");
    QCOMPARE(QProcess::execute("tar", QStringList{"xzf", kArchive, "-C", m_dir.path(), "data/points_3/kitten.xyz"}), 0);
    m_data = m_dir.filePath("data");
}

void TestChain::scanFittedEditedExportedIsManifold() {
    // fitted with its own normals: closed, genus 1 (test_fit_scans)
    const Mesh points = io::importPoints(m_data + "/points_3/kitten.xyz");
    FitOptions options;
    options.normals = points.normals;
    FitResult fitted = fit(points.vertices, options);
    QCOMPARE(fitted.topology.components, 1);
    QCOMPARE(fitted.topology.boundaryLoops, 0);
    QCOMPARE(fitted.topology.genus, 1);
    const int count = fitted.world.particles().size();

    // a crease stroke and, below it, a cut stroke over the front, seen from the orbit
    // in lockstep, 100 steps between two pointer events (the editor's pace
    // beside its render), so the outcome is the same on a busy machine
    auto b = open(std::move(fitted.world), Shape::Sphere, ViewKind::Orbit, 200, 100);
    const double r0 = b->doc->paramsNow().r0;
    const auto [creaseFrom, creaseTo] = strokeOver(*b, 60, -30);
    b->ctx->drag(b->tool("crease"), creaseFrom, creaseTo, 20);
    const auto [cutFrom, cutTo] = strokeOver(*b, 25, 0);
    // the knife cuts what lies within its depth of the stroke along the
    // view: here only the front, so the cut is one slit (behind the
    // middle of the body the surface is farther than that)
    const double depth = b->tool("cut").param("depth") * r0, halfWidth = b->tool("cut").param("width") * r0;
    QVERIFY(layersUnder(*b, cutFrom, cutTo, 2 * (depth + halfWidth)) == 1);
    b->ctx->drag(b->tool("cut"), cutFrom, cutTo, 20);
    QCOMPARE(b->doc->undoStack().count(), 2);
    QVERIFY(b->run(2000));
    const World edited = b->pause();
    int creased = 0;
    for (std::uint8_t f : edited.particles().flags) creased += (f & ParticleFlag::Unoriented) != 0;
    const int cutAway = count - edited.particles().size();
    qInfo("kitten: %d particles fitted (r0 %.4g); %d creased, %d cut away", count, r0, creased, cutAway);
    QCOMPARE(connectedComponents(edited.particles().p, 1.5 * r0), 1);
    QVERIFY(creased > 5);
    QVERIFY(cutAway > 5);

    // exported, read back, and judged from the raw faces alone
    const Mesh mesh = triangulate(edited);
    const TopologyReport own = analyze(mesh);
    for (const QString name : {"kitten.obj", "kitten.gltf"}) {
        const QString path = m_dir.filePath(name);
        io::exportMesh(mesh, path);
        const Mesh back = io::importMesh(path);
        const TopologyReport t = analyze(back);
        const auto [degenerate, duplicate] = degenerateAndDuplicate(back, r0);
        qInfo("%s: %d vertices, %d faces; %d component(s), %d loop(s), genus %d; %d non-manifold edges, %d non-manifold "
              "vertices, %d inconsistent edges, %d degenerate and %d duplicate faces, %d flipped", qPrintable(name),
              t.vertices, t.faces, t.components, t.boundaryLoops, t.genus, t.nonManifoldEdges, t.nonManifoldVertices,
              t.inconsistentEdges, degenerate, duplicate, t.flippedFaces);
        QCOMPARE(t.faces, own.faces);
        QCOMPARE(t.nonManifoldEdges, 0);
        QCOMPARE(t.nonManifoldVertices, 0);
        QCOMPARE(t.inconsistentEdges, 0);
        QCOMPARE(degenerate, 0);
        QCOMPARE(duplicate, 0);
        // the cut opened the front: one slit; the handle stays. (The slit
        // had opened ahead of the pointer, whose ray then met the kitten's
        // far side through it; the stroke followed it there and cut a
        // second hole, 18 r0 from the first.)
        QCOMPARE(t.components, 1);
        QCOMPARE(t.genus, 1);
        QCOMPARE(t.boundaryLoops, 1);
    }
}

QTEST_GUILESS_MAIN(TestChain)
#include "test_chain.moc"
