// SPDX-License-Identifier: GPL-3.0-or-later
// Solver throughput: steps/s and particle-steps/s for hexagonal sheets of
// 1k, 10k and 100k particles with the full model (all four potentials,
// anisotropic psi): 1 thread, 2 threads, the default (the thread governor's
// choice), neighbour list vs O(N^2) brute force, and the chunked pair
// kernel (pair_batch.h, the default) vs every pair through the scalar
// evaluatePair (the kernel before it; the same forces). Variants of one size
// run interleaved, three rounds, median reported, so machine noise hits all
// of them alike. Then the cost of each term, in ns per pair.
//
// --load repeats the thread variants beside a busy process pinned to one
// core (a desktop's other program), in the same run.
//
// usage: bench_solver [--quick] [--load] [--csv FILE] [--chart FILE.png]
#include "model/scenes/generators.h"

#include "bench_common.h"

#include <QApplication>
#include <QChart>
#include <QChartView>
#include <QLegend>
#include <QLineSeries>
#include <QLogValueAxis>
#include <QRegularExpression>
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
    bool scalar = false;   ///< every pair through evaluatePair, not the chunked kernel
};

struct Result {
    int particles;
    Variant variant;
    bool loaded;
    int steps;
    double seconds;   // median over rounds
    std::size_t pairs;
};

Params fullModel(int threads) {
    Params p;
    p.alphaP = p.alphaN = 1;
    p.alphaC = 0.5;
    p.threads = threads;   // 0: the governor chooses
    return p;
}

/// Seconds for `steps` steps of a warmed-up world.
double timeSteps(World& w, int steps) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int s = 0; s < steps; ++s) w.step();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Steps for at least `seconds` (the governor's first probes end within one).
void warmUp(World& w, double seconds) {
    const auto t0 = std::chrono::steady_clock::now();
    do w.step();
    while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds);
}

/// Every variant at `n` particles, interleaved, three rounds; the medians.
std::vector<Result> measure(int n, const std::vector<Variant>& variants, bool quick, bool loaded) {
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
        worlds.back().forceField().setChunked(!v.scalar);
        for (int s = 0; s < 20; ++s) worlds.back().step();   // first lists, caches
        if (v.threads == 0) warmUp(worlds.back(), 1.0);
        active.push_back(v);
    }
    const auto stepsOf = [&](const Variant& v) { return v.brute ? std::max(2, steps / (n / 100)) : steps; };
    std::vector<std::vector<double>> times(active.size());
    for (int round = 0; round < 3; ++round)
        for (std::size_t k = 0; k < active.size(); ++k)
            times[k].push_back(timeSteps(worlds[k], stepsOf(active[k])) / stepsOf(active[k]));
    std::vector<Result> out;
    for (std::size_t k = 0; k < active.size(); ++k) {
        std::sort(times[k].begin(), times[k].end());
        const int s = stepsOf(active[k]);
        out.push_back({int(worlds[k].particles().size()), active[k], loaded, s, times[k][1] * s,
                       worlds[k].forceField().list().pairCount()});
    }
    return out;
}

/// One term switched on at a time, one thread, 10,000 particles: ns per pair
/// a step. The orientation terms share one block of the kernel (psi and the
/// three normal products), so each alone costs about what all three cost.
void termTable(bool quick, const std::string& csvPath) {
    struct Term {
        const char* name;
        double aP, aN, aC;
        bool anisotropic;
        bool scalar = false;
    };
    const Term terms[] = {{"spacing only", 0, 0, 0, true},       {"+ co-planarity", 1, 0, 0, true},
                          {"+ co-normality", 0, 1, 0, true},     {"+ co-circularity", 0, 0, 0.5, true},
                          {"all, isotropic psi", 1, 1, 0.5, false}, {"all, anisotropic psi", 1, 1, 0.5, true},
                          {"spacing only, scalar kernel", 0, 0, 0, true, true},
                          {"all, scalar kernel", 1, 1, 0.5, true, true}};
    const int n = 10000, steps = quick ? 20 : 200;
    std::vector<World> worlds;
    for (const Term& t : terms) {
        Params p = fullModel(1);
        p.alphaP = t.aP, p.alphaN = t.aN, p.alphaC = t.aC, p.anisotropic = t.anisotropic;
        World w = scenes::hexSheet(n, p);
        scenes::perturb(w, 0.05);
        w.forceField().setChunked(!t.scalar);
        for (int s = 0; s < 20; ++s) w.step();
        worlds.push_back(std::move(w));
    }
    std::vector<std::vector<double>> times(worlds.size());
    for (int round = 0; round < 3; ++round)
        for (std::size_t k = 0; k < worlds.size(); ++k) times[k].push_back(timeSteps(worlds[k], steps) / steps);
    std::printf("\nns per pair and step by term (%d particles, 1 thread; a step's whole cost over its pairs)\n", n);
    std::ofstream csv(csvPath);
    csv << "term,pairs,ns_per_pair\n";
    for (std::size_t k = 0; k < worlds.size(); ++k) {
        std::sort(times[k].begin(), times[k].end());
        const std::size_t pairs = worlds[k].forceField().list().pairCount();
        const double ns = times[k][1] * 1e9 / double(pairs);
        std::printf("  %-28s %8zu pairs %8.1f ns\n", terms[k].name, pairs, ns);
        csv << "\"" << terms[k].name << "\"," << pairs << "," << ns << "\n";
    }
}

