// SPDX-License-Identifier: GPL-3.0-or-later
// Meshes through assimp: every export format reads back with the same
// topology; bad files give errors naming the file.
#include "test_util.h"

#include "model/io/mesh_io.h"
#include "model/scenes/generators.h"
#include "model/spatial_index.h"

#include <QTemporaryDir>
#include <QtTest>
#include <bit>
#include <cstdint>
#include <csignal>
#include <sys/resource.h>

using namespace surfel::model;
using namespace surfel::test;

class TestMeshIo : public QObject {
    Q_OBJECT
private slots:
    void everyFormatRoundTrips_data();
    void everyFormatRoundTrips();
    void positionsAndColoursSurvive_data();
    void positionsAndColoursSurvive();
    void objOfAKnownSceneIsStable();
    void pointSets();
    void pointColumnsAreRecognised();
    void pointSetsInOtherSpellings();
    void plyPointCloudsReadAsWritten();
    void solidsMustBeClosed();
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

void TestMeshIo::positionsAndColoursSurvive_data() {
    QTest::addColumn<QString>("format");
    QTest::addColumn<bool>("colours");
    for (const io::MeshFormat& f : io::meshFormats()) QTest::newRow(f.id) << QString(f.id) << false;
    QTest::newRow("plyb with colours") << "plyb" << true;
    QTest::newRow("ply with colours") << "ply" << true;
    QTest::newRow("glb2 with colours") << "glb2" << true;
}

// Every vertex comes back where it was (to float precision), with its colour.
void TestMeshIo::positionsAndColoursSurvive() {
    QFETCH(QString, format);
    QFETCH(bool, colours);
    Mesh m = triangulate(scenes::sphere(300).particles(), 1.0);
    if (colours)
        for (std::size_t v = 0; v < m.vertices.size(); ++v) m.colours.push_back(Eigen::Vector3f(float(v % 7) / 6, 0.5f, 1.0f - float(v % 5) / 4));
    const io::MeshFormat* f = nullptr;
    for (const io::MeshFormat& x : io::meshFormats())
        if (format == x.id) f = &x;
    const QString path = m_dir.filePath("pos-" + format + (colours ? "-c." : ".") + f->extension);
    io::exportMesh(m, path, format);
    const Mesh back = io::importMesh(path);
    const SpatialIndex index(back.vertices);
    double worst = 0;
    int colourErrors = 0;
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
        double d = 0;
        const int k = index.nearest(m.vertices[v], &d);
        worst = std::max(worst, d);
        if (colours && (back.colours.empty() || (back.colours[k] - m.colours[v]).cwiseAbs().maxCoeff() > 1.0f / 255 + 1e-6f))
            ++colourErrors;
    }
    QVERIFY2(worst < 1e-5, qPrintable(QString("a vertex moved by %1").arg(worst)));
    QCOMPARE(colourErrors, 0);
}

// A golden file: the OBJ of a fixed scene must not change unnoticed.
void TestMeshIo::objOfAKnownSceneIsStable() {
    const QString path = m_dir.filePath("golden.obj");
    io::exportMesh(triangulate(scenes::hexSheet(12).particles(), 1.0), path);
    QFile actual(path), golden(QString(SURFEL_TEST_DATA) + "/sheet12.obj");
    QVERIFY(actual.open(QIODevice::ReadOnly));
    if (qEnvironmentVariableIsSet("SURFEL_UPDATE_BASELINES")) {
        QVERIFY(golden.open(QIODevice::WriteOnly));
        golden.write(actual.readAll());
        QSKIP("golden file written");
    }
    QVERIFY(golden.open(QIODevice::ReadOnly));
    QCOMPARE(actual.readAll(), golden.readAll());
}

void TestMeshIo::pointSets() {
    const QString xyz = m_dir.filePath("points.xyz");
    QFile f(xyz);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write("# three points with normals\n0 0 0 0 0 1\n1 0 0 0 0 1\n\n0 1 0 0 0 1\n");
    f.close();
    const Mesh pts = io::importPoints(xyz);
    QCOMPARE(int(pts.vertices.size()), 3);
    QCOMPARE(int(pts.normals.size()), 3);
    QVERIFY(pts.vertices[1] == Vec3(1, 0, 0));
    // the vertices of a mesh file are a point set too
    const QString ply = m_dir.filePath("cloud.ply");
    io::exportMesh(triangulate(scenes::sphere(200).particles(), 1.0), ply);
    const Mesh cloud = io::importPoints(ply);
    QCOMPARE(int(cloud.vertices.size()), 200);
    QVERIFY(cloud.faces.empty());
    QFile bad(m_dir.filePath("bad.xyz"));
    QVERIFY(bad.open(QIODevice::WriteOnly));
    bad.write("0 0 0\n1 nan 0\n");
    bad.close();
    try {
        io::importPoints(bad.fileName());
        QFAIL("accepted NaN");
    } catch (const io::MeshError& e) {
        QVERIFY2(QString(e.what()).contains("line 2"), e.what());
    }
}

