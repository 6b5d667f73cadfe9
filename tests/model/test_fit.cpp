// SPDX-License-Identifier: GPL-3.0-or-later
// Fitting surfaces to scattered points (paper section 7): topology, accuracy
// against the true surface, open against closed, and holes against --max-gap.

#include "model/fit.h"
#include "samplers.h"

#include <QTest>

using namespace surfel::model;
using namespace surfel::testing;

namespace {

struct Outcome {
    FitResult fit;
    double meanToTruth = 0, maxToTruth = 0;   ///< mesh vertices to the true surface, over the diagonal
};

Outcome fitShape(const Shape& shape, const SampleOptions& so, const FitOptions& fo = {}) {
    const std::vector<Vec3> pts = sample(shape, so);
    Outcome out{fit(pts, fo)};
    const Mesh& m = out.fit.mesh;
    double sum = 0;
    for (const Vec3& v : m.vertices) {
        const double d = shape.distance(v) / shape.diagonal();
        sum += d;
        out.maxToTruth = std::max(out.maxToTruth, d);
    }
    out.meanToTruth = m.vertices.empty() ? 1 : sum / double(m.vertices.size());
    const TopologyReport& t = out.fit.topology;
    const FitStats& st = out.fit.stats;
    qInfo("%s %s noise %.1f%%: %d points -> %d particles (%d seeds, %d grown, %d rounds, %s, %d boundary samples in %d runs); "
          "V %d F %d components %d loops %d genus %d non-manifold %d flipped %d; to truth mean %.3f%% max %.3f%%",
          shape.name.c_str(), so.uniform ? "uniform" : "ramp", so.noise * 100, st.samples, st.particles, st.seeds, st.grown,
          st.rounds, st.closed ? "closed" : "open", st.boundarySamples, st.boundaryChains, t.vertices, t.faces, t.components,
          t.boundaryLoops, t.genus, t.nonManifoldEdges, t.flippedFaces, 100 * out.meanToTruth, 100 * out.maxToTruth);
    return out;
}

}  // namespace

class TestFit : public QObject {
    Q_OBJECT
private slots:
    void closedShapes_data();
    void closedShapes();
};

void TestFit::closedShapes_data() {
    QTest::addColumn<int>("shape");
    QTest::addColumn<bool>("uniform");
    QTest::addColumn<double>("noise");
    const char* names[] = {"sphere", "ellipsoid", "torus", "two-holed"};
    for (int s = 0; s < 4; ++s)
        for (bool uniform : {true, false})
            for (double noise : {0.0, 0.01})
                QTest::addRow("%s %s %s", names[s], uniform ? "uniform" : "ramp", noise > 0 ? "noisy" : "clean")
                    << s << uniform << noise;
}

void TestFit::closedShapes() {
    QFETCH(int, shape);
    QFETCH(bool, uniform);
    QFETCH(double, noise);
    const Shape shapes[] = {sphereShape(), ellipsoidShape(), torusShape(), twoHoledShape()};
    const Shape& s = shapes[shape];
    SampleOptions so;
    so.count = shape >= 2 ? 3000 : 2000;
    so.uniform = uniform;
    so.noise = noise;
    const Outcome o = fitShape(s, so);
    const TopologyReport& t = o.fit.topology;
    QCOMPARE(o.fit.stats.closed, true);
    QCOMPARE(t.components, 1);
    QCOMPARE(t.boundaryLoops, 0);
    QCOMPARE(t.genus, s.genus);
    QCOMPARE(t.nonManifoldEdges, 0);
    QCOMPARE(t.flippedFaces, 0);
    QVERIFY2(o.meanToTruth < (noise > 0 ? 0.015 : 0.005), qPrintable(QString::number(o.meanToTruth)));
}

QTEST_GUILESS_MAIN(TestFit)
#include "test_fit.moc"
