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

/// Ratio of the smallest to the largest principal spread of the particles
/// about their centre: 1 for a round shell, less for a flattened one.
double roundness(const World& w) {
    const auto& p = w.particles().p;
    Vec3 c = Vec3::Zero();
    for (const Vec3& x : p) c += x;
    c /= double(p.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const Vec3& x : p) cov += (x - c) * (x - c).transpose();
    const Vec3 e = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvalues();
    return std::sqrt(e[0] / e[2]);
}

/// RMS distance (r0) of the particles from the best-fitting quadric height
/// z = a + b x + c y + d x^2 + e x y + f y^2: what a smooth bow leaves over,
/// the crumples.
double quadricRms(const World& w) {
    const auto& p = w.particles().p;
    Eigen::MatrixXd a(p.size(), 6);
    Eigen::VectorXd z(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
        const double x = p[i].x(), y = p[i].y();
        a.row(Eigen::Index(i)) << 1, x, y, x * x, x * y, y * y;
        z[Eigen::Index(i)] = p[i].z();
    }
    const Eigen::VectorXd coef = a.colPivHouseholderQr().solve(z);
    return (a * coef - z).norm() / std::sqrt(double(p.size())) / w.params().r0;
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
    // the relaxed lattice sits a little inside r0 (the attraction of the
    // farther neighbours); measured 0.0082 r0 inside: twice that
    QVERIFY(std::abs(spacing - r0) < 0.016 * r0);
}

void TestRelax::sphereKeepsItsShape() {
    // The relaxed 500-particle sphere is not perfectly round: the hexagonal
    // crystal facets at its 12 five-fold defects (a radius spread of 3.2%
    // from a start at 0.2%; stronger co-normality rounds it, to 2% at
    // alpha_N = 3, but splits small closed shells; see scenes::sphereParams).
    // So the perturbed start must reach the shape the unperturbed one
    // reaches, stay there, and stay round in the large.
    World w = scenes::sphere(500), plain = scenes::sphere(500);
    perturb(w, 9, 0.02, 0.02, 0.05);
    const double before = radiusSpread(w), roundBefore = roundness(plain);
    const int made = w.particles().size();
    relax(w, 2000);
    const double spreadAt2000 = radiusSpread(w);
    relax(w, 1000);
    relax(plain, 3000);
    const double spread = radiusSpread(w), plainSpread = radiusSpread(plain), round = roundness(w);
    qInfo("radius standard deviation %.4e of the mean (perturbed start %.2e; %.4e at step 2000; unperturbed start "
          "%.4e); principal spreads' ratio %.4f (start %.4f)", spread, before, spreadAt2000, plainSpread, round, roundBefore);
    QCOMPARE(w.particles().size(), made);   // relaxing makes and removes none
    // the facets: measured 3.21e-2 (3.70e-2 before the generator filled the
    // sphere's 6 vacancies), well below twice that
    QVERIFY2(spread < 0.045, qPrintable(QString("radius spread %1").arg(spread)));
    // the same shape as from the unperturbed start, and settled: measured
    // equal to 1e-6 of each other and of step 2000's; bounded at 1e-4
    QVERIFY2(std::abs(spread - plainSpread) < 1e-4 * plainSpread, qPrintable(QString("unperturbed %1").arg(plainSpread)));
    QVERIFY2(std::abs(spread - spreadAt2000) < 1e-4 * spread, qPrintable(QString("at step 2000 %1").arg(spreadAt2000)));
    // not squashed: the ratio of the smallest to the largest principal
    // spread fell from 0.995 to 0.947 (measured; 0.942 before the vacancies
    // were filled): no more than twice that
    QVERIFY2(round > 0.89, qPrintable(QString("roundness %1").arg(round)));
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
    // the oriented sheet sampled every 1,000 steps: its height from the
    // best plane must fall at every sample
    std::vector<double> rms{start};
    for (int k = 1; k <= 10; ++k) {
        relax(oriented, 1000);
        rms.push_back(planeRms(oriented.particles().p));
    }
    const double rmsSpacing = planeRms(spacingOnly.particles().p), rmsOriented = rms.back();
    const double crumplesSpacing = quadricRms(spacingOnly), crumplesOriented = quadricRms(oriented);
    const double bendOriented = maxNeighbourNormalAngle(oriented), bendSpacing = maxNeighbourNormalAngle(spacingOnly);
    // the bow's decay time from the last 5,000 steps
    const double tau = 5000 / std::log(rms[5] / rms[10]);
    qInfo("crumpled RMS %.3f r0 -> spacing only %.3f r0 (%.3f from a quadric; normals up to %.0f deg apart), with "
          "orientation %.2e r0 (%.2e from a quadric; %.3f deg), decaying with a time constant of %.0f steps",
          start, rmsSpacing, crumplesSpacing, bendSpacing, rmsOriented, crumplesOriented, bendOriented, tau);
    // spacing only: still crumpled (measured 0.955 r0 off a quadric, normals
    // 92 degrees apart: at least half of each)
    QVERIFY(crumplesSpacing > 0.48);
    QVERIFY(bendSpacing > 46);
    // oriented: the crumples are gone (1.9e-3 r0 off a quadric, normals
    // 0.080 degrees apart, measured: twice that); what is left is one gentle
    // bow (3.5e-2 r0: twice that) whose stiffness is so low that it relaxes
    // with a time constant of ~15,000 steps (measured 15,250: within 25%;
    // 30% less co-normality made it 19,500)
    QVERIFY2(crumplesOriented < 4e-3, qPrintable(QString("%1 off a quadric").arg(crumplesOriented)));
    QVERIFY2(bendOriented < 0.16, qPrintable(QString("normals %1 deg apart").arg(bendOriented)));
    QVERIFY(rmsOriented < 0.07);
    for (std::size_t k = 1; k < rms.size(); ++k)
        QVERIFY2(rms[k] < rms[k - 1], qPrintable(QString("plane RMS rose at step %1").arg(1000 * k)));
    QVERIFY2(tau > 11250 && tau < 18750, qPrintable(QString("time constant %1 steps").arg(tau)));
}

QTEST_GUILESS_MAIN(TestRelax)
#include "test_relax.moc"
