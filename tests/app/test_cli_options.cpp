// SPDX-License-Identifier: GPL-3.0-or-later
// Every option the command line documents does what its help says, judged
// by what it writes: the scene's positions, the mesh file's bytes and
// header, the rendered image's pixels, the fit's report. test_cli covers the
// commands and their errors; this covers the options.
#include <QDir>
#include <QFile>
#include <QImage>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QRegularExpression>
#include <QTemporaryDir>
#include <QTextStream>
#include <QtEndian>
#include <QtTest>
#include <cmath>

namespace {

struct Run {
    int code;
    QString out, err;
};

Run surfel(const QStringList& args) {
    QProcess p;
    p.start(SURFEL_EXE, args);
    if (!p.waitForFinished(120000)) qFatal("surfel did not finish");
    return {p.exitCode(), QString::fromUtf8(p.readAllStandardOutput()), QString::fromUtf8(p.readAllStandardError())};
}

QJsonObject readJson(const QString& path) {
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly)) qFatal("cannot read %s", qPrintable(path));
    return QJsonDocument::fromJson(f.readAll()).object();
}

void writeJson(const QString& path, const QJsonObject& o) {
    QFile f(path);
    if (!f.open(QIODevice::WriteOnly | QIODevice::Truncate)) qFatal("cannot write %s", qPrintable(path));
    f.write(QJsonDocument(o).toJson());
}

QJsonObject info(const QString& scene) { return QJsonDocument::fromJson(surfel({"info", scene, "--json"}).out.toUtf8()).object(); }

/// A scene file's positions, x y z per particle.
std::vector<double> positions(const QString& scene) {
    std::vector<double> p;
    for (const QJsonValue v : readJson(scene)["particles"].toObject()["position"].toArray()) p.push_back(v.toDouble());
    return p;
}

double largestDifference(const std::vector<double>& a, const std::vector<double>& b) {
    if (a.size() != b.size()) return INFINITY;
    double d = 0;
    for (size_t k = 0; k < a.size(); ++k) d = std::max(d, std::abs(a[k] - b[k]));
    return d;
}

QByteArray bytes(const QString& path) {
    QFile f(path);
    return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

/// Pixels that differ from the image's corner (its background) by more than
/// a little in any channel.
int covered(const QImage& image) {
    const QColor bg = image.pixelColor(0, 0);
    int n = 0;
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) {
            const QColor c = image.pixelColor(x, y);
            n += std::abs(c.red() - bg.red()) + std::abs(c.green() - bg.green()) + std::abs(c.blue() - bg.blue()) > 24;
        }
    return n;
}

/// Pixels in which two images of one size differ.
int differing(const QImage& a, const QImage& b) {
    int n = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) n += a.pixel(x, y) != b.pixel(x, y);
    return n;
}

/// n points of the unit sphere (a Fibonacci spiral) as XYZ, leaving out
/// those within `hole` radians of the north pole.
QString spherePoints(const QString& path, int n, double hole) {
    QFile f(path);
    if (!f.open(QIODevice::WriteOnly)) qFatal("cannot write %s", qPrintable(path));
    QTextStream out(&f);
    for (int k = 0; k < n; ++k) {
        const double z = 1 - (2 * k + 1.0) / n, r = std::sqrt(1 - z * z), phi = 2.399963229728653 * k;
        if (std::acos(z) < hole) continue;
        out << r * std::cos(phi) << " " << r * std::sin(phi) << " " << z << "\n";
    }
    return path;
}

}  // namespace

class TestCliOptions : public QObject {
    Q_OBJECT
private slots:
    void newNoiseIsBoundedAndSeeded();
    void threadsChangeNoResult();
    void exportFormatOverridesTheExtension();
    void exportStepsRelaxFirst();
    void exportSubdividesAndScales();
    void heatColoursFollowTheHeat();
    void fitTopologyOptions();
    void renderModesCameraAndSolids();
    void embeddedFiguresAreTheGeneratedOnes();

private:
    QString file(const QString& name) const { return m_dir.filePath(name); }
    QTemporaryDir m_dir;
};

