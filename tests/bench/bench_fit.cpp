// SPDX-License-Identifier: GPL-3.0-or-later
// Fitting benchmark: time, peak memory and accuracy against point count
// (1k, 10k, 50k samples of a torus), and accuracy against time as the
// particle spacing varies at 10k points. Then real models (fit_models.h):
// Surfel's fit beside CGAL's Poisson and advancing front reconstruction on
// the same points. Writes CSVs and charts of accuracy against time.
//
// usage: bench_fit [--quick] [--csv FILE] [--chart FILE.png] [--no-torus] [--no-models]
//                  [--points N,...] [--noise PERCENT,...] [--no-peers] [--no-paper] [--load]
//                  [--relax STEPS]
//   --quick: 1k and 10k torus points, three spacings; models at 2,000 points,
//            clean and with 1% noise
//   --points, --noise: the models' sample sizes and noise levels (of the
//            diagonal, in percent) instead; --no-peers: Surfel alone;
//   --no-paper: without the paper's method (fit --paper) beside Surfel's;
//   --load: Surfel's fit also on one thread, and both beside a process
//           pinned to one core, with the ratios of their times
//   --relax: each of Surfel's fits then runs STEPS free steps, as in the
//           editor, and whether it kept its topology and particle sets is reported
//   the models' CSV and chart are FILE and FILE.png with "-models" before the extension

#include "model/fit.h"
#include "../model/samplers.h"

#include "bench_common.h"
#include "fit_models.h"

#include <QApplication>
#include <QChart>
#include <QChartView>
#include <QLineSeries>
#include <QLogValueAxis>
#include <QScatterSeries>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sys/resource.h>

using namespace surfel::model;
using namespace surfel::testing;

namespace {

struct Run {
    int points = 0;
    double spacingFactor = 1;   ///< times the spacing estimated from the points
    double r0 = 0, seconds = 0, peakMiB = 0;
    double meanToTruth = 0, maxToTruth = 0;   ///< mesh vertices to the true torus, over the diagonal
    double meanPoints = 0;                    ///< input points to the mesh, over the diagonal
    int particles = 0, genus = 0, loops = 0, flipped = 0;
};

double peakMiB() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_maxrss) / 1024;
}

Run fitOnce(const Shape& shape, const std::vector<Vec3>& pts, double factor) {
    Run r;
    r.points = int(pts.size());
    r.spacingFactor = factor;
    FitOptions fo;
    fo.spacing = factor == 1 ? 0 : factor * estimateSpacing(pts);
    const auto t0 = std::chrono::steady_clock::now();
    const FitResult f = fit(pts, fo);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.peakMiB = peakMiB();
    r.r0 = f.stats.r0;
    r.particles = f.stats.particles;
    r.genus = f.topology.genus;
    r.loops = f.topology.boundaryLoops;
    r.flipped = f.topology.flippedFaces;
    double sum = 0;
    for (const Vec3& v : f.mesh.vertices) {
        const double d = shape.distance(v) / shape.diagonal();
        sum += d;
        r.maxToTruth = std::max(r.maxToTruth, d);
    }
    r.meanToTruth = sum / std::max<std::size_t>(1, f.mesh.vertices.size());
    r.meanPoints = distanceToMesh(pts, f.mesh).mean / shape.diagonal();
    std::printf("%6d points, spacing x%.2f: %6d particles, %7.2f s, peak %6.0f MiB, genus %d, %d loops, "
                "to truth mean %.4f%% max %.4f%%, points to mesh %.4f%%\n",
                r.points, factor, r.particles, r.seconds, r.peakMiB, r.genus, r.loops, 100 * r.meanToTruth,
                100 * r.maxToTruth, 100 * r.meanPoints);
    std::fflush(stdout);
    return r;
}

