// SPDX-License-Identifier: GPL-3.0-or-later
// Meshes through assimp: every export format reads back with the same
// topology; bad files give errors naming the file.
#include "test_util.h"

#include "model/io/mesh_io.h"
#include "model/scenes/generators.h"

#include <QTemporaryDir>
#include <QtTest>

using namespace surfel::model;
using namespace surfel::test;

class TestMeshIo : public QObject {
    Q_OBJECT
private slots:
    void everyFormatRoundTrips_data();
    void everyFormatRoundTrips();
    void failedExportKeepsTheOldFile();
    void badFilesNameTheProblem();

private:
    QTemporaryDir m_dir;
};

void TestMeshIo::everyFormatRoundTrips_data() {
    QTest::addColumn<QString>("format");
    for (const io::MeshFormat& f : io::meshFormats()) QTest::newRow(f.id) << QString(f.id);
}

void TestMeshIo::everyFormatRoundTrips() {
    QFETCH(QString, format);
    const World w = scenes::torus(800);
    const Mesh m = triangulate(w.particles(), 1.0);
    const TopologyReport before = analyze(m);
    const io::MeshFormat* f = nullptr;
    for (const io::MeshFormat& x : io::meshFormats())
        if (format == x.id) f = &x;
    const QString path = m_dir.filePath("torus-" + format + "." + f->extension);
    io::exportMesh(m, path, format);
    const Mesh back = io::importMesh(path);
    const TopologyReport after = analyze(back);
    QCOMPARE(after.faces, before.faces);
    QCOMPARE(after.vertices, before.vertices);
    QCOMPARE(after.genus, 1);
    QCOMPARE(after.components, 1);
    QCOMPARE(after.boundaryLoops, 0);
    QCOMPARE(after.inconsistentEdges, 0);
    QVERIFY(std::abs(after.area - before.area) < 1e-4 * before.area);   // float precision
    if (!back.normals.empty()) QCOMPARE(after.flippedFaces, 0);
}

void TestMeshIo::failedExportKeepsTheOldFile() {
    const QString path = m_dir.filePath("keep.obj");
    QFile f(path);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write("old");
    f.close();
    try {
        io::exportMesh(Mesh{}, path);   // no triangles
        QFAIL("expected an error");
    } catch (const io::MeshError& e) {
        QVERIFY(QString(e.what()).startsWith(path));
    }
    QVERIFY(f.open(QIODevice::ReadOnly));
    QCOMPARE(f.readAll(), QByteArray("old"));
    QCOMPARE(QDir(m_dir.path()).entryList({".keep*"}, QDir::Hidden | QDir::Files).size(), 0);
}

void TestMeshIo::badFilesNameTheProblem() {
    const QString garbage = m_dir.filePath("garbage.ply");
    QFile f(garbage);
    QVERIFY(f.open(QIODevice::WriteOnly));
    // a binary PLY header promising 1000 faces, then almost nothing
    f.write("ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty float x\n"
            "property float y\nproperty float z\nelement face 1000\nproperty list uchar int vertex_indices\n"
            "end_header\n\x01\x02");
    f.close();
    for (const QString& path : {garbage, m_dir.filePath("missing.obj")}) {
        try {
            io::importMesh(path);
            QFAIL("accepted a bad file");
        } catch (const io::MeshError& e) {
            QVERIFY2(QString(e.what()).startsWith(path + ": "), e.what());
        }
    }
    try {
        io::exportMesh(triangulate(scenes::hexSheet(50).particles(), 1.0), m_dir.filePath("x.unknown"));
        QFAIL("accepted an unknown extension");
    } catch (const io::MeshError& e) {
        QVERIFY(QString(e.what()).contains("unknown mesh extension"));
    }
}

QTEST_GUILESS_MAIN(TestMeshIo)
#include "test_mesh_io.moc"