void TestCliOptions::newNoiseIsBoundedAndSeeded() {
    QCOMPARE(surfel({"new", "sheet", "--count", "400", "-o", file("flat.surfel")}).code, 0);
    QCOMPARE(surfel({"new", "sheet", "--count", "400", "--noise", "0.2", "--seed", "7", "-o", file("a.surfel")}).code, 0);
    QCOMPARE(surfel({"new", "sheet", "--count", "400", "--noise", "0.2", "--seed", "7", "-o", file("b.surfel")}).code, 0);
    QCOMPARE(surfel({"new", "sheet", "--count", "400", "--noise", "0.2", "--seed", "8", "-o", file("c.surfel")}).code, 0);
    const std::vector<double> flat = positions(file("flat.surfel")), a = positions(file("a.surfel"));
    QCOMPARE(a.size(), size_t(3 * 400));
    // "by up to A r0": each coordinate moves, none farther than A
    const double moved = largestDifference(flat, a);
    QVERIFY2(moved <= 0.2 + 1e-12 && moved > 0.1, qPrintable(QString::number(moved)));
    QCOMPARE(largestDifference(a, positions(file("b.surfel"))), 0.0);   // one seed, one scene
    QVERIFY(largestDifference(a, positions(file("c.surfel"))) > 0.1);   // another seed, another scene
    QCOMPARE(surfel({"new", "sheet", "--noise", "1.5", "-o", file("x.surfel")}).code, 2);
}

void TestCliOptions::threadsChangeNoResult() {
    // the force pass splits the particles into slabs but sums each
    // particle's forces in one order, so the thread count changes no bit
    QCOMPARE(surfel({"new", "sheet", "--count", "900", "--noise", "0.2", "--seed", "3", "-o", file("t.surfel")}).code, 0);
    std::vector<double> first;
    for (const char* threads : {"1", "2", "3"}) {
        const QString out = file(QString("t%1.surfel").arg(threads));
        const Run r = surfel({"relax", file("t.surfel"), "--steps", "100", "--threads", threads, "-o", out});
        QCOMPARE(r.code, 0);
        QCOMPARE(readJson(out)["params"].toObject()["threads"].toInt(), QString(threads).toInt());
        if (first.empty()) first = positions(out);
        else QCOMPARE(largestDifference(first, positions(out)), 0.0);
    }
    QVERIFY(largestDifference(first, positions(file("t.surfel"))) > 1e-3);   // it did relax
    const Run r = surfel({"relax", file("t.surfel"), "--steps", "1", "--threads", "0"});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains("--threads"), qPrintable(r.err));
}

void TestCliOptions::exportFormatOverridesTheExtension() {
    QCOMPARE(surfel({"new", "sphere", "--count", "300", "-o", file("s.surfel")}).code, 0);
    const int faces = info(file("s.surfel"))["faces"].toInt();
    QVERIFY(faces > 500);
    // the named format, whatever the file is called
    QCOMPARE(surfel({"export", file("s.surfel"), "-o", file("s.mesh"), "--format", "ply"}).code, 0);
    QVERIFY(bytes(file("s.mesh")).startsWith("ply\nformat ascii 1.0\n"));
    QCOMPARE(surfel({"export", file("s.surfel"), "-o", file("s.bin"), "--format", "plyb"}).code, 0);
    QVERIFY(bytes(file("s.bin")).startsWith("ply\nformat binary_little_endian 1.0\n"));
    QCOMPARE(surfel({"export", file("s.surfel"), "-o", file("s.ply"), "--format", "stlb"}).code, 0);
    const QByteArray stl = bytes(file("s.ply"));   // binary STL: 80-byte header, count, 50 bytes a face
    QCOMPARE(stl.size(), 84 + 50 * faces);
    QCOMPARE(qFromLittleEndian<quint32>(stl.constData() + 80), quint32(faces));
    QCOMPARE(surfel({"export", file("s.surfel"), "-o", file("s.txt"), "--format", "objnomtl"}).code, 0);
    const QByteArray obj = bytes(file("s.txt"));
    QCOMPARE(int(obj.count("\nf ")), faces);
    QVERIFY(!obj.contains("mtllib"));
    const Run bad = surfel({"export", file("s.surfel"), "-o", file("s.obj"), "--format", "dwg"});
    QCOMPARE(bad.code, 2);
    QVERIFY2(bad.err.contains("dwg"), qPrintable(bad.err));
}