// Six columns are normals or colours by what they hold; nine are both.
void TestMeshIo::pointColumnsAreRecognised() {
    const auto read = [this](const char* name, const QByteArray& text) {
        QFile f(m_dir.filePath(name));
        f.open(QIODevice::WriteOnly);
        f.write(text);
        f.close();
        return io::importPoints(f.fileName());
    };
    Mesh m = read("bytes.xyz", "0 0 0 255 0 0\n1 0 0 0 128 0\n0 1 0 0 0 255\n");
    QCOMPARE(io::pointColumns(m), QString("x y z r g b"));
    QVERIFY((m.colours[1] - Eigen::Vector3f(0, 128 / 255.0f, 0)).norm() < 1e-6f);
    m = read("fractions.xyz", "0 0 0 0.5 0.2 0.1\n1 0 0 0.9 0.9 0.9\n0 1 0 0 0 0\n");
    QCOMPARE(io::pointColumns(m), QString("x y z r g b"));
    QVERIFY((m.colours[0] - Eigen::Vector3f(0.5f, 0.2f, 0.1f)).norm() < 1e-6f);
    // unit vectors all in the first octant are normals, though every value lies in 0..1
    m = read("octant.xyz", "0 0 0 0 0 1\n1 0 0 0.6 0 0.8\n0 1 0 0.48 0.6 0.64\n");
    QCOMPARE(io::pointColumns(m), QString("x y z nx ny nz"));
    QCOMPARE(m.normals[1], Vec3(0.6, 0, 0.8));
    m = read("placeholders.xyz", "0 0 0 0 0 0\n1 0 0 0 0 0\n0 1 0 0 0 0\n");   // zeros written for missing normals
    QCOMPARE(io::pointColumns(m), QString("x y z"));
    m = read("nine.xyz", "0 0 0 0 0 -1 10 20 30\n1 0 0 0 0 -1 40 50 255\n");
    QCOMPARE(io::pointColumns(m), QString("x y z nx ny nz r g b"));
    QCOMPARE(m.normals[0], Vec3(0, 0, -1));
    QVERIFY((m.colours[1] - Eigen::Vector3f(40 / 255.0f, 50 / 255.0f, 1)).norm() < 1e-6f);
    // a PLY point cloud brings its normals and colours through assimp
    Mesh cloud = triangulate(scenes::sphere(200).particles(), 1.0);
    for (std::size_t v = 0; v < cloud.vertices.size(); ++v) cloud.colours.push_back(Eigen::Vector3f(1, 0.5f, 0));
    io::exportMesh(cloud, m_dir.filePath("cloud.ply"), "plyb");
    m = io::importPoints(m_dir.filePath("cloud.ply"));
    QCOMPARE(io::pointColumns(m), QString("x y z nx ny nz r g b"));
}

namespace {
/// Writes `bytes` to `name` in `dir`; the file's path.
QString writeFile(const QTemporaryDir& dir, const char* name, const QByteArray& bytes) {
    QFile f(dir.filePath(name));
    if (!f.open(QIODevice::WriteOnly) || f.write(bytes) != bytes.size()) qFatal("cannot write %s", qPrintable(f.fileName()));
    return f.fileName();
}
}  // namespace

