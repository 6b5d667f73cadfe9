// SPDX-License-Identifier: GPL-3.0-or-later
// Headless rendering through OSMesa: every mode of a fixed scene against a
// reviewed reference image, within a tolerance; a wrong camera or a missing
// mesh must fail the same check. No display needed.
//
// To accept new references after a reviewed change, run with
// SURFEL_UPDATE_BASELINES=1 and look at the files before committing.
#include "model/scenes/generators.h"
#include "model/triangulate.h"
#include "views/render/osmesa_context.h"
#include "views/render/renderer.h"

#include <QDir>
#include <QImage>
#include <QtTest>

using namespace surfel;
using namespace surfel::model;

namespace {

constexpr int kSize = 300;

struct Difference {
    double meanAbs = 0;      ///< mean absolute channel difference, 0..255
    double badPixels = 0;    ///< share of pixels with a channel off by more than 48
};

Difference compare(const QImage& a, const QImage& b) {
    Difference d;
    if (a.size() != b.size()) return {255, 1};
    double sum = 0;
    long bad = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            const QRgb p = a.pixel(x, y), q = b.pixel(x, y);
            const int dr = std::abs(qRed(p) - qRed(q)), dg = std::abs(qGreen(p) - qGreen(q)),
                      db = std::abs(qBlue(p) - qBlue(q));
            sum += dr + dg + db;
            bad += std::max({dr, dg, db}) > 48;
        }
    const double n = double(a.width()) * a.height();
    d.meanAbs = sum / (3 * n);
    d.badPixels = bad / n;
    return d;
}

bool similar(const Difference& d) { return d.meanAbs < 1.5 && d.badPixels < 0.005; }

/// A torus with a crease ring, a few pinned and a hot patch, so every
/// colouring shows.
World fixture() {
    World w = scenes::torus(700);
    ParticleSet& s = w.particles();
    for (int i = 0; i < s.size(); ++i) {
        if (std::abs(s.p[i].y()) < 0.4 && s.p[i].x() > 0) s.flags[i] |= ParticleFlag::Unoriented;
        if (s.p[i].x() < -4) s.heat[i] = 1;
        if (i % 97 == 0) s.flags[i] |= ParticleFlag::Fixed;
    }
    return w;
}

views::Camera fixedCamera() {
    views::Camera c;
    c.width = c.height = kSize;
    c.target = Vec3::Zero();
    c.distance = 30;
    c.yaw = 30 * M_PI / 180;
    c.pitch = 35 * M_PI / 180;
    return c;
}

QImage renderImage(const World& w, const views::Camera& cam, render::RenderMode mode, bool withMesh = true) {
    const ParticleSet& s = w.particles();
    const Mesh mesh = withMesh ? triangulate(s, w.params().r0) : Mesh{};
    std::vector<float> heat;
    const render::RenderScene scene = render::sceneOf(s, w.params().r0, &mesh, heat);
    std::vector<std::uint8_t> rgba;
    std::string error;
    if (!render::renderOffscreen(scene, cam, mode, rgba, &error)) qFatal("rendering failed: %s", error.c_str());
    return QImage(rgba.data(), cam.width, cam.height, 4 * cam.width, QImage::Format_RGBA8888).copy();
}

QString baselinePath(render::RenderMode mode) {
    return QString(SURFEL_BASELINE_DIR) + "/" + render::toString(mode) + ".png";
}

}  // namespace

class TestRender : public QObject {
    Q_OBJECT
private slots:
    void modesMatchReferences_data();
    void modesMatchReferences();
    void wrongCameraFails();
    void missingMeshFails();
    void backgroundAndCoverage();
    void particlesDrawnAPartAtATimeLookTheSame();
};

void TestRender::modesMatchReferences_data() {
    QTest::addColumn<int>("mode");
    for (int m = 0; m < 6; ++m) QTest::newRow(render::toString(render::RenderMode(m))) << m;
}