void TestCliOptions::exportStepsRelaxFirst() {
    // `export --steps N` is relax for N steps, then export: byte for byte
    QCOMPARE(surfel({"new", "sheet", "--count", "400", "--noise", "0.1", "-o", file("n.surfel")}).code, 0);
    QCOMPARE(surfel({"export", file("n.surfel"), "--steps", "50", "-o", file("direct.ply")}).code, 0);
    QCOMPARE(surfel({"relax", file("n.surfel"), "--steps", "50", "-o", file("r.surfel")}).code, 0);
    QCOMPARE(surfel({"export", file("r.surfel"), "-o", file("later.ply")}).code, 0);
    QCOMPARE(surfel({"export", file("n.surfel"), "-o", file("unrelaxed.ply")}).code, 0);
    QCOMPARE(bytes(file("direct.ply")), bytes(file("later.ply")));
    QVERIFY(bytes(file("direct.ply")) != bytes(file("unrelaxed.ply")));
}

void TestCliOptions::exportSubdividesAndScales() {
    // one level of either scheme: four faces for one, the same closed genus-0
    // surface, manifold; --scale multiplies coordinates (the area by its square)
    QCOMPARE(surfel({"new", "sphere", "--count", "300", "-o", file("s.surfel")}).code, 0);
    QCOMPARE(surfel({"export", file("s.surfel"), "-o", file("coarse.obj")}).code, 0);
    const QJsonObject coarse = info(file("coarse.obj"));
    for (const QString scheme : {"discs", "loop"}) {
        const QString path = file("fine-" + scheme + ".obj");
        QCOMPARE(surfel({"export", file("s.surfel"), "--subdivide", scheme, "-o", path}).code, 0);
        const QJsonObject fine = info(path);
        QCOMPARE(fine["faces"].toInt(), 4 * coarse["faces"].toInt());
        QCOMPARE(fine["vertices"].toInt(), coarse["vertices"].toInt() + coarse["edges"].toInt());
        QCOMPARE(fine["genus"].toInt(), 0);
        QCOMPARE(fine["boundary_loops"].toInt(), 0);
        QCOMPARE(fine["non_manifold_vertices"].toInt(), 0);
        QCOMPARE(fine["inconsistent_edges"].toInt(), 0);
    }
    // the discs' surface passes through the particles and bulges past the
    // flat faces between them; Loop's lies inside
    QVERIFY(info(file("fine-discs.obj"))["area"].toDouble() > coarse["area"].toDouble());
    QVERIFY(info(file("fine-loop.obj"))["area"].toDouble() < coarse["area"].toDouble());
    QCOMPARE(surfel({"export", file("s.surfel"), "--scale", "1000", "-o", file("mm.obj")}).code, 0);
    const double ratio = info(file("mm.obj"))["area"].toDouble() / coarse["area"].toDouble();
    QVERIFY2(std::abs(ratio / 1e6 - 1) < 1e-6, qPrintable(QString::number(ratio)));
    // refused before the scene is read or relaxed: a scene that does not exist gives the option's error
    const Run bad = surfel({"export", file("none.surfel"), "--steps", "100000", "--subdivide", "butterfly", "-o", file("x.obj")});
    QCOMPARE(bad.code, 2);
    QVERIFY2(bad.err.contains("butterfly"), qPrintable(bad.err));
    QCOMPARE(surfel({"export", file("s.surfel"), "--scale", "-1", "-o", file("x.obj")}).code, 2);
    QVERIFY(!QFile::exists(file("x.obj")));
}