void writeChart(const std::vector<Run>& sweep, const QString& path) {
    auto* chart = new QChart;
    chart->setTitle("Surfel fit, torus of 10,000 points: accuracy against time as the spacing varies");
    auto* line = new QLineSeries;
    line->setName("mean distance from the points to the fitted mesh");
    line->setPointsVisible(true);
    double lo = 1e300, hi = 0, tlo = 1e300, thi = 0;
    for (const Run& r : sweep) {
        line->append(r.seconds, 100 * r.meanPoints);
        lo = std::min(lo, 100 * r.meanPoints);
        hi = std::max(hi, 100 * r.meanPoints);
        tlo = std::min(tlo, r.seconds);
        thi = std::max(thi, r.seconds);
    }
    auto* x = new QLogValueAxis;
    x->setTitleText("fit time (s), 2 cores");
    x->setLabelFormat("%g");
    x->setRange(tlo / 1.5, thi * 1.5);
    auto* y = new QLogValueAxis;
    y->setTitleText("mean distance, points to mesh (% of the diagonal)");
    y->setLabelFormat("%.3g");
    y->setRange(lo / 2, hi * 2);
    chart->addAxis(x, Qt::AlignBottom);
    chart->addAxis(y, Qt::AlignLeft);
    chart->addSeries(line);
    line->attachAxis(x);
    line->attachAxis(y);
    // one legend entry a point: its spacing factor and particle count
    for (const Run& r : sweep) {
        auto* dot = new QScatterSeries;
        dot->setName(QString("spacing x%1: %2 particles").arg(r.spacingFactor).arg(r.particles));
        dot->append(r.seconds, 100 * r.meanPoints);
        dot->setMarkerSize(9);
        chart->addSeries(dot);
        dot->attachAxis(x);
        dot->attachAxis(y);
    }
    surfel::bench::saveChart(chart, path, 900, 600);
}

}  // namespace

int main(int argc, char** argv) {
    surfel::bench::offscreenByDefault();
    QApplication app(argc, argv);
    const QStringList args = app.arguments();
    const surfel::bench::BenchArgs flags(args, "bench_fit.csv", "bench_fit.png");
    const bool quick = flags.quick;
    const QString csvPath = flags.csv, chartPath = flags.chart;
    const Shape torus = torusShape();
    const auto withModels = [](const QString& path) {
        const int dot = path.lastIndexOf('.');
        return dot < 0 ? path + "-models" : path.left(dot) + "-models" + path.mid(dot);
    };
    if (!args.contains("--no-models")) {
        surfel::bench::ModelBenchOptions mo;
        mo.quick = quick;
        const auto list = [&](const QString& flag) {
            const int i = args.indexOf(flag);
            return i >= 0 && i + 1 < args.size() ? args[i + 1].split(',') : QStringList();
        };
        for (const QString& n : list("--points")) mo.sizes.push_back(n.toInt());
        for (const QString& x : list("--noise")) mo.noises.push_back(x.toDouble() / 100);
        mo.peers = !args.contains("--no-peers");
        mo.paper = !args.contains("--no-paper");
        mo.load = args.contains("--load");
        if (const QStringList r = list("--relax"); !r.isEmpty()) mo.relaxSteps = std::max(0, r.front().toInt());
        mo.csv = withModels(csvPath);
        mo.chart = withModels(chartPath);
        surfel::bench::runModelBenchmark(mo);
    }
    if (args.contains("--no-torus")) return 0;

    std::vector<Run> byCount, sweep;
    // ascending sizes: the process's peak memory after each is that fit's peak
    for (int n : quick ? std::vector<int>{1000, 10000} : std::vector<int>{1000, 10000, 50000})
        byCount.push_back(fitOnce(torus, sample(torus, {n, true, 0.0, 11}), 1));
    const std::vector<Vec3> pts = sample(torus, {10000, true, 0.0, 12});
    for (double f : quick ? std::vector<double>{1, 1.5, 2.5} : std::vector<double>{0.8, 1, 1.25, 1.5, 2, 2.5, 3})
        sweep.push_back(fitOnce(torus, pts, f));

    std::ofstream csv(csvPath.toStdString());
    csv << "experiment,points,spacing_factor,r0,particles,seconds,peak_mib,mean_to_truth,max_to_truth,"
           "mean_points_to_mesh,genus,boundary_loops,flipped_faces\n";
    const auto row = [&](const char* what, const Run& r) {
        csv << what << "," << r.points << "," << r.spacingFactor << "," << r.r0 << "," << r.particles << ","
            << r.seconds << "," << r.peakMiB << "," << r.meanToTruth << "," << r.maxToTruth << "," << r.meanPoints
            << "," << r.genus << "," << r.loops << "," << r.flipped << "\n";
    };
    for (const Run& r : byCount) row("count", r);
    for (const Run& r : sweep) row("spacing", r);
    writeChart(sweep, chartPath);
    std::printf("wrote %s and %s\n", qPrintable(csvPath), qPrintable(chartPath));
    return 0;
}
