// SPDX-License-Identifier: GPL-3.0-or-later
// Particles needed for a geometric error, uniform against curvature-adaptive
// spacing. The surface is the rounded disc (two flat faces, a rim of
// curvature 1), held as a hard constraint; each run starts from a sampling
// at its finest spacing, relaxes with creation and removal at the local
// spacing for a fixed number of steps, and is then triangulated. The error
// is the mesh's distance from the exact surface at vertices, edge midpoints
// and centroids. Uniform: one spacing everywhere (the adaptive machinery with
// equal bounds, so both go through the same code); adaptive: factors in
// [0.25, 0.8] r0 following the curvature at a chord tolerance.
//
// usage: bench_spacing [--quick] [--csv FILE] [--chart FILE.png]
#include "model/adaptive_spacing.h"
#include "model/scenes/generators.h"

#include "bench_common.h"

#include <QApplication>
#include <QChart>
#include <QLineSeries>
#include <QLogValueAxis>
#include <QScatterSeries>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <vector>

using namespace surfel::model;

namespace {

struct Run {
    bool adaptive;
    double parameter;   // spacing (uniform) or tolerance (adaptive)
    int particles = 0;
    double maxError = 0, rmsError = 0;
    int boundaryEdges = 0, genus = 0;
    double minScale = 0, maxScale = 0, seconds = 0;
};

constexpr double kMinScale = 0.25, kMaxScale = 0.8;

scenes::RoundedDisc referenceShape() {
    scenes::RoundedDisc shape;
    shape.radius = 4;
    shape.rim = 1;   // 2 r0 thick: the coarsest spacing's cutoff (2 r0) does not reach across
    return shape;
}

Run runOne(bool adaptive, double parameter, int steps) {
    const scenes::RoundedDisc shape = referenceShape();
    Params p;
    p.integrator = IntegratorKind::VelocityVerlet;
    p.dt = 0.02 * kMinScale;   // the stiffest pairs are the finest: the limit scales with the factor
    p.adaptiveSpacing = true;
    SpacingRule& rule = p.spacingRule;
    if (adaptive) {
        rule.minScale = kMinScale;
        rule.maxScale = kMaxScale;
        rule.tolerance = parameter;
    } else {
        rule.minScale = rule.maxScale = parameter;
    }
    World w = scenes::roundedDisc(shape, rule.minScale, p);
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < steps; ++i) {
        w.step();
        shape.constrain(w.particles());
    }
    Run r{adaptive, parameter};
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const Mesh mesh = triangulate(w);
    const TopologyReport t = analyze(mesh);
    const auto dev = shape.deviation(mesh);
    r.particles = w.particles().size();
    r.maxError = dev.max;
    r.rmsError = dev.rms;
    r.boundaryEdges = t.boundaryEdges;
    r.genus = t.genus;
    const auto& sc = w.particles().scale;
    r.minScale = *std::min_element(sc.begin(), sc.end());
    r.maxScale = *std::max_element(sc.begin(), sc.end());
    return r;
}

/// Particles uniform spacing needs for a maximum error, interpolated
/// log-log between the uniform runs that bracket it (-1: out of range).
double uniformParticlesFor(const std::vector<Run>& uniform, double error) {
    for (std::size_t k = 0; k + 1 < uniform.size(); ++k) {
        const Run &a = uniform[k], &b = uniform[k + 1];   // a finer than b
        if (error < a.maxError || error > b.maxError) continue;
        const double t = std::log(error / a.maxError) / std::log(b.maxError / a.maxError);
        return std::exp(std::log(double(a.particles)) + t * std::log(double(b.particles) / a.particles));
    }
    return -1;
}

