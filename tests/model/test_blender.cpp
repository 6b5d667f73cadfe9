// SPDX-License-Identifier: GPL-3.0-or-later
// Exports as another package sees them (issue 21): the figures' meshes,
// written as OBJ, PLY, STL, glTF and GLB, are imported by Blender headless,
// and Blender's own mesh structure (bmesh) must find every edge with at most
// two faces and every vertex one fan, with the vertices, faces, components,
// boundary loops and genus that Surfel reports. Skipped, with the reason,
// where Blender is not installed (Debian's `blender`; CI does not install
// it: it is large and only this test uses it).
#include "model/io/mesh_io.h"
#include "model/scenes/figures.h"
#include "model/triangulate.h"

#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QtTest>

using namespace surfel::model;

namespace {

// Imports each file given after "--" into an empty scene and prints one
// JSON line per file: its mesh's counts as bmesh sees them. Vertices at
// one position (STL has no shared vertices) are merged first, as a user
// would, by a distance far below the spacing.
const char* kScript = R"PY(
import bpy, bmesh, importlib.util, json, sys
files = sys.argv[sys.argv.index("--") + 1:]
# Blender's glTF importer needs numpy (Debian's blender recommends it), and
# Debian 12's (Blender 3.4) still calls np.bool, which numpy 1.24 removed
if importlib.util.find_spec("numpy") is None:
    print("SURFEL-NO-NUMPY")
    files = [f for f in files if not f.endswith((".gltf", ".glb"))]
else:
    import numpy
    if "bool" not in numpy.__dict__:
        numpy.bool = bool
importers = {
    "obj": lambda f: bpy.ops.wm.obj_import(filepath=f),
    "ply": lambda f: bpy.ops.import_mesh.ply(filepath=f),
    "stl": lambda f: bpy.ops.import_mesh.stl(filepath=f),
    "gltf": lambda f: bpy.ops.import_scene.gltf(filepath=f),
    "glb": lambda f: bpy.ops.import_scene.gltf(filepath=f),
}
for f in files:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    importers[f.rsplit(".", 1)[1]](f)
    meshes = [o for o in bpy.context.scene.objects if o.type == "MESH"]
    bm = bmesh.new()
    for o in meshes:
        bm.from_mesh(o.data)
    bmesh.ops.remove_doubles(bm, verts=bm.verts, dist=1e-6)
    bm.verts.ensure_lookup_table()
    seen, components = set(), 0
    for v in bm.verts:
        if v.index in seen or not v.link_faces:
            continue
        components += 1
        stack = [v]
        seen.add(v.index)
        while stack:
            u = stack.pop()
            for e in u.link_edges:
                w = e.other_vert(u)
                if e.link_faces and w.index not in seen:
                    seen.add(w.index)
                    stack.append(w)
    boundary = [e for e in bm.edges if len(e.link_faces) == 1]
    parent = {}
    def find(x):
        while parent.setdefault(x, x) != x:
            x = parent[x]
        return x
    for e in boundary:
        parent[find(e.verts[0].index)] = find(e.verts[1].index)
    loops = len({find(e.verts[0].index) for e in boundary})
    print("SURFEL " + json.dumps({
        "file": f,
        "vertices": sum(1 for v in bm.verts if v.link_faces),
        "faces": len(bm.faces),
        "edges": sum(1 for e in bm.edges if e.link_faces),
        "edges_over_two_faces": sum(1 for e in bm.edges if len(e.link_faces) > 2),
        "vertices_not_one_fan": sum(1 for v in bm.verts if v.link_faces and not v.is_manifold),
        "components": components,
        "loops": loops,
    }))
    bm.free()
)PY";

}  // namespace

class TestBlender : public QObject {
    Q_OBJECT
private slots:
    void initTestCase();
    void blenderFindsTheExportsManifold_data();
    void blenderFindsTheExportsManifold();

private:
    QString m_blender;
    QTemporaryDir m_dir;
};

void TestBlender::initTestCase() {
    m_blender = QStandardPaths::findExecutable("blender");
    if (m_blender.isEmpty()) QSKIP("Blender is not installed (apt install blender): exports not checked in Blender");
}

void TestBlender::blenderFindsTheExportsManifold_data() {
    QTest::addColumn<QString>("figure");
    for (const char* name : {"weld", "cut", "crease", "stretch", "handle", "sphere-to-torus", "drape"})
        QTest::newRow(name) << QString(name);
}

void TestBlender::blenderFindsTheExportsManifold() {
    QFETCH(QString, figure);
    World w;
    QVERIFY(scenes::figureByName(figure.toStdString(), w));
    while (w.playing()) QVERIFY(w.step().ok);
    const Mesh mesh = triangulate(w);
    const TopologyReport own = analyze(mesh);
    QStringList files;
    for (const auto& [format, extension] : std::initializer_list<std::pair<const char*, const char*>>{
             {"objnomtl", "obj"}, {"plyb", "ply"}, {"stlb", "stl"}, {"gltf2", "gltf"}, {"glb2", "glb"}}) {
        files << m_dir.filePath(QString("%1.%2").arg(figure, extension));
        io::exportMesh(mesh, files.back(), format);
    }
    QProcess blender;
    blender.start(m_blender, QStringList{"-b", "--factory-startup", "--python-expr", kScript, "--"} + files);
    QVERIFY2(blender.waitForFinished(300000), "Blender did not finish in 5 minutes");
    const QString output = QString::fromUtf8(blender.readAllStandardOutput());
    int reports = 0;
    for (const QString& line : output.split('\n')) {
        if (!line.startsWith("SURFEL ")) continue;
        ++reports;
        const QJsonObject b = QJsonDocument::fromJson(line.mid(7).toUtf8()).object();
        const QString what = line.mid(7);
        qInfo("%s", qPrintable(what));
        QVERIFY2(b["edges_over_two_faces"].toInt() == 0 && b["vertices_not_one_fan"].toInt() == 0, qPrintable(what));
        QVERIFY2(b["faces"].toInt() == own.faces && b["vertices"].toInt() == own.vertices && b["edges"].toInt() == own.edges,
                 qPrintable(what));
        QVERIFY2(b["components"].toInt() == own.components && b["loops"].toInt() == own.boundaryLoops, qPrintable(what));
        // the same genus follows from the same counts: (2C - V + E - F - B) / 2
    }
    const bool noNumpy = output.contains("SURFEL-NO-NUMPY");
    QVERIFY2(reports == files.size() - (noNumpy ? 2 : 0),
             qPrintable(output.right(2000) + QString::fromUtf8(blender.readAllStandardError()).right(2000)));
    if (noNumpy) QSKIP("glTF and GLB not checked: Blender's glTF importer needs numpy (apt install python3-numpy)");
}

QTEST_GUILESS_MAIN(TestBlender)
#include "test_blender.moc"
