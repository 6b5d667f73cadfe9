// SPDX-License-Identifier: GPL-3.0-or-later
// Curvature-adaptive spacing: the scaled pair is the kernel at the scaled
// spacing, mixed factors still give forces that are the energy's gradient,
// the curvature estimate is exact on a sphere, and on the rounded disc the
// adaptive surface needs fewer particles than uniform spacing for the same
// geometric error, closed and without holes.
#include "model/adaptive_spacing.h"
#include "model/io/scene_file.h"
#include "model/scenes/generators.h"

#include <QtTest>
#include <cmath>

using namespace surfel::model;

namespace {

/// A perturbed 100-particle sheet with frames turned a little, every
/// particle with factor `s` (or, s < 0, factors spread over [0.6, 1.6]).
World scaledSheet(double s, Params p = {}) {
    p.adaptiveSpacing = true;
    p.threads = 1;
    World w = scenes::perturbedSheet(100, p);
    scenes::perturb(w, 0.05, 3);
    ParticleSet& ps = w.particles();
    for (int i = 0; i < ps.size(); ++i) ps.scale[i] = s > 0 ? s : 0.6 + (i * 37 % 100) / 100.0;
    if (s > 0)
        for (Vec3& x : ps.p) x *= s;   // the same sheet at the scaled spacing
    w.touch();
    return w;
}

}  // namespace

class TestAdaptiveSpacing : public QObject {
    Q_OBJECT
private slots:
    // A pair at factor s is the kernel at r0 s with the same weights: the
    // kernel takes alpha_P (n . r)^2 and alpha_C ((n_i + n_j) . r)^2 of r / r0,
    // so bending resists alike at every spacing, and at every scale.
    void aScaledPairIsTheKernelAtTheScaledSpacing_data() {
        QTest::addColumn<double>("s");
        QTest::newRow("0.5") << 0.5;
        QTest::newRow("2") << 2.0;
    }
    void aScaledPairIsTheKernelAtTheScaledSpacing() {
        QFETCH(double, s);
        Params base;
        base.alphaC = 0.5;
        World scaled = scaledSheet(s, base);
        Params atS = base;
        atS.r0 = s;
        atS.threads = 1;
        World plain(atS);
        for (int i = 0; i < scaled.particles().size(); ++i) {
            ParticleInit init = scaled.particles().get(i);
            init.scale = 1;
            plain.particles().add(init);
        }
        plain.touch();
        ForceResult a, b;
        scaled.forces(a);
        plain.forces(b);
        QVERIFY(std::abs(a.energy - b.energy) <= 1e-12 * std::abs(b.energy));
        double scaleF = 0;
        for (int i = 0; i < 100; ++i) scaleF = std::max(scaleF, b.f[i].norm());
        for (int i = 0; i < 100; ++i) {
            QVERIFY2((a.f[i] - b.f[i]).norm() <= 1e-12 * scaleF, qPrintable(QString("force of particle %1").arg(i)));
            QVERIFY((a.t[i] - b.t[i]).norm() <= 1e-12 * scaleF);
        }
    }

    // With factors that differ from particle to particle the forces and
    // torques are still minus the gradient of the energy (finite differences),
    // and the neighbour list finds every pair the all-pairs reference does.
    void mixedFactorsGiveTheEnergysGradient() {
        World w = scaledSheet(-1);
        ForceResult r;
        w.forces(r);
        ForceResult brute;
        const ParticleSet& ps = w.particles();
        w.forceField().evaluateBruteForce({ps.p, ps.q, ps.flags, nullptr, &ps.scale}, brute);
        QVERIFY(std::abs(r.energy - brute.energy) < 1e-10 * std::abs(brute.energy));
        const double h = 1e-6;
        for (int i : {0, 17, 55, 99}) {
            for (int d = 0; d < 3; ++d) {
                World plus = w, minus = w;
                plus.particles().p[i][d] += h;
                minus.particles().p[i][d] -= h;
                plus.touch();
                minus.touch();
                const double fd = -(plus.potentialEnergy() - minus.potentialEnergy()) / (2 * h);
                QVERIFY2(std::abs(fd - r.f[i][d]) < 1e-5 * (1 + std::abs(fd)),
                         qPrintable(QString("particle %1 axis %2: %3 against %4").arg(i).arg(d).arg(r.f[i][d]).arg(fd)));
                // torque: E(exp(h e_d) q) against the analytic torque
                World turnP = w, turnM = w;
                const Eigen::AngleAxisd rp(h, Vec3::Unit(d)), rm(-h, Vec3::Unit(d));
                turnP.particles().q[i] = Quat(rp) * w.particles().q[i];
                turnM.particles().q[i] = Quat(rm) * w.particles().q[i];
                turnP.touch();
                turnM.touch();
                const double td = -(turnP.potentialEnergy() - turnM.potentialEnergy()) / (2 * h);
                QVERIFY2(std::abs(td - r.t[i][d]) < 1e-5 * (1 + std::abs(td)),
                         qPrintable(QString("torque %1 axis %2: %3 against %4").arg(i).arg(d).arg(r.t[i][d]).arg(td)));
            }
        }
    }

