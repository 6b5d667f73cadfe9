// SPDX-License-Identifier: GPL-3.0-or-later
// What other packages get (issue 21): every figure scene is played through
// its timeline, and at every 500th step and at the end its triangulation
// must be edge- and vertex-manifold, consistently wound and free of
// degenerate and duplicate faces. At the end it is written as OBJ, PLY,
// STL, glTF and GLB, read back through assimp and judged again from the raw
// faces alone, with the components, loops and genus the figure has. At
// every check the mesh has as many components as the particles themselves
// (neighbours within 1.5 r0, counted without the triangulation). Scaled
// by 1e-3 or 1e3, each figure triangulates into the same triangles.
#include "model/analysis.h"
#include "model/io/mesh_io.h"
#include "model/scenes/figures.h"
#include "model/scenes/generators.h"
#include "model/triangulate.h"

#include <QTemporaryDir>
#include <map>
#include <QtTest>

using namespace surfel::model;

namespace {

struct Shape {
    int components, loops, genus;
};

/// What each figure is at the end of its timeline, as it looks.
const std::map<std::string, Shape> kEnd{
    {"weld", {1, 1, 0}},            // two sheets welded into one
    {"cut", {2, 2, 0}},             // one sheet cut in two
    {"crease", {1, 1, 0}},          // a folded sheet is a disc
    {"stretch", {1, 2, 0}},         // the ball has broken through: one hole
    {"handle", {1, 1, 1}},          // a strip with a handle
    {"sphere-to-torus", {1, 0, 1}},
    {"drape", {1, 1, 0}},
};

QString describe(const TopologyReport& t) {
    return QString("%1 faces: %2 component(s), %3 loop(s), genus %4; non-manifold %5 edges, %6 vertices; %7 "
                   "inconsistent edges, %8 degenerate and %9 duplicate faces")
        .arg(t.faces)
        .arg(t.components)
        .arg(t.boundaryLoops)
        .arg(t.genus)
        .arg(t.nonManifoldEdges)
        .arg(t.nonManifoldVertices)
        .arg(t.inconsistentEdges)
        .arg(t.degenerateFaces)
        .arg(t.duplicateFaces);
}

bool clean(const TopologyReport& t) {
    return t.nonManifoldEdges == 0 && t.nonManifoldVertices == 0 && t.inconsistentEdges == 0 &&
           t.degenerateFaces == 0 && t.duplicateFaces == 0;
}

}  // namespace

class TestExports : public QObject {
    Q_OBJECT
private slots:
    void figuresExportManifoldMeshes_data();
    void figuresExportManifoldMeshes();

private:
    QTemporaryDir m_dir;
};

void TestExports::figuresExportManifoldMeshes_data() {
    QTest::addColumn<QString>("figure");
    for (const std::string& name : scenes::figureNames()) QTest::newRow(name.c_str()) << QString::fromStdString(name);
}

void TestExports::figuresExportManifoldMeshes() {
    QFETCH(QString, figure);
    World w;
    QVERIFY(scenes::figureByName(figure.toStdString(), w));
    int checked = 0;
    while (w.playing()) {
        QVERIFY(w.step().ok);
        if (w.stepCount() % 500 != 0) continue;
        const TopologyReport t = analyze(triangulate(w));
        QVERIFY2(clean(t), qPrintable(QString("step %1: %2").arg(w.stepCount()).arg(describe(t))));
        // the stretch's rim, crowded into a lump against the ball, had made
        // pieces of 3 to 13 faces standing on the sheet from step 3,750 on
        const int particles = connectedComponents(w.particles().p, 1.5 * w.params().r0);
        QVERIFY2(t.components == particles, qPrintable(QString("step %1: %2 piece(s) of mesh over %3 of particles: %4")
                                                           .arg(w.stepCount()).arg(t.components).arg(particles).arg(describe(t))));
        ++checked;
    }
    QVERIFY(checked >= 2);
    const Mesh mesh = triangulate(w);
    const TopologyReport own = analyze(mesh);
    // the same triangles at any scale (the crease and the stretch differed
    // at 1e-3 and 1e3 by triangles whose circumradius is the bound exactly)
    for (const double scale : {1e-3, 1e3}) {
        World scaled = w;
        scenes::scaleScene(scaled, scale);
        QVERIFY2(triangulate(scaled).faces == mesh.faces, qPrintable(QString("other triangles at scale %1").arg(scale)));
    }
    qInfo("%s at step %llu: %s", qPrintable(figure), (unsigned long long)w.stepCount(), qPrintable(describe(own)));
    QVERIFY2(clean(own), qPrintable(describe(own)));
    const Shape want = kEnd.at(figure.toStdString());
    QCOMPARE(own.components, want.components);
    QCOMPARE(own.genus, want.genus);
    // the stretch's: its rim and the ball's hole (two holes of three corners,
    // where smaller fans had been dropped, were left open before the small
    // holes were filled again after the fans were parted)
    QCOMPARE(own.boundaryLoops, want.loops);
    const std::pair<const char*, const char*> formats[] = {
        {"objnomtl", "obj"}, {"plyb", "ply"}, {"stlb", "stl"}, {"gltf2", "gltf"}, {"glb2", "glb"}};
    for (const auto& [format, extension] : formats) {
        const QString path = m_dir.filePath(QString("%1.%2").arg(figure, extension));
        io::exportMesh(mesh, path, format);
        const TopologyReport back = analyze(io::importMesh(path));
        const QString what = QString("%1 read back: %2").arg(format, describe(back));
        QVERIFY2(clean(back), qPrintable(what));
        QVERIFY2(back.faces == own.faces && back.components == own.components && back.boundaryLoops == own.boundaryLoops &&
                     back.genus == own.genus,
                 qPrintable(what));
    }
}

QTEST_GUILESS_MAIN(TestExports)
#include "test_exports.moc"