// Point sets as other tools write them: CGAL's .pwn (x y z nx ny nz text),
// and OFF files of vertices alone (CGAL ships its kitten scan so; assimp
// refuses an OFF without faces), with normals as NOFF; a damaged OFF names
// its line.
void TestMeshIo::pointSetsInOtherSpellings() {
    const auto write = [this](const char* name, const QByteArray& bytes) { return writeFile(m_dir, name, bytes); };
    const QString pwn = write("scan.pwn", "0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n1 1 0.1 0 0 1\n");
    QVERIFY(io::isMeshPath(pwn));
    Mesh m = io::importPoints(pwn);
    QCOMPARE(int(m.vertices.size()), 4);
    QCOMPARE(io::pointColumns(m), QString("x y z nx ny nz"));
    QCOMPARE(m.vertices[3], Vec3(1, 1, 0.1));

    m = io::importPoints(write("cloud.off", "OFF\n# points only\n4 0 0\n\n 0 0 0\n1 0 0\n0 1 0 # a comment\n1 1 0.5\n"));
    QCOMPARE(int(m.vertices.size()), 4);
    QVERIFY(m.normals.empty());
    QCOMPARE(m.vertices[3], Vec3(1, 1, 0.5));
    m = io::importPoints(write("oriented.off", "NOFF 3 0 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 1 0\n"));
    QCOMPARE(io::pointColumns(m), QString("x y z nx ny nz"));
    QCOMPARE(m.normals[2], Vec3(0, 1, 0));
    // a mesh's OFF gives its vertices too, its faces dropped
    m = io::importPoints(write("tri.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"));
    QCOMPARE(int(m.vertices.size()), 3);
    QVERIFY(m.faces.empty());

    const std::pair<QByteArray, QString> damaged[] = {
        {"OFF\n3 0 0\n0 0 0\n1 0 0\n", "ends after 2 of its 3 vertices"},
        {"OFF\n3 0 0\n0 0 0\n1 zero 0\n0 1 0\n", "line 4"},
        {"OFF\n900000000 0 0\n0 0 0\n", "cannot fit"},
        {"OFF\nmany 0 0\n", "counts"},
    };
    for (const auto& [text, why] : damaged) {
        const QString path = write("damaged.off", text);
        try {
            io::importPoints(path);
            QFAIL(qPrintable("accepted " + QString(text)));
        } catch (const io::MeshError& e) {
            QVERIFY2(QString(e.what()).startsWith(path + ": ") && QString(e.what()).contains(why), e.what());
        }
    }
}

namespace {
template <typename T>
QByteArray bytesOf(T v, bool bigEndian) {
    QByteArray b(reinterpret_cast<const char*>(&v), sizeof v);
    if (bigEndian) std::reverse(b.begin(), b.end());
    return b;
}
}  // namespace

// PLY point clouds in the layouts other tools write: binary doubles with
// normals as CGAL writes them, the body's first byte a line feed (assimp 5.2
// skips it as the header's line end and reads every value a byte off: CGAL's
// oni.ply failed so), big-endian floats with byte colours after another
// element with lists, ASCII; damage names the file.
void TestMeshIo::plyPointCloudsReadAsWritten() {
    const auto write = [this](const char* name, const QByteArray& bytes) { return writeFile(m_dir, name, bytes); };
    const double lineFeedFirst = std::bit_cast<double>(std::uint64_t{0x3FC000000000000A});   // 0.125 and a little
    const Vec3 pts[3] = {{lineFeedFirst, -2.5, 3}, {1e-7, 4, -0.75}, {5, 6, 7.0625}};
    QByteArray doubles = "ply\nformat binary_little_endian 1.0\ncomment as CGAL writes\nelement vertex 3\n"
                         "property double x\nproperty double y\nproperty double z\n"
                         "property double nx\nproperty double ny\nproperty double nz\nend_header\n";
    for (const Vec3& p : pts)
        for (double v : {p.x(), p.y(), p.z(), 0.0, 0.0, 1.0}) doubles += bytesOf(v, false);
    const QString cgal = write("cgal.ply", doubles);
    for (const Mesh& m : {io::importPoints(cgal), io::importMesh(cgal)}) {
        QCOMPARE(int(m.vertices.size()), 3);
        QCOMPARE(io::pointColumns(m), QString("x y z nx ny nz"));
        for (int i = 0; i < 3; ++i) QCOMPARE(m.vertices[std::size_t(i)], pts[i]);
        QCOMPARE(m.normals[2], Vec3(0, 0, 1));
    }

    QByteArray big = "ply\nformat binary_big_endian 1.0\nelement camera 2\nproperty list uchar float view\n"
                     "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                     "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty int extra\nend_header\n";
    big += char(2) + bytesOf(1.0f, true) + bytesOf(2.0f, true) + char(0);   // two lists, one empty
    for (const Vec3& p : pts) {
        for (double v : {p.x(), p.y(), p.z()}) big += bytesOf(float(v), true);
        big += QByteArray("\xff\x80\x00", 3) + bytesOf(std::int32_t(7), true);
    }
    const Mesh coloured = io::importPoints(write("big.ply", big));
    QCOMPARE(io::pointColumns(coloured), QString("x y z r g b"));
    for (int i = 0; i < 3; ++i) QVERIFY((coloured.vertices[std::size_t(i)] - pts[i]).norm() < 1e-6);
    QVERIFY((coloured.colours[1] - Eigen::Vector3f(1, 128 / 255.0f, 0)).norm() < 1e-6f);

    const Mesh ascii = io::importPoints(write("ascii.ply", "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
                                                          "property float y\nproperty float z\nend_header\n1 2 3\n4 5 6\n"));
    QCOMPARE(ascii.vertices[1], Vec3(4, 5, 6));

    const std::pair<QByteArray, QString> damaged[] = {
        {doubles.left(doubles.size() - 20), "truncated"},
        {"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
         "end_header\n1 2 3\n4 five 6\n", "vertex 1"},
        {"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nend_header\n1 2\n4 5\n", "no x, y and z"},
        // a count no integer product of it holds, in an element before the vertices
        {"ply\nformat binary_little_endian 1.0\nelement camera 9223372036854775807\nproperty double f\n"
         "element vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n" + QByteArray(12, 'x'),
         "ends inside element 'camera'"},
    };
    for (const auto& [bytes, why] : damaged) {
        const QString path = write("damaged.ply", bytes);
        try {
            io::importPoints(path);
            QFAIL(qPrintable("accepted a damaged PLY: expected " + why));
        } catch (const io::MeshError& e) {
            QVERIFY2(QString(e.what()).startsWith(path + ": ") && QString(e.what()).contains(why), e.what());
        }
    }
}