void writeChart(const std::vector<Result>& results, const QString& path) {
    auto* chart = new QChart;
    chart->setTitle("Surfel solver: steps per second (full model, sheets; loaded: beside a busy core)");
    std::map<std::string, QLineSeries*> series;
    double lo = 1e300, hi = 0;
    for (const Result& r : results) {
        const double sps = r.steps / r.seconds;
        lo = std::min(lo, sps);
        hi = std::max(hi, sps);
        // short names: the legend cuts long ones
        std::string name = r.variant.name;
        if (name.rfind("neighbour list, ", 0) == 0) name = name.substr(16);
        if (name.rfind("scalar kernel, ", 0) == 0) name = "scalar, " + name.substr(15);
        if (r.variant.brute) name = "brute force";
        if (r.loaded) name += ", loaded";
        auto*& s = series[name];
        if (!s) {
            s = new QLineSeries;
            s->setName(QString::fromStdString(name));
            s->setPointsVisible(true);
            // one colour per variant; beside the busy process dashed
            const QColor colour = r.variant.brute    ? QColor(120, 120, 120)
                                  : r.variant.scalar ? QColor(r.variant.threads == 1 ? 148 : 255, 103, 189)
                                  : r.variant.threads == 1 ? QColor(31, 119, 180)
                                  : r.variant.threads == 2 ? QColor(214, 39, 40)
                                                           : QColor(44, 160, 44);
            QPen pen(colour, 2);
            if (r.loaded) pen.setStyle(Qt::DashLine);
            if (r.variant.scalar) pen.setStyle(Qt::DotLine);
            s->setPen(pen);
        }
        s->append(r.particles, sps);
    }
    auto* x = new QLogValueAxis;
    x->setTitleText("particles");
    x->setLabelFormat("%g");
    auto* y = new QLogValueAxis;
    y->setTitleText("steps / s");
    y->setLabelFormat("%g");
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
    surfel::bench::saveChart(chart, path, 1200, 600);
}

}  // namespace

int main(int argc, char** argv) {
    surfel::bench::offscreenByDefault();
    QApplication app(argc, argv);
    const QStringList args = app.arguments();
    const surfel::bench::BenchArgs flags(args, "bench_solver.csv", "bench_solver.png");
    const bool quick = flags.quick;
    const QString csvPath = flags.csv, chartPath = flags.chart;

    const bool load = args.contains("--load");
    const std::vector<Variant> quiet = {{"neighbour list, 1 thread", 1, false},
                                        {"neighbour list, 2 threads", 2, false},
                                        {"neighbour list, default", 0, false},
                                        {"brute force, 1 thread", 1, true},
                                        {"scalar kernel, 1 thread", 1, false, true},
                                        {"scalar kernel, 2 threads", 2, false, true}};
    const std::vector<Variant> threaded(quiet.begin(), quiet.begin() + 3);
    std::vector<Result> results;
    for (int n : {1000, 10000, 100000}) {
        for (const Result& r : measure(n, quiet, quick, false)) results.push_back(r);
        if (!load) continue;
        surfel::bench::BusyCore busy;
        for (const Result& r : measure(n, threaded, quick, true)) results.push_back(r);
    }

    std::ofstream csv(csvPath.toStdString());
    csv << "particles,variant,loaded,threads,brute_force,steps,seconds,steps_per_s,particle_steps_per_s,"
           "ns_per_particle_step\n";
    std::printf("%9s  %-27s %-7s %10s %16s %14s\n", "particles", "variant", "machine", "steps/s", "particle-steps/s",
                "ns/particle");
    std::map<int, double> perParticle1k, perParticle100k;   // by thread count
    std::map<std::pair<int, bool>, std::map<int, double>> rate;   // (particles, loaded) -> threads -> steps/s
    for (const Result& r : results) {
        const double sps = r.steps / r.seconds, pps = sps * r.particles, ns = 1e9 / pps;
        std::printf("%9d  %-27s %-7s %10.1f %16.3e %14.1f\n", r.particles, r.variant.name,
                    r.loaded ? "loaded" : "quiet", sps, pps, ns);
        csv << r.particles << ",\"" << r.variant.name << "\"," << (r.loaded ? 1 : 0) << "," << r.variant.threads
            << "," << (r.variant.brute ? 1 : 0) << "," << r.steps << "," << r.seconds << "," << sps << "," << pps
            << "," << ns << "\n";
        if (r.variant.brute || r.variant.scalar) continue;
        rate[{r.particles, r.loaded}][r.variant.threads] = sps;
        if (!r.loaded && r.variant.threads > 0) {
            if (r.particles < 5000) perParticle1k[r.variant.threads] = ns;
            if (r.particles > 50000) perParticle100k[r.variant.threads] = ns;
        }
    }
    for (auto [threads, ns1k] : perParticle1k)
        if (perParticle100k.count(threads))
            std::printf("cost per particle, 100k vs 1k (%d thread%s): %.2fx\n", threads, threads > 1 ? "s" : "",
                        perParticle100k[threads] / ns1k);
    for (const auto& [key, byThreads] : rate)
        std::printf("%d particles, %s: 2 threads %.2fx of 1, default %.2fx of 1\n", key.first,
                    key.second ? "loaded" : "quiet", byThreads.at(2) / byThreads.at(1), byThreads.at(0) / byThreads.at(1));
    QString termsPath = csvPath;
    termsPath.replace(QRegularExpression("\\.csv$"), QString()).append("-terms.csv");
    termTable(quick, termsPath.toStdString());
    writeChart(results, chartPath);
    std::printf("wrote %s, %s and %s\n", qPrintable(csvPath), qPrintable(termsPath), qPrintable(chartPath));
    return 0;
}