void TestCliOptions::heatColoursFollowTheHeat() {
    // the half of a sheet with x < 0 heated to 1: its vertices come out red,
    // the rest blue, and without the option the file has no colours
    QCOMPARE(surfel({"new", "sheet", "--count", "400", "-o", file("h.surfel")}).code, 0);
    QJsonObject root = readJson(file("h.surfel"));
    QJsonObject particles = root["particles"].toObject();
    const QJsonArray pos = particles["position"].toArray();
    QJsonArray heat;
    int hot = 0;
    for (int i = 0; i < particles["count"].toInt(); ++i) {
        const bool left = pos[3 * i].toDouble() < 0;
        heat.append(left ? 1.0 : 0.0);
        hot += left;
    }
    particles["heat"] = heat;
    root["particles"] = particles;
    writeJson(file("h.surfel"), root);
    QCOMPARE(info(file("h.surfel"))["hot"].toInt(), hot);

    QCOMPARE(surfel({"export", file("h.surfel"), "--heat-colours", "--format", "ply", "-o", file("h.ply")}).code, 0);
    QCOMPARE(surfel({"export", file("h.surfel"), "-o", file("plain.ply")}).code, 0);
    QVERIFY(!bytes(file("plain.ply")).contains("property uchar red"));
    const QByteArray ply = bytes(file("h.ply"));
    QTextStream in(ply);
    QStringList header;
    for (QString line = in.readLine(); line != "end_header" && !in.atEnd(); line = in.readLine()) header << line;
    QVERIFY2(header.contains("property uchar red"), qPrintable(header.join('\n')));
    const int vertices = header.filter("element vertex").value(0).section(' ', 2).toInt();
    int vertexLine = 0;
    while (vertexLine < header.size() && !header[vertexLine].startsWith("element vertex")) ++vertexLine;
    const int red = int(header.indexOf("property uchar red")) - vertexLine - 1;   // its column
    int reds = 0, blues = 0, wrong = 0;
    for (int v = 0; v < vertices; ++v) {
        const QStringList f = in.readLine().split(' ');
        QVERIFY2(f.size() > red + 2, qPrintable(f.join(' ')));
        const bool left = f[0].toDouble() < 0, isRed = f[red].toInt() > f[red + 2].toInt();
        reds += isRed;
        blues += !isRed;
        wrong += left != isRed;
    }
    QCOMPARE(wrong, 0);
    QVERIFY(reds > 150 && blues > 150);
}

void TestCliOptions::fitTopologyOptions() {
    // 1,500 points of a unit sphere (spacing about 0.11) with a hole around
    // the pole, 0.5 rad (about 1 across) or 0.25 rad (0.5 across)
    auto fit = [&](double hole, const QStringList& options) {
        const QString points = spherePoints(file("holed.xyz"), 1500, hole), report = file("fit.json");
        QFile::remove(report);
        const Run r = surfel(QStringList{"fit", points, "-o", file("fit.ply"), "--report", report} + options);
        if (r.code != 0) qWarning("%s", qPrintable(r.err));
        return readJson(report);
    };
    const QJsonObject found = fit(0.5, {});
    QCOMPARE(found["topology"].toString(), QString("open"));   // the rim is found
    QCOMPARE(found["boundary_loops"].toInt(), 1);
    const QJsonObject closed = fit(0.25, {"--closed"});
    QCOMPARE(closed["topology"].toString(), QString("closed"));   // grown over
    QCOMPARE(closed["boundary_loops"].toInt(), 0);
    QCOMPARE(closed["genus"].toInt(), 0);
    // an open surface bridges a hole no wider than --max-gap (default 5 r0)
    const QJsonObject open = fit(0.25, {"--open"}), narrow = fit(0.25, {"--open", "--max-gap", "0.1"}),
                      wide = fit(0.25, {"--open", "--max-gap", "0.8"});
    for (const QJsonObject& o : {open, narrow, wide}) QCOMPARE(o["topology"].toString(), QString("open"));
    QCOMPARE(open["boundary_loops"].toInt(), 0);
    QCOMPARE(narrow["max_gap"].toDouble(), 0.1);
    QCOMPARE(narrow["boundary_loops"].toInt(), 1);
    QCOMPARE(wide["max_gap"].toDouble(), 0.8);
    QCOMPARE(wide["boundary_loops"].toInt(), 0);
}

