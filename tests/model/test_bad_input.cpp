// SPDX-License-Identifier: GPL-3.0-or-later
// The malformed-input corpus (tests/data/bad): every file gives an error that
// names the file and the problem, or a correct result. Every file of the
// corpus must have an expectation here, so a new file cannot go untested.
#include "model/fit.h"
#include "model/io/mesh_io.h"
#include "model/io/scene_file.h"

#include <QDir>
#include <QTemporaryDir>
#include <QtTest>
#include <cmath>
#include <map>

using namespace surfel::model;

namespace {

/// What a corpus file must give: an error containing `error`, or (error
/// empty) a result with these counts; -1 is not checked.
struct Expect {
    QString error;
    int count = -1;   ///< particles of a scene, vertices of a mesh or point set
    QString fitError;      ///< point sets: the fit must fail with this ...
    int fitGenus = -1;     ///< ... or give this genus
    int fitLoops = -1;     ///< and this many boundary loops
};

Expect error(const char* text) {
    Expect e;
    e.error = text;
    return e;
}
Expect result(int count) {
    Expect e;
    e.count = count;
    return e;
}
Expect pointsFitFails(int count, const char* text) {
    Expect e = result(count);
    e.fitError = text;
    return e;
}
Expect pointsFit(int count, int genus, int loops) {
    Expect e = result(count);
    e.fitGenus = genus;
    e.fitLoops = loops;
    return e;
}

const std::map<QString, Expect>& expectations() {
    static const std::map<QString, Expect> expected = {
        // scenes
        {"empty.surfel", error("file is empty")},
        {"whitespace.surfel", error("file is empty")},
        {"binary-garbage.surfel", error("not a Surfel scene: binary data (a NUL byte at byte 8)")},
        {"nul-bytes.surfel", error("not a Surfel scene: binary data (a NUL byte at byte 26)")},
        {"truncated.surfel", error("not valid JSON")},
        {"deeply-nested.surfel", error("too deeply nested")},
        {"top-level-array.surfel", error("top level is not a JSON object")},
        {"wrong-format.surfel", error("not a Surfel scene")},
        {"version-0.surfel", error("unsupported scene version 0")},
        {"version-99.surfel", error("unsupported scene version 99")},
        {"version-string.surfel", error("version must be a number")},
        {"infinite-coordinate.surfel", error("not valid JSON")},   // JSON has no infinity
        {"nan-coordinate.surfel", error("not valid JSON")},
        {"huge-coordinate.surfel", error("particle 0 position is too far from the origin")},
        {"count-too-large.surfel", error("particles.id has 2 values, expected 3")},
        {"count-negative.surfel", error("particles.count is negative")},
        {"count-absurd.surfel", error("particles.count")},
        {"duplicate-id.surfel", error("id 1 is used twice")},
        {"negative-r0.surfel", error("r0 must be a positive number")},
        {"psi-b-above-a.surfel", error("b < a")},
        {"zero-default-mass.surfel", error("mass must be positive")},
        {"zero-dt.surfel", error("dt must be positive")},
        {"negative-dt.surfel", error("dt must be positive")},
        {"zero-particle-mass.surfel", error("particle 1 mass and inertia must be positive")},
        {"spring-to-missing-particle.surfel", error("a spring names a particle that does not exist")},
        {"solid-mesh-index-out-of-range.surfel", error("vertex index out of range")},
        {"particles-not-object.surfel", error("particles is missing or not an object")},
        // found by fuzz_scene: a quaternion whose norm overflows normalised to zero
        {"orientation-overflow.surfel", error("particle 8 orientation is not a rotation")},
        // creation rules that would fill space without limit are refused
        {"stretch-r-empty-tiny.surfel", error("0.5 <= r_empty <= d_max")},
        {"grow-r-empty-tiny.surfel", error("r_empty >= 0.5")},
        {"grow-n-max-huge.surfel", error("n_max <= 64")},
        // valid, but no step of it is finite at any dt: the commands that step
        // it exit 1 naming the step (test_cli)
        {"spring-force-overflows.surfel", result(2)},
        {"valid-two-particles.surfel", result(2)},
        {"valid-empty-world.surfel", result(0)},
        // PLY
        {"empty.ply", error("is empty")},
        {"header-truncated.ply", error("no end_header")},   // assimp 5.2 hangs on this one
        {"garbage.ply", error("the first line is not 'ply'")},
        // found by fuzz_mesh: assimp 5.2 loops forever on this header
        {"header-unknown-keyword.ply", error("PLY header line 3 is not a PLY header line")},
        // found by fuzz_mesh: assimp reads "pLy" as PLY and loops on the rest
        {"header-magic-case.ply", error("the first line is not 'ply'")},
        {"wrong-version.ply", error("unsupported PLY version 2.0")},
        {"ascii-fewer-vertices.ply", error("truncated")},   // assimp returns the 2 it finds
        {"binary-truncated.ply", error("truncated")},
        {"binary-vertex-count-absurd.ply", error("truncated")},   // assimp tries to allocate it
        {"face-index-out-of-range.ply", error("uses vertex 7, but the mesh has 3")},
        {"binary-negative-index.ply", error("but the mesh has 3")},
        {"binary-list-overrun.ply", error("but the mesh has 3")},
        {"nan-vertex.ply", error("vertex 1 is not finite")},
        {"huge-vertex.ply", error("vertex 1: the point lies too far from the origin")},
        {"zero-vertices.ply", error("holds no points")},
        {"one-point.ply", pointsFitFails(1, "needs at least 4 points")},
        // OBJ
        {"empty.obj", error("too small")},
        {"comments-only.obj", error("holds no vertices")},
        {"garbage.obj", error("binary data (a NUL byte at byte 7) in a text format")},
        {"face-index-out-of-range.obj", error("index out of range")},
        {"negative-index-out-of-range.obj", error("index out of range")},
        {"nan-vertex.obj", error("vertex 1 is not finite")},
        {"infinite-vertex.obj", error("vertex 1 is not finite")},
        {"short-vertex.obj", error("too small")},
        {"one-vertex.obj", error("too small")},
        {"face-without-vertices.obj", error("too small")},
        // STL
        {"empty.stl", error("empty")},
        {"ascii-truncated.stl", error("cannot read mesh")},
        {"binary-facet-count-too-large.stl", error("cannot read mesh")},
        {"binary-zero-facets.stl", error("no facets")},
        {"header-only.stl", error("cannot read mesh")},
        {"binary-nan-vertex.stl", error("is not finite")},
        // XYZ
        {"empty.xyz", error("holds no points")},
        {"comments-only.xyz", error("holds no points")},
        {"binary-garbage.xyz", error("line 1 holds binary data (a NUL byte)")},
        {"two-columns.xyz", error("line 1: expected 3, 6 or 9 numbers (x y z, then normals or colours), found 2")},
        {"words.xyz", error("line 1: 'x' is not a finite number")},
        {"nan.xyz", error("line 2: 'nan' is not a finite number")},
        {"inf.xyz", error("line 2: 'inf' is not a finite number")},
        {"overflow.xyz", error("line 2: '1e400' is not a finite number")},
        {"huge-coordinates.xyz", error("line 2: the point lies too far from the origin")},
        {"byte-order-mark.xyz", pointsFitFails(3, "needs at least 4 points")},   // the mark is not a number
        {"nul-byte.xyz", error("line 2 holds binary data (a NUL byte)")},
        {"one-endless-line.xyz", error("line 1 is longer than 4096 characters")},
        {"normals-on-some-lines.xyz", pointsFitFails(2, "needs at least 4 points")},
        {"one-point.xyz", pointsFitFails(1, "needs at least 4 points")},
        {"two-points.xyz", pointsFitFails(2, "needs at least 4 points")},
        {"identical.xyz", pointsFitFails(50, "all points are identical")},
        {"collinear.xyz", pointsFitFails(50, "collinear")},
        {"coplanar-grid.xyz", pointsFit(900, 0, 1)},            // a flat patch: open, one rim
        {"sphere-each-point-three-times.xyz", pointsFit(2400, 0, 0)},   // duplicates joined
        // glTF and other assimp formats
        {"empty.gltf", error("cannot read mesh")},
        {"truncated.gltf", error("cannot read mesh")},
        {"not-gltf.gltf", error("cannot read mesh")},
        {"buffer-file-missing.gltf", error("missing.bin")},
        {"accessor-past-buffer.gltf", error("out of range")},
        {"truncated.glb", error("cannot read mesh")},
        {"truncated.dae", error("malformed XML")},
        {"garbage.3mf", error("cannot read mesh")},
        // found by fuzz_mesh: assimp's zip reader aborts on a bad CRC; the import runs in a child process
        {"damaged-crc.3mf", error("the importer crashed on this file (assimp, signal 6)")},
        {"truncated.fbx", error("too short")},
        // a file's first bytes must be able to begin its format: a zero-filled file is refused
        // from them, not read whole by assimp (2 GB of zeros took it 58 s)
        {"zeros.obj", error("binary data (a NUL byte at byte 0) in a text format")},
        {"zeros.glb", error("does not begin with 'glTF'")},
        {"zeros.3mf", error("does not begin with 'PK'")},
        {"sheet-with-ply-extension.ply", error("the first line is not 'ply'")},
    };
    return expected;
}

QString corpusDir() { return QStringLiteral(SURFEL_TEST_DATA "/bad"); }

/// Loads a corpus file through the reader its extension selects; returns
/// the particles of a scene or the vertices of a mesh (kept in `points`).
int load(const QString& path, Mesh& points) {
    if (path.endsWith(".surfel")) return io::loadScene(path).particles().size();
    points = path.endsWith(".xyz") ? io::importPoints(path) : io::importMesh(path);
    return int(points.vertices.size());
}

}  // namespace