void TestRender::modesMatchReferences() {
    QFETCH(int, mode);
    const auto m = render::RenderMode(mode);
    const QImage actual = renderImage(fixture(), fixedCamera(), m);
    if (qEnvironmentVariableIsSet("SURFEL_UPDATE_BASELINES")) {
        QVERIFY(actual.save(baselinePath(m)));
        QSKIP("baseline written");
    }
    const QImage expected(baselinePath(m));
    QVERIFY2(!expected.isNull(), qPrintable("missing reference " + baselinePath(m)));
    const Difference d = compare(actual, expected.convertToFormat(QImage::Format_RGBA8888));
    qInfo("%s: mean difference %.3f, %.4f%% pixels off", render::toString(m), d.meanAbs, 100 * d.badPixels);
    if (!similar(d)) {   // leave the evidence in the build tree
        actual.save(QDir::currentPath() + "/actual-" + render::toString(m) + ".png");
        QFAIL("image differs from its reference");
    }
}

void TestRender::wrongCameraFails() {
    views::Camera turned = fixedCamera();
    turned.yaw += 25 * M_PI / 180;
    for (auto m : {render::RenderMode::Points, render::RenderMode::Discs, render::RenderMode::Smooth}) {
        const Difference d = compare(renderImage(fixture(), turned, m), QImage(baselinePath(m)).convertToFormat(QImage::Format_RGBA8888));
        qInfo("%s with a turned camera: mean %.3f, %.3f%% off", render::toString(m), d.meanAbs, 100 * d.badPixels);
        QVERIFY(!similar(d));
    }
}

void TestRender::missingMeshFails() {
    const auto m = render::RenderMode::Smooth;
    const Difference d = compare(renderImage(fixture(), fixedCamera(), m, false),
                                 QImage(baselinePath(m)).convertToFormat(QImage::Format_RGBA8888));
    QVERIFY(!similar(d));
}

void TestRender::backgroundAndCoverage() {
    const QImage img = renderImage(fixture(), fixedCamera(), render::RenderMode::Smooth);
    const QRgb corner = img.pixel(0, 0);
    QCOMPARE(qRed(corner), 33);   // the clear colour 0.13, 0.14, 0.16
    QCOMPARE(qGreen(corner), 36);
    QCOMPARE(qBlue(corner), 41);
    int covered = 0;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) covered += img.pixel(x, y) != corner;
    const double share = double(covered) / (img.width() * img.height());
    qInfo("surface covers %.1f%% of the image", 100 * share);
    QVERIFY(share > 0.15 && share < 0.9);
}

// A GL may give a buffer texture as few as 65,536 texels, 21,845 particles:
// more are drawn a part at a time. Parts of 100 of the fixture's 700
// particles must give the very image one draw gives, in every particle mode.
void TestRender::particlesDrawnAPartAtATimeLookTheSame() {
    const World w = fixture();
    std::vector<float> heat;
    const render::RenderScene scene = render::sceneOf(w.particles(), w.params().r0, nullptr, heat);
    const views::Camera cam = fixedCamera();
    render::OffscreenContext context;
    std::string error;
    QVERIFY2(context.create(cam.width, cam.height, &error), error.c_str());
    render::Renderer renderer;
    QVERIFY2(renderer.initialize(&render::OffscreenContext::getProcAddress, nullptr, &error), error.c_str());
    for (auto m : {render::RenderMode::Points, render::RenderMode::Axes, render::RenderMode::Discs}) {
        renderer.setParticlesPerDrawCap(0);
        renderer.draw(scene, cam, m);
        const std::vector<std::uint8_t> whole = context.pixels();
        renderer.setParticlesPerDrawCap(100);
        renderer.draw(scene, cam, m);
        const std::vector<std::uint8_t> parts = context.pixels();
        long differ = 0;
        for (std::size_t k = 0; k < whole.size(); ++k) differ += whole[k] != parts[k];
        qInfo("%s in parts of 100: %ld of %zu bytes differ", render::toString(m), differ, whole.size());
        QCOMPARE(differ, 0L);
        const QImage img(parts.data(), cam.width, cam.height, 4 * cam.width, QImage::Format_RGBA8888);
        QVERIFY(similar(compare(img, QImage(baselinePath(m)).convertToFormat(QImage::Format_RGBA8888))));
    }
    renderer.release();
}

QTEST_GUILESS_MAIN(TestRender)
#include "test_render.moc"