void TestMeshIo::solidsMustBeClosed() {
    const QString closed = m_dir.filePath("solid.stl"), open = m_dir.filePath("open.stl");
    io::exportMesh(triangulate(scenes::sphere(300).particles(), 1.0), closed, "stlb");
    io::exportMesh(triangulate(scenes::hexSheet(100).particles(), 1.0), open, "stlb");
    QCOMPARE(analyze(io::importSolid(closed)).genus, 0);
    try {
        io::importSolid(open);
        QFAIL("accepted an open mesh as a solid");
    } catch (const io::MeshError& e) {
        QVERIFY2(QString(e.what()).contains("boundary edges"), e.what());
    }
}

// A write cut short (here by a file size limit of 8 KiB, as a full disk
// would) fails naming the user's path and the reason, in every format, and
// leaves the old file and no staging file.
void TestMeshIo::failedExportKeepsTheOldFile() {
    const Mesh m = triangulate(scenes::sphere(2000).particles(), 1.0);
    ::signal(SIGXFSZ, SIG_IGN);
    for (const io::MeshFormat& format : io::meshFormats()) {
        const QString path = m_dir.filePath(QString("keep-%1.%2").arg(format.id, format.extension));
        QFile f(path);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write("old");
        f.close();
        rlimit before{};
        ::getrlimit(RLIMIT_FSIZE, &before);
        const rlimit cap{8 * 1024, before.rlim_max};   // only files: the test's log on a pipe is not limited
        ::setrlimit(RLIMIT_FSIZE, &cap);
        QString error;
        try {
            io::exportMesh(m, path, format.id);
        } catch (const io::MeshError& e) {
            error = e.what();
        }
        ::setrlimit(RLIMIT_FSIZE, &before);
        // the 3MF zip is written by assimp by name, so its reason is not known, only that the archive is incomplete
        const QString why = QString(format.id) == "3mf" ? "the 3MF archive came out incomplete" : "file too large";
        QVERIFY2(error.startsWith(path + ": cannot write: " + why), qPrintable(format.id + QString(": ") + error));
        QVERIFY(f.open(QIODevice::ReadOnly));
        QCOMPARE(f.readAll(), QByteArray("old"));
        f.close();
    }
    QCOMPARE(QDir(m_dir.path()).entryList({".*surfel-tmp*"}, QDir::Hidden | QDir::Files).size(), 0);
    // no triangles: refused before anything is staged
    try {
        io::exportMesh(Mesh{}, m_dir.filePath("keep-objnomtl.obj"));
        QFAIL("expected an error");
    } catch (const io::MeshError& e) {
        QVERIFY2(QString(e.what()).contains("no triangles"), e.what());
    }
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