class TestBadInput : public QObject {
    Q_OBJECT
private slots:
    void everyCorpusFileHasAnExpectation();
    void corpus_data();
    void corpus();
    void aMillionPoints();
    void solidsNeedAClosedMesh();
    void parametersOutOfRangeAreRefusedWhereSet_data();
    void parametersOutOfRangeAreRefusedWhereSet();

private:
    QTemporaryDir m_dir;
};

void TestBadInput::everyCorpusFileHasAnExpectation() {
    const QStringList files = QDir(corpusDir()).entryList(QDir::Files);
    QVERIFY(files.size() >= 80);
    for (const QString& f : files) QVERIFY2(expectations().count(f), qPrintable(f + " has no expectation"));
    for (const auto& [name, e] : expectations()) QVERIFY2(files.contains(name), qPrintable(name + " is missing"));
}

void TestBadInput::corpus_data() {
    QTest::addColumn<QString>("file");
    for (const auto& [name, e] : expectations()) QTest::newRow(qPrintable(name)) << name;
}

void TestBadInput::corpus() {
    QFETCH(QString, file);
    const Expect& e = expectations().at(file);
    const QString path = corpusDir() + "/" + file;
    int count = -1;
    Mesh points;
    try {
        count = load(path, points);
    } catch (const std::exception& ex) {
        const QString what = ex.what();
        QVERIFY2(!e.error.isEmpty(), qPrintable("unexpected error: " + what));
        QVERIFY2(what.startsWith(path + ": "), qPrintable("the error does not name the file: " + what));
        QVERIFY2(what.contains(e.error), qPrintable("expected '" + e.error + "', got: " + what));
        QVERIFY2(!what.contains('\n'), "errors are one line");
        return;
    }
    QVERIFY2(e.error.isEmpty(), qPrintable("accepted; expected the error '" + e.error + "'"));
    QCOMPARE(count, e.count);
    if (e.fitError.isEmpty() && e.fitGenus < 0) return;

    // a readable point set: the fit decides whether it spans a surface
    std::vector<Vec3> pts(points.vertices.begin(), points.vertices.end());
    try {
        const FitResult r = fit(pts);
        QVERIFY2(e.fitError.isEmpty(), qPrintable("fitted; expected the error '" + e.fitError + "'"));
        QCOMPARE(r.topology.components, 1);
        QCOMPARE(r.topology.genus, e.fitGenus);
        QCOMPARE(r.topology.boundaryLoops, e.fitLoops);
        QCOMPARE(r.topology.flippedFaces, 0);
        for (int i = 0; i < r.world.particles().size(); ++i) QVERIFY(r.world.particles().p[i].allFinite());
    } catch (const FitError& ex) {
        QVERIFY2(!e.fitError.isEmpty(), ex.what());
        QVERIFY2(QString(ex.what()).contains(e.fitError), ex.what());
    }
}