void TestCliOptions::renderModesCameraAndSolids() {
    const QString sphere = file("r.surfel");
    QCOMPARE(surfel({"new", "sphere", "--count", "300", "-o", sphere}).code, 0);
    auto render = [&](const QString& scene, const QStringList& options) {
        const QString png = file("r.png");
        QFile::remove(png);
        const Run r = surfel(QStringList{"render", scene, "-o", png, "--size", "160x120"} + options);
        if (r.code != 0) qWarning("%s", qPrintable(r.err));
        return QImage(png);
    };
    const QImage smooth = render(sphere, {});
    QCOMPARE(smooth.size(), QSize(160, 120));
    const int full = covered(smooth);
    QVERIFY2(full > 0.1 * 160 * 120, qPrintable(QString::number(full)));
    // each mode draws the sphere, and each differently
    std::vector<QImage> modes;
    for (const char* mode : {"points", "axes", "discs", "wireframe", "flat", "smooth"}) {
        modes.push_back(render(sphere, {"--mode", mode}));
        QVERIFY2(covered(modes.back()) > 0.02 * 160 * 120, mode);
    }
    for (size_t a = 0; a < modes.size(); ++a)
        for (size_t b = a + 1; b < modes.size(); ++b) QVERIFY2(differing(modes[a], modes[b]) > 50, qPrintable(QString("%1 %2").arg(a).arg(b)));
    QVERIFY(covered(modes[3]) < covered(modes[5]));   // a wireframe covers less than the surface
    QCOMPARE(differing(modes[5], smooth), 0);          // smooth is the default
    // zoom 2 is twice the distance: the sphere covers about a quarter
    const double ratio = double(covered(render(sphere, {"--camera", "0,0,2"}))) / covered(render(sphere, {"--camera", "0,0,1"}));
    QVERIFY2(ratio > 0.2 && ratio < 0.32, qPrintable(QString::number(ratio)));
    // the weld figure seen from the side and from above
    const QImage side = render(":weld", {"--camera", "0,0"}), above = render(":weld", {"--camera", "0,80"});
    QVERIFY(differing(side, above) > 500);
    // --no-solids leaves out the weld's tool and nothing else: no pixel
    // changes where the scene has no solid
    QVERIFY(differing(render(":weld", {}), render(":weld", {"--no-solids"})) > 100);
    QCOMPARE(differing(render(sphere, {}), render(sphere, {"--no-solids"})), 0);
}

void TestCliOptions::embeddedFiguresAreTheGeneratedOnes() {
    // the gallery's commands run the figures embedded in the executable; each
    // must be the scene `surfel new FIGURE` makes today
    const QString help = surfel({"--help"}).out;
    const QRegularExpression name("':([a-z-]+)'");
    int figures = 0;
    for (auto it = name.globalMatch(help.section("SCENE may be", 1)); it.hasNext();) {
        const QString figure = it.next().captured(1);
        if (figure == "default") continue;
        ++figures;
        const QString made = file(figure + ".surfel");
        QCOMPARE(surfel({"new", figure, "-o", made}).code, 0);
        const QJsonObject embedded = info(":" + figure), fresh = info(made);
        for (const char* key : {"particles", "solids", "springs", "timeline_steps", "fixed", "hot"})
            QVERIFY2(embedded[key] == fresh[key], qPrintable(figure + " " + key));
        QVERIFY2(embedded["timeline_steps"].toInt() > 100, qPrintable(figure));
        // positions to the digits the files keep
        const Run save = surfel({"relax", ":" + figure, "--steps", "1", "-o", file("e.surfel")});
        QCOMPARE(save.code, 0);
        const Run again = surfel({"relax", made, "--steps", "1", "-o", file("f.surfel")});
        QCOMPARE(again.code, 0);
        const double d = largestDifference(positions(file("e.surfel")), positions(file("f.surfel")));
        QVERIFY2(d < 1e-9, qPrintable(QString("%1: %2").arg(figure).arg(d)));
    }
    QCOMPARE(figures, 7);
}

QTEST_GUILESS_MAIN(TestCliOptions)
#include "test_cli_options.moc"