    void curvatureIsExactOnASphereAndZeroOnAPlane() {
        Params p = scenes::sphereParams();
        World ball = scenes::sphere(600, p);
        double R = 0;   // evened out, the sphere is exact whatever its radius
        for (const Vec3& x : ball.particles().p) R += x.norm() / ball.particles().size();
        const std::vector<double> kappa = estimateCurvature(ball);
        for (double k : kappa) QVERIFY2(std::abs(k * R - 1) < 1e-9, qPrintable(QString("kappa R = %1").arg(k * R)));
        World sheet = scenes::hexSheet(200);
        for (double k : estimateCurvature(sheet)) QVERIFY(k < 1e-12);
        // the target: kappa h^2 / 8 = tolerance, within the bounds
        p.spacingRule.tolerance = 0.01;
        p.spacingRule.minScale = 0.1;
        QCOMPARE(targetScale(1.0, p), std::sqrt(0.08));
        QCOMPARE(targetScale(0.0, p), p.spacingRule.maxScale);
        QCOMPARE(targetScale(1e6, p), p.spacingRule.minScale);
    }

    // The user's bounds hold, the rim (curvature 1) is fine and the flat faces
    // coarse, and for the same maximum error the adaptive disc has fewer
    // particles than a uniform one: bench_spacing charts the whole curve.
    void theRoundedDiscNeedsFewerParticlesAdaptive() {
        scenes::RoundedDisc shape;
        shape.radius = 4;
        shape.rim = 1;
        auto run = [&](double minScale, double maxScale, double tolerance, World* out) {
            Params p;
            p.integrator = IntegratorKind::VelocityVerlet;
            p.dt = 0.005;
            p.adaptiveSpacing = true;
            p.spacingRule.minScale = minScale;
            p.spacingRule.maxScale = maxScale;
            p.spacingRule.tolerance = tolerance;
            World w = scenes::roundedDisc(shape, minScale, p);
            for (int i = 0; i < 1000; ++i) {
                QVERIFY(w.step().ok);
                shape.constrain(w.particles());
            }
            *out = w;
        };
        World adaptive, uniform;
        if (qEnvironmentVariableIsSet("SURFEL_QUICK_TESTS")) {
            // sanitizer builds: 150 steps (15 updates with removal and growth), then
            // only that the world stayed sound; the comparison runs in Release
            Params p;
            p.integrator = IntegratorKind::VelocityVerlet;
            p.dt = 0.005;
            p.adaptiveSpacing = true;
            p.spacingRule.minScale = 0.25;
            p.spacingRule.maxScale = 0.8;
            World w = scenes::roundedDisc(shape, 0.25, p);
            const int before = w.particles().size();
            for (int i = 0; i < 150; ++i) {
                QVERIFY(w.step().ok);
                shape.constrain(w.particles());
            }
            QVERIFY(w.particles().size() < before);   // the flat faces coarsened
            for (int i = 0; i < w.particles().size(); ++i) {
                QVERIFY(w.particles().p[i].allFinite());
                QVERIFY(w.particles().scale[i] >= 0.25 && w.particles().scale[i] <= 0.8);
            }
            return;
        }
        run(0.25, 0.8, 0.01, &adaptive);
        run(0.25, 0.25, 0.01, &uniform);
        const Mesh ma = triangulate(adaptive), mu = triangulate(uniform);
        const TopologyReport ta = analyze(ma);
        QCOMPARE(ta.components, 1);
        QCOMPARE(ta.boundaryEdges, 0);
        QCOMPARE(ta.genus, 0);
        const auto da = shape.deviation(ma), du = shape.deviation(mu);
        const ParticleSet& s = adaptive.particles();
        double rimMax = 0, faceMin = 10;
        for (int i = 0; i < s.size(); ++i) {
            QVERIFY(s.scale[i] >= 0.25 && s.scale[i] <= 0.8);
            const double radial = std::hypot(s.p[i].x(), s.p[i].y());
            if (radial > 4.3) rimMax = std::max(rimMax, s.scale[i]);   // on the curved rim
            if (radial < 1.5) faceMin = std::min(faceMin, s.scale[i]);   // mid-face, flat
        }
        qInfo("adaptive: %d particles, max error %.4f, factors rim <= %.2f, face >= %.2f; uniform 0.25: %d, %.4f",
              s.size(), da.max, rimMax, faceMin, uniform.particles().size(), du.max);
        QVERIFY(rimMax < 0.35);    // sqrt(8 * 0.01 / 1) = 0.28 on the rim
        QVERIFY(faceMin > 0.75);   // graded up to the bound mid-face
        QVERIFY(s.size() < 0.6 * uniform.particles().size());
        QVERIFY(da.max < 1.25 * du.max);
    }

    void factorsRoundTripThroughSceneFiles() {
        World w = scaledSheet(-1);
        const World back = surfel::model::io::parseScene(surfel::model::io::serializeScene(w), "mem");
        QVERIFY(back.params().adaptiveSpacing);
        QCOMPARE(back.particles().scale, w.particles().scale);
        World plain = scenes::hexSheet(10);
        QVERIFY(!surfel::model::io::serializeScene(plain).contains("\"scale\""));   // plain scenes unchanged
    }
};

QTEST_GUILESS_MAIN(TestAdaptiveSpacing)
#include "test_adaptive_spacing.moc"