void TestBadInput::aMillionPoints() {
    // large but valid: read completely, every point kept
    const QString path = m_dir.filePath("million.xyz");
    QFile f(path);
    QVERIFY(f.open(QIODevice::WriteOnly));
    QByteArray text;
    // a million (a tenth of that in the sanitizer builds, which run it ten times slower)
    const int n = qEnvironmentVariableIsSet("SURFEL_QUICK_TESTS") ? 100000 : 1000000;
    text.reserve(n * 30);
    for (int i = 0; i < n; ++i) {
        const double t = i * 2.399963, z = 1 - 2 * (i + 0.5) / n, r = std::sqrt(1 - z * z);   // Fibonacci sphere
        text += QByteArray::number(r * std::cos(t), 'g', 9) + ' ' + QByteArray::number(r * std::sin(t), 'g', 9) + ' ' +
                QByteArray::number(z, 'g', 9) + '\n';
    }
    f.write(text);
    f.close();
    const Mesh m = io::importPoints(path);
    QCOMPARE(int(m.vertices.size()), n);
    QVERIFY(std::abs(m.vertices[n / 2].norm() - 1) < 1e-6);
    // a million points on one line are refused before any work is done
    std::vector<Vec3> line(n);
    for (int i = 0; i < n; ++i) line[i] = Vec3(i, 2.0 * i, -i);
    QVERIFY_THROWS_EXCEPTION(FitError, fit(line));
}