void chart(const std::vector<Run>& runs, const QString& path) {
    auto* c = new QChart;
    c->setTitle("Rounded disc: maximum distance from the surface against particles");
    auto* uniform = new QLineSeries;
    uniform->setName("uniform spacing 0.2 to 0.8 r0");
    auto* adaptive = new QLineSeries;
    adaptive->setName("curvature-adaptive, 0.25 to 0.8 r0, tolerance 0.04 to 0.004");
    for (const Run& r : runs) (r.adaptive ? adaptive : uniform)->append(r.particles, r.maxError);
    auto* marks = new QScatterSeries;
    marks->setMarkerSize(7);
    marks->setName("runs");
    for (const Run& r : runs) marks->append(r.particles, r.maxError);
    auto* x = new QLogValueAxis;
    x->setTitleText("particles");
    x->setLabelFormat("%g");
    x->setRange(250, 8000);
    x->setMinorTickCount(8);
    auto* y = new QLogValueAxis;
    y->setTitleText("max distance (r0)");
    y->setLabelFormat("%g");
    y->setRange(0.01, 0.3);
    y->setMinorTickCount(8);
    c->addAxis(x, Qt::AlignBottom);
    c->addAxis(y, Qt::AlignLeft);
    for (auto* s : {static_cast<QXYSeries*>(uniform), static_cast<QXYSeries*>(adaptive), static_cast<QXYSeries*>(marks)}) {
        c->addSeries(s);
        s->attachAxis(x);
        s->attachAxis(y);
    }
    surfel::bench::saveChart(c, path, 900, 560);
}

}  // namespace

int main(int argc, char** argv) {
    surfel::bench::offscreenByDefault();
    QApplication app(argc, argv);
    const surfel::bench::BenchArgs args(app.arguments(), "bench_spacing.csv", "bench_spacing.png");
    const int steps = args.quick ? 400 : 1000;
    const std::vector<double> spacings = args.quick ? std::vector<double>{0.3, 0.5} :
                                                      std::vector<double>{0.2, 0.25, 0.3, 0.35, 0.4, 0.5, 0.6, 0.8};
    const std::vector<double> tolerances = args.quick ? std::vector<double>{0.01} :
                                                        std::vector<double>{0.04, 0.02, 0.01, 0.007, 0.004};
    std::vector<Run> runs, uniform;
    std::printf("%-9s %9s %9s %10s %10s %9s %6s %11s %8s\n", "spacing", "parameter", "particles", "max error",
                "rms error", "boundary", "genus", "factors", "seconds");
    auto report = [&](const Run& r) {
        std::printf("%-9s %9.3g %9d %10.4f %10.4f %9d %6d %5.2f-%5.2f %8.2f\n", r.adaptive ? "adaptive" : "uniform",
                    r.parameter, r.particles, r.maxError, r.rmsError, r.boundaryEdges, r.genus, r.minScale, r.maxScale,
                    r.seconds);
        std::fflush(stdout);
        runs.push_back(r);
    };
    for (double h : spacings) {
        report(runOne(false, h, steps));
        uniform.push_back(runs.back());
    }
    for (double tol : tolerances) report(runOne(true, tol, steps));

    std::printf("\nparticles for the same maximum error (uniform interpolated log-log between its runs)\n");
    std::printf("%9s %10s %9s %9s %7s\n", "tolerance", "max error", "adaptive", "uniform", "ratio");
    for (const Run& r : runs) {
        if (!r.adaptive) continue;
        const double u = uniformParticlesFor(uniform, r.maxError);
        if (u < 0)
            std::printf("%9.3g %10.4f %9d %9s %7s\n", r.parameter, r.maxError, r.particles, "-", "-");
        else
            std::printf("%9.3g %10.4f %9d %9.0f %7.2f\n", r.parameter, r.maxError, r.particles, u, r.particles / u);
    }

    std::ofstream csv(args.csv.toStdString());
    csv << "spacing,parameter,particles,max_error,rms_error,boundary_edges,genus,min_scale,max_scale,seconds\n";
    for (const Run& r : runs)
        csv << (r.adaptive ? "adaptive" : "uniform") << ',' << r.parameter << ',' << r.particles << ',' << r.maxError
            << ',' << r.rmsError << ',' << r.boundaryEdges << ',' << r.genus << ',' << r.minScale << ',' << r.maxScale
            << ',' << r.seconds << '\n';
    chart(runs, args.chart);
    std::printf("\nwrote %s and %s\n", qPrintable(args.csv), qPrintable(args.chart));
    return 0;
}
