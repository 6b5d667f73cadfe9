// SPDX-License-Identifier: GPL-3.0-or-later
// Outcomes of the physics on whole scenes: sheets relax to planes, spheres
// keep their shape, and orientation is what gives a sheet bending stiffness.
#include "test_util.h"

#include "model/scenes/generators.h"

#include <QtTest>

using namespace surfel::model;
using namespace surfel::test;

namespace {

void perturb(World& w, unsigned seed, double inPlane, double outOfPlane, double tilt) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    ParticleSet& s = w.particles();
    for (int i = 0; i < s.size(); ++i) {
        s.p[i] += Vec3(inPlane * u(rng), inPlane * u(rng), outOfPlane * u(rng));
        s.q[i] = rotateBy(s.q[i], tilt * Vec3(u(rng), u(rng), u(rng)));
    }
    w.touch();
}

/// A sheet folded into smooth bumps, frames following the surface.
void crumple(World& w, double amplitude, double wavelength) {
    ParticleSet& s = w.particles();
    const double k = 2 * 3.14159265358979 / wavelength;
    for (int i = 0; i < s.size(); ++i) {
        const double x = s.p[i].x(), y = s.p[i].y();
        s.p[i].z() = amplitude * std::sin(k * x) * std::sin(k * y);
        const Vec3 grad(amplitude * k * std::cos(k * x) * std::sin(k * y),
                        amplitude * k * std::sin(k * x) * std::cos(k * y), 0);
        s.q[i] = frameFromNormal(Vec3(-grad.x(), -grad.y(), 1));
    }
    w.touch();
}

/// Largest angle (degrees) between the normals of particles closer than 1.2 r0.
double maxNeighbourNormalAngle(const World& w) {
    const ParticleSet& s = w.particles();
    double worst = 0;
    for (int i = 0; i < s.size(); ++i)
        for (int j = i + 1; j < s.size(); ++j)
            if ((s.p[i] - s.p[j]).norm() < 1.2 * w.params().r0) {
                const double c = std::clamp(s.normal(i).dot(s.normal(j)), -1.0, 1.0);
                worst = std::max(worst, std::acos(c) * 180 / 3.14159265358979);
            }
    return worst;
}

void relax(World& w, int steps) {
    for (int s = 0; s < steps; ++s) QVERIFY(w.step().ok);
}

double radiusSpread(const World& w) {
    const auto& p = w.particles().p;
    Vec3 c = Vec3::Zero();
    for (const Vec3& x : p) c += x;
    c /= double(p.size());
    double mean = 0, sq = 0;
    for (const Vec3& x : p) mean += (x - c).norm();
    mean /= double(p.size());
    for (const Vec3& x : p) sq += std::pow((x - c).norm() - mean, 2);
    return std::sqrt(sq / double(p.size())) / mean;
}

}  // namespace

class TestRelax : public QObject {
    Q_OBJECT
private slots:
    void perturbedSheetRelaxesToPlane();
    void sphereKeepsItsShape();
    void orientationGivesBendingStiffness();
};

void TestRelax::perturbedSheetRelaxesToPlane() {
    World w = scenes::hexSheet(400);
    QCOMPARE(w.particles().size(), 400);
    perturb(w, 42, 0.1, 0.2, 0.2);
    const double before = planeRms(w.particles().p);
    relax(w, 5000);
    const double r0 = w.params().r0;
    const double rms = planeRms(w.particles().p), spacing = meanNearest(w.particles().p);
    qInfo("plane RMS %.2e r0 (was %.2e), mean nearest spacing %.4f r0", rms / r0, before / r0, spacing / r0);
    QVERIFY(before > 0.05 * r0);
    QVERIFY(rms < 0.01 * r0);
    QVERIFY(std::abs(spacing - r0) < 0.02 * r0);
}

void TestRelax::sphereKeepsItsShape() {
    World w = scenes::sphere(500);
    perturb(w, 9, 0.02, 0.02, 0.05);
    const double before = radiusSpread(w);
    const int made = w.particles().size();
    relax(w, 3000);
    const double spread = radiusSpread(w);
    qInfo("radius standard deviation %.2e of the mean (perturbed start %.2e)", spread, before);
    // about 3.4% is what the model reaches at 500 particles: the hexagonal
    // crystal facets at its 12 five-fold defects. Stronger co-normality
    // rounds it (2% at alpha_N = 3) but splits small closed shells; see
    // scenes::sphereParams
    QVERIFY2(spread < 0.04, qPrintable(QString("radius spread %1").arg(spread)));
    QCOMPARE(w.particles().size(), made);   // relaxing makes and removes none
}

// Spacing forces alone give no resistance to bending: a crumpled sheet stays
// crumpled. With co-planarity and co-normality the same start returns to a plane.
void TestRelax::orientationGivesBendingStiffness() {
    World spacingOnly = scenes::hexSheet(400), oriented = scenes::hexSheet(400);
    crumple(spacingOnly, 1.5, 9);
    crumple(oriented, 1.5, 9);
    Params p = spacingOnly.params();
    p.alphaP = p.alphaN = p.alphaC = 0;
    spacingOnly.setParams(p);
    const double start = planeRms(oriented.particles().p);
    relax(spacingOnly, 10000);
    relax(oriented, 10000);
    const double rmsSpacing = planeRms(spacingOnly.particles().p), rmsOriented = planeRms(oriented.particles().p);
    const double bendOriented = maxNeighbourNormalAngle(oriented), bendSpacing = maxNeighbourNormalAngle(spacingOnly);
    qInfo("crumpled RMS %.3f r0 -> spacing only %.3f r0 (normals up to %.0f deg apart), with orientation "
          "%.2e r0 (%.2f deg)", start, rmsSpacing, bendSpacing, rmsOriented, bendOriented);
    QVERIFY(rmsSpacing > 0.5 * start);
    // the crumples are gone; what is left is one gentle bow whose stiffness
    // is so low that it relaxes with a time constant of ~15,000 steps
    QVERIFY(rmsOriented < 0.05 * start);
    QVERIFY(bendOriented < 2);
}

QTEST_GUILESS_MAIN(TestRelax)
#include "test_relax.moc"
