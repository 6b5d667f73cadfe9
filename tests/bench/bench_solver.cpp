// SPDX-License-Identifier: GPL-3.0-or-later
// Solver throughput: steps/s and particle-steps/s for hexagonal sheets of
// 1k, 10k and 100k particles with the full model (all four potentials,
// anisotropic psi), 1 vs 2 threads, neighbour list vs O(N^2) brute force.
// Variants of one size run interleaved, three rounds, median reported, so
// machine noise hits all of them alike.
//
// usage: bench_solver [--quick] [--csv FILE] [--chart FILE.png]
#include "model/scenes/generators.h"

#include "bench_common.h"

#include <QApplication>
#include <QChart>
#include <QChartView>
#include <QLegend>
#include <QLineSeries>
#include <QLogValueAxis>
#include <QValueAxis>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>

using namespace surfel::model;

namespace {

struct Variant {
    const char* name;
    int threads;
    bool brute;
};

struct Result {
    int particles;
    Variant variant;
    int steps;
    double seconds;   // median over rounds
    std::size_t pairs;
};

Params fullModel(int threads) {
    Params p;
    p.alphaP = p.alphaN = 1;
    p.alphaC = 0.5;
    p.threads = threads;
    return p;
}

/// Seconds for `steps` steps of a warmed-up world.
double timeSteps(World& w, int steps) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int s = 0; s < steps; ++s) w.step();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void writeChart(const std::vector<Result>& results, const QString& path) {
    auto* chart = new QChart;
    chart->setTitle("Surfel solver: particle-steps per second (full model, sheets)");
    std::map<std::string, QLineSeries*> series;
    double lo = 1e300, hi = 0;
    for (const Result& r : results) {
        lo = std::min(lo, r.particles * r.steps / r.seconds);
        hi = std::max(hi, r.particles * r.steps / r.seconds);
        auto*& s = series[r.variant.name];
        if (!s) {
            s = new QLineSeries;
            s->setName(r.variant.name);
            s->setPointsVisible(true);
        }
        s->append(r.particles, r.particles * r.steps / r.seconds);
    }
    auto* x = new QLogValueAxis;
    x->setTitleText("particles");
    x->setLabelFormat("%g");
    auto* y = new QLogValueAxis;
    y->setTitleText("particle-steps / s");
    y->setLabelFormat("%.0e");
    x->setBase(10);
    y->setBase(10);
    x->setRange(500, 200000);
    y->setRange(lo / 2, hi * 2);
    chart->addAxis(x, Qt::AlignBottom);
    chart->addAxis(y, Qt::AlignLeft);
    for (auto& [name, s] : series) {
        chart->addSeries(s);
        s->attachAxis(x);
        s->attachAxis(y);
    }
    surfel::bench::saveChart(chart, path, 900, 560);
}

}  // namespace

int main(int argc, char** argv) {
    qputenv("QT_QPA_PLATFORM", qgetenv("QT_QPA_PLATFORM").isEmpty() ? "offscreen" : qgetenv("QT_QPA_PLATFORM"));
    QApplication app(argc, argv);
    const QStringList args = app.arguments();
    const surfel::bench::BenchArgs flags(args, "bench_solver.csv", "bench_solver.png");
    const bool quick = flags.quick;
    const QString csvPath = flags.csv, chartPath = flags.chart;

    const Variant variants[] = {{"neighbour list, 1 thread", 1, false},
                                {"neighbour list, 2 threads", 2, false},
                                {"brute force, 1 thread", 1, true}};
    std::vector<Result> results;
    for (int n : {1000, 10000, 100000}) {
        // a target of ~0.6 s per measurement
        const int steps = quick ? std::max(3, 200000 / n) : std::max(10, 2000000 / n);
        std::vector<World> worlds;
        std::vector<Variant> active;
        for (const Variant& v : variants) {
            if (v.brute && n > 10000) continue;   // would not finish
            World w = scenes::hexSheet(n, fullModel(v.threads));
            scenes::perturb(w, 0.05);
            worlds.push_back(std::move(w));
            worlds.back().forceField().setBruteForce(v.brute);
            for (int s = 0; s < 20; ++s) worlds.back().step();   // warm up: first lists, caches
            active.push_back(v);
        }
        std::vector<std::vector<double>> times(active.size());
        for (int round = 0; round < 3; ++round)
            for (std::size_t k = 0; k < active.size(); ++k) {
                const int s = active[k].brute ? std::max(2, steps / (n / 100)) : steps;
                times[k].push_back(timeSteps(worlds[k], s) / s);
            }
        for (std::size_t k = 0; k < active.size(); ++k) {
            std::sort(times[k].begin(), times[k].end());
            const int s = active[k].brute ? std::max(2, steps / (n / 100)) : steps;
            results.push_back({worlds[k].particles().size(), active[k], s, times[k][1] * s,
                               worlds[k].forceField().list().pairCount()});
        }
    }

    std::ofstream csv(csvPath.toStdString());
    csv << "particles,variant,threads,brute_force,steps,seconds,steps_per_s,particle_steps_per_s,ns_per_particle_step\n";
    std::printf("%9s  %-27s %10s %16s %14s\n", "particles", "variant", "steps/s", "particle-steps/s", "ns/particle");
    std::map<int, double> perParticle1k, perParticle100k;   // by thread count
    for (const Result& r : results) {
        const double sps = r.steps / r.seconds, pps = sps * r.particles, ns = 1e9 / pps;
        std::printf("%9d  %-27s %10.1f %16.3e %14.1f\n", r.particles, r.variant.name, sps, pps, ns);
        csv << r.particles << ",\"" << r.variant.name << "\"," << r.variant.threads << ","
            << (r.variant.brute ? 1 : 0) << "," << r.steps << "," << r.seconds << "," << sps << ","
            << pps << "," << ns << "\n";
        if (!r.variant.brute) {
            if (r.particles < 5000) perParticle1k[r.variant.threads] = ns;
            if (r.particles > 50000) perParticle100k[r.variant.threads] = ns;
        }
    }
    for (auto [threads, ns1k] : perParticle1k)
        if (perParticle100k.count(threads))
            std::printf("cost per particle, 100k vs 1k (%d thread%s): %.2fx\n", threads, threads > 1 ? "s" : "",
                        perParticle100k[threads] / ns1k);
    writeChart(results, chartPath);
    std::printf("wrote %s and %s\n", qPrintable(csvPath), qPrintable(chartPath));
    return 0;
}