void TestBadInput::solidsNeedAClosedMesh() {
    // a point cloud or a flat patch is no solid; the error names the defect
    for (const char* name : {"one-point.ply", "coplanar-grid.xyz"}) {
        const QString path = corpusDir() + "/" + name;
        try {
            io::importSolid(path);
            QFAIL("accepted as a solid");
        } catch (const io::MeshError& e) {
            QVERIFY2(QString(e.what()).startsWith(path + ": "), e.what());
        }
    }
}

void TestBadInput::parametersOutOfRangeAreRefusedWhereSet_data() {
    QTest::addColumn<int>("which");
    QTest::addColumn<QString>("reason");
    const char* rows[][2] = {{"negative r0", "r0 must be a positive number"}, {"b > a", "b < a"},
                             {"zero mass", "mass must be positive"},       {"zero dt", "dt must be positive"},
                             {"negative dt", "dt must be positive"},       {"NaN epsilon", "epsilon"},
                             {"cutoff inside r0", "cutoff must lie in"},  {"negative threads", "threads"},
                             {"zero inertia", "inertia must be positive"}};
    for (int k = 0; k < int(std::size(rows)); ++k) QTest::newRow(rows[k][0]) << k << rows[k][1];
}

void TestBadInput::parametersOutOfRangeAreRefusedWhereSet() {
    QFETCH(int, which);
    QFETCH(QString, reason);
    World w;
    Params good = w.params();
    good.r0 = 0.5;
    QVERIFY(w.setParams(good).empty());
    Params bad = good;
    switch (which) {
        case 0: bad.r0 = -1; break;
        case 1: bad.psiB = 2 * bad.psiA; break;
        case 2: bad.mass = 0; break;
        case 3: bad.dt = 0; break;
        case 4: bad.dt = -0.01; break;
        case 5: bad.epsilon = std::nan(""); break;
        case 6: bad.cutoff = 0.5; break;
        case 7: bad.threads = -1; break;
        default: bad.inertia = 0; break;
    }
    const std::vector<std::string> problems = w.setParams(bad);
    QVERIFY(!problems.empty());
    QVERIFY2(QString::fromStdString(problems.front()).contains(reason), problems.front().c_str());
    QCOMPARE(w.params().r0, 0.5);   // the world keeps what it had
    QCOMPARE(w.params().dt, good.dt);
    QCOMPARE(w.params().mass, good.mass);
    // a scene file carrying the same value is refused with the same reason
    QByteArray scene = io::serializeScene(w);
    const QByteArray key = which == 3 || which == 4 ? "\"dt\":" : which == 2 ? "\"mass\":" : which == 0 ? "\"r0\":" : "";
    if (key.isEmpty()) return;
    const qsizetype at = scene.indexOf(key);
    QVERIFY(at >= 0);
    const qsizetype end = scene.indexOf(',', at);
    scene.replace(at, end - at, key + (which == 2 ? "0" : which == 3 ? "0" : "-1"));
    try {
        io::parseScene(scene, "edited.surfel");
        QFAIL("accepted");
    } catch (const io::SceneError& e) {
        QVERIFY2(QString(e.what()).startsWith("edited.surfel: invalid parameter: " + reason.left(6)), e.what());
    }
}

QTEST_GUILESS_MAIN(TestBadInput)
#include "test_bad_input.moc"
