// SPDX-License-Identifier: GPL-3.0-or-later
#include "fit_models.h"

#include "bench_common.h"
#include "cgal_peers.h"
#include "model/analysis.h"
#include "model/fit.h"
#include "model/guarded_run.h"
#include "model/io/mesh_io.h"
#include "../model/mesh_samples.h"

#include <QChart>
#include <QFileInfo>
#include <QLogValueAxis>
#include <QProcess>
#include <QScatterSeries>
#include <QTemporaryDir>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>

namespace surfel::bench {

namespace {

using model::Mesh;
using model::TopologyReport;
using model::Vec3;
using testing::SurfaceDistance;

/// Models of different topology: genus 0 (bunny, and camel with thin legs),
/// a CAD part with sharp edges (fandisk), genus 1 and 2 (knot, elk, double
/// torus), open with boundaries (mannequin, head) and three components with
/// boundaries (blobby_3cc).
const char* const kModels[] = {"bunny00", "camel", "fandisk", "knot1", "elk", "double-torus-example",
                               "mannequin-devil", "head", "blobby_3cc"};

struct Case {
    std::string model;
    int points = 0;
    double noise = 0;   ///< of the bounding-box diagonal
};

bool sameTopology(const TopologyReport& a, const TopologyReport& b) {
    return a.components == b.components && a.boundaryLoops == b.boundaryLoops && a.genus == b.genus;
}

struct Outcome {
    std::string method;
    bool ran = false;
    std::string error;
    double seconds = 0;
    SurfaceDistance distance;
    TopologyReport topology;
    bool topologyRight = false;
    // after the free steps of ModelBenchOptions::relaxSteps (relaxed: 0 when not run)
    int relaxed = 0;
    TopologyReport relaxedTopology;
    int sets = 0, relaxedSets = 0;   ///< particles connected within 1.5 r0
    bool kept() const { return sameTopology(topology, relaxedTopology) && sets == relaxedSets; }
};

double since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Outcome measure(std::string method, const Mesh& result, const Mesh& source, const TopologyReport& truth) {
    Outcome o;
    o.method = std::move(method);
    o.ran = true;
    o.topology = model::analyze(result);
    o.topologyRight = sameTopology(o.topology, truth);
    o.distance = testing::compareSurfaces(result, source);
    return o;
}

/// Lets the fitted surface run free as the editor does (guarded steps, the
/// parameters the fit handed over) and records what it became.
void relax(Outcome& o, model::FitResult& f, int steps) {
    const double link = 1.5 * f.stats.r0;
    o.sets = model::connectedComponents(f.world.particles().p, link);
    const model::RunReport run = model::runGuarded(f.world, steps);
    o.relaxed = run.failed ? -1 : steps;
    o.relaxedTopology = model::analyze(model::triangulate(f.world));
    o.relaxedSets = model::connectedComponents(f.world.particles().p, link);
}

/// Surfel's fit, or the paper's method as Surfel implements it; `threads`
/// 0 for the default count.
Outcome runSurfel(const std::vector<Vec3>& points, const Mesh& source, const TopologyReport& truth, bool paper = false,
                  int threads = 0, const char* name = nullptr, int relaxSteps = 0) {
    const char* method = name ? name : paper ? "paper" : "surfel";
    const auto t0 = std::chrono::steady_clock::now();
    try {
        model::FitOptions fo;
        fo.threads = threads;
        model::FitResult f = paper ? model::fitPaper(points, fo) : model::fit(points, fo);
        const double seconds = since(t0);
        Outcome o = measure(method, f.mesh, source, truth);
        o.seconds = seconds;
        if (relaxSteps > 0) relax(o, f, relaxSteps);
        return o;
    } catch (const std::exception& e) {
        Outcome o;
        o.method = method;
        o.error = e.what();
        o.seconds = since(t0);
        return o;
    }
}

Outcome runPeer(const char* method, const PeerResult& r, const Mesh& source, const TopologyReport& truth) {
    Outcome o;
    if (r.ran) o = measure(method, r.mesh, source, truth);
    o.method = method;
    o.error = r.error;
    o.seconds = r.seconds;
    return o;
}

void print(const Case& c, const Outcome& o) {
    if (!o.ran) {
        std::printf("%-22s %6d pts noise %.1f%%  %-15s did not run: %s\n", c.model.c_str(), c.points, 100 * c.noise,
                    o.method.c_str(), o.error.c_str());
        return;
    }
    std::printf("%-22s %6d pts noise %.1f%%  %-15s %7.2f s  chamfer %.2e  hausdorff %.2e  normals %.3f  "
                "C/B/g %d/%d/%d%s\n",
                c.model.c_str(), c.points, 100 * c.noise, o.method.c_str(), o.seconds, o.distance.chamfer,
                o.distance.hausdorff, o.distance.normalConsistency, o.topology.components, o.topology.boundaryLoops,
                o.topology.genus, o.topologyRight ? "" : "  (wrong)");
    if (o.relaxed != 0) {
        const TopologyReport& t = o.relaxedTopology;
        if (o.relaxed < 0)
            std::printf("    the free steps failed\n");
        else if (o.kept())
            std::printf("    kept through %d free steps\n", o.relaxed);
        else
            std::printf("    after %d free steps: C/B/g %d/%d/%d, particles in %d sets (%d before)\n", o.relaxed,
                        t.components, t.boundaryLoops, t.genus, o.relaxedSets, o.sets);
    }
    std::fflush(stdout);
}

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const std::size_t h = v.size() / 2;
    return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

/// The default thread count's speed against one thread's, quiet and beside a
/// busy core: the median and range over the cases of t(1 thread) / t(default).
void summariseThreads(const std::vector<std::pair<Case, Outcome>>& runs) {
    std::map<std::tuple<std::string, int, double>, std::map<std::string, double>> byCase;
    for (const auto& [c, o] : runs) byCase[{c.model, c.points, c.noise}][o.method] = o.seconds;
    for (const char* load : {"", ", loaded"}) {
        std::vector<double> ratios;
        for (const auto& [key, times] : byCase) {
            const auto one = times.find(std::string("surfel, 1 thread") + load), all = times.find(std::string("surfel") + load);
            if (one != times.end() && all != times.end() && all->second > 0) ratios.push_back(one->second / all->second);
        }
        if (ratios.empty()) continue;
        std::sort(ratios.begin(), ratios.end());
        std::printf("surfel, default threads against 1%s: %.2fx as fast (median of %zu; %.2fx to %.2fx)\n",
                    *load ? " beside a busy core" : ", quiet", median(ratios), ratios.size(), ratios.front(), ratios.back());
    }
}

/// Per size, noise and method: medians, and how many runs got the topology right.
void summarise(const std::vector<std::pair<Case, Outcome>>& runs) {
    std::map<std::tuple<int, double, std::string>, std::vector<const Outcome*>> groups;
    for (const auto& [c, o] : runs) groups[{c.points, c.noise, o.method}].push_back(&o);
    std::printf("\n| points | noise | method | median time (s) | median chamfer | median Hausdorff | "
                "median normal consistency | topology right |\n|---|---|---|---|---|---|---|---|\n");
    for (const auto& [key, list] : groups) {
        std::vector<double> t, ch, ha, nc;
        int right = 0, ran = 0;
        for (const Outcome* o : list) {
            t.push_back(o->seconds);
            if (!o->ran) continue;
            ++ran;
            ch.push_back(o->distance.chamfer);
            ha.push_back(o->distance.hausdorff);
            nc.push_back(o->distance.normalConsistency);
            right += o->topologyRight;
        }
        const auto& [points, noise, method] = key;
        if (ran == 0) {
            std::printf("| %d | %.1f%% | %s | did not run | | | | |\n", points, 100 * noise, method.c_str());
            continue;
        }
        std::printf("| %d | %.1f%% | %s | %.2f | %.2e | %.2e | %.3f | %d of %zu |\n", points, 100 * noise,
                    method.c_str(), median(t), median(ch), median(ha), median(nc), right, list.size());
    }
}

/// How many of Surfel's fits kept their topology and particle sets through the free steps.
void summariseRelaxed(const std::vector<std::pair<Case, Outcome>>& runs) {
    std::map<std::pair<int, double>, std::pair<int, int>> byGroup;   // kept, relaxed
    int steps = 0;
    for (const auto& [c, o] : runs) {
        if (o.relaxed == 0) continue;
        auto& [kept, all] = byGroup[{c.points, c.noise}];
        kept += o.relaxed > 0 && o.kept();
        ++all;
        steps = std::max(steps, o.relaxed);
    }
    if (byGroup.empty()) return;
    std::printf("\n| points | noise | fits that kept their topology and particle sets through %d free steps |\n|---|---|---|\n", steps);
    int kept = 0, all = 0;
    for (const auto& [key, counts] : byGroup) {
        std::printf("| %d | %.1f%% | %d of %d |\n", key.first, 100 * key.second, counts.first, counts.second);
        kept += counts.first, all += counts.second;
    }
    std::printf("| all | | %d of %d |\n", kept, all);
}

void writeCsv(const std::vector<std::pair<Case, Outcome>>& runs, const QString& path) {
    std::ofstream csv(path.toStdString());
    csv << "model,points,noise,method,ran,seconds,chamfer,hausdorff,normal_consistency,components,boundary_loops,"
           "genus,topology_right,relaxed_steps,relaxed_components,relaxed_boundary_loops,relaxed_genus,sets,relaxed_sets\n";
    for (const auto& [c, o] : runs)
        csv << c.model << "," << c.points << "," << c.noise << "," << o.method << "," << o.ran << "," << o.seconds
            << "," << o.distance.chamfer << "," << o.distance.hausdorff << "," << o.distance.normalConsistency << ","
            << o.topology.components << "," << o.topology.boundaryLoops << "," << o.topology.genus << ","
            << o.topologyRight << "," << o.relaxed << "," << o.relaxedTopology.components << ","
            << o.relaxedTopology.boundaryLoops << "," << o.relaxedTopology.genus << "," << o.sets << "," << o.relaxedSets
            << "\n";
}

/// Time against chamfer, a series per method and size.
void writeChart(const std::vector<std::pair<Case, Outcome>>& runs, const QString& path) {
    auto* chart = new QChart;
    chart->setTitle("Real models: accuracy against time, Surfel's fit and CGAL's reconstructions on the same points");
    auto* x = new QLogValueAxis;
    x->setTitleText("time (s), 2 cores");
    x->setLabelFormat("%g");
    auto* y = new QLogValueAxis;
    y->setTitleText("chamfer distance to the source mesh (of the diagonal)");
    y->setLabelFormat("%.0e");
    chart->addAxis(x, Qt::AlignBottom);
    chart->addAxis(y, Qt::AlignLeft);
    std::map<std::pair<std::string, int>, QScatterSeries*> series;
    double tlo = 1e300, thi = 0, clo = 1e300, chi = 0;
    for (const auto& [c, o] : runs) {
        if (!o.ran || !std::isfinite(o.distance.chamfer) || o.distance.chamfer <= 0) continue;
        QScatterSeries*& s = series[{o.method, c.points}];
        if (!s) {
            s = new QScatterSeries;
            s->setName(QString("%1, %2 points").arg(QString::fromStdString(o.method)).arg(c.points));
            s->setMarkerSize(7 + 3 * double(series.size() % 3));
            chart->addSeries(s);
            s->attachAxis(x);
            s->attachAxis(y);
        }
        const double t = std::max(o.seconds, 1e-3);
        s->append(t, o.distance.chamfer);
        tlo = std::min(tlo, t), thi = std::max(thi, t);
        clo = std::min(clo, o.distance.chamfer), chi = std::max(chi, o.distance.chamfer);
    }
    if (thi > 0) {
        x->setRange(tlo / 1.5, thi * 1.5);
        y->setRange(clo / 1.5, chi * 1.5);
    }
    saveChart(chart, path, 1000, 700);
}

}  // namespace

bool runModelBenchmark(const ModelBenchOptions& options) {
    if (!QFileInfo::exists(options.archive)) {
        std::fprintf(stderr, "%s: not installed (apt install libcgal-demo); no real models\n", qPrintable(options.archive));
        return false;
    }
    QTemporaryDir dir;
    QStringList members;
    for (const char* m : kModels) members << QString("data/meshes/%1.off").arg(m);
    if (QProcess::execute("tar", QStringList{"xzf", options.archive, "-C", dir.path()} + members) != 0) {
        std::fprintf(stderr, "%s: could not extract the models\n", qPrintable(options.archive));
        return false;
    }
    if (!havePeers()) std::printf("CGAL is not installed: Surfel runs without its peers\n");
    std::vector<int> sizes = options.quick ? std::vector<int>{2000} : std::vector<int>{500, 2000, 10000};
    std::vector<double> noises = options.quick ? std::vector<double>{0, 0.01} : std::vector<double>{0, 0.005, 0.01};
    if (!options.sizes.empty()) sizes = options.sizes;
    if (!options.noises.empty()) noises = options.noises;
    std::vector<std::pair<Case, Outcome>> runs;
    for (const char* name : kModels) {
        const Mesh source = testing::normalised(model::io::importMesh(dir.filePath(QString("data/meshes/%1.off").arg(name))));
        const TopologyReport truth = model::analyze(source);
        std::printf("%s: %zu vertices, components / loops / genus %d / %d / %d\n", name, source.vertices.size(),
                    truth.components, truth.boundaryLoops, truth.genus);
        for (int n : sizes)
            for (double noise : noises) {
                const Case c{name, n, noise};
                const std::vector<Vec3> points = testing::sampleSurface(source, n, 1000u + unsigned(n), noise).points;
                std::vector<Outcome> outcomes{runSurfel(points, source, truth, false, 0, nullptr, options.relaxSteps)};
                if (options.load) {
                    outcomes.push_back(runSurfel(points, source, truth, false, 1, "surfel, 1 thread"));
                    const BusyCore busy;
                    outcomes.push_back(runSurfel(points, source, truth, false, 0, "surfel, loaded"));
                    outcomes.push_back(runSurfel(points, source, truth, false, 1, "surfel, 1 thread, loaded"));
                }
                if (options.paper) outcomes.push_back(runSurfel(points, source, truth, /*paper=*/true));
                if (options.peers) {
                    outcomes.push_back(runPeer("cgal-poisson", poisson(points), source, truth));
                    outcomes.push_back(runPeer("cgal-adv-front", advancingFront(points), source, truth));
                }
                for (Outcome& o : outcomes) {
                    print(c, o);
                    runs.emplace_back(c, std::move(o));
                }
            }
    }
    summarise(runs);
    summariseThreads(runs);
    summariseRelaxed(runs);
    writeCsv(runs, options.csv);
    writeChart(runs, options.chart);
    std::printf("wrote %s and %s\n", qPrintable(options.csv), qPrintable(options.chart));
    return true;
}

}  // namespace surfel::bench
