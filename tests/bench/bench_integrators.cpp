// SPDX-License-Identifier: GPL-3.0-or-later
// Speed against accuracy of the integrators, on a perturbed hexagonal sheet
// whose equilibrium is known (the flat lattice).
//
// 1. Every integrator over a range of fixed steps (skin 0.3 r0, 1 thread):
//    wall time and force evaluations to reach time T = 1, the error there
//    against a tiny-step RK4 run (RMS distance in r0), and the wall time to
//    equilibrium (max force < 1e-4) with the error of that equilibrium
//    (energy against a tightly converged run, RMS distance from the plane).
// 2. The adaptive step (GuardedStepper: 0.85 of the estimated limit; implicit
//    Euler probes upwards) for every integrator, against the fastest fixed
//    step that settled: force evaluations, and wall times interleaved
//    (median of three each).
// 3. Neighbour-list skin x thread count at each integrator's fastest step.
// 4. Float against double: the pair kernel in float (Params::floatKernel,
//    positions and sums in double) at each integrator's fastest step,
//    interleaved with the double run, best of two each.
//
// Writes a CSV and two charts: error at T against wall time with the Pareto
// front marked, and time to equilibrium against dt with each method's
// predicted stability limit.
//
// usage: bench_integrators [--quick] [--csv FILE] [--chart FILE.png]
//   (the second chart goes beside the first, named *-stability.png)
#include "model/scenes/figures.h"
#include "model/scenes/generators.h"
#include "model/stability.h"
#include "model/step_guard.h"

#include "../model/test_util.h"
#include "bench_common.h"

#include <QApplication>
#include <QBarCategoryAxis>
#include <QBarSeries>
#include <QBarSet>
#include <QChart>
#include <QLineSeries>
#include <QLogValueAxis>
#include <QPen>
#include <QScatterSeries>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>

using namespace surfel::model;

namespace {

constexpr double kT = 1.0;            // time at which trajectories are compared
constexpr double kBalanced = 1e-4;    // max force of "equilibrium"
constexpr double kGiveUp = 60;        // time units before a run counts as not settling

int g_side = 40;   // sheet of g_side^2 particles

World sheet(IntegratorKind k, double dt, double skin = 0.3, int threads = 1) {
    Params p;
    p.integrator = k;
    p.dt = dt;
    p.skin = skin;
    p.threads = threads;
    return scenes::perturbedSheet(g_side * g_side, p);
}

/// Positions by particle id (runs reorder particles for locality).
std::map<ParticleId, Vec3> byId(const World& w) {
    std::map<ParticleId, Vec3> out;
    for (int i = 0; i < w.particles().size(); ++i) out[w.particles().id[i]] = w.particles().p[i];
    return out;
}

double rmsDistance(const World& w, const std::map<ParticleId, Vec3>& ref) {
    double sum = 0;
    for (int i = 0; i < w.particles().size(); ++i) sum += (w.particles().p[i] - ref.at(w.particles().id[i])).squaredNorm();
    return std::sqrt(sum / w.particles().size());
}

double planeRms(const World& w) { return surfel::test::planeRms(w.particles().p); }

struct Row {
    std::string integrator, mode;
    double dt = 0, skin = 0.3;
    int threads = 1;
    bool settled = false;
    double wallT = 0, errT = NAN;        // to time T
    std::uint64_t evalsT = 0;
    double wallEq = NAN, energyErr = NAN, planarity = NAN;   // to equilibrium
    std::uint64_t stepsEq = 0, evalsEq = 0;
    int rollbacks = 0;
    bool pareto = false;
};

double seconds(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// One run: to T (error against the reference), then on to equilibrium.
Row runOne(World w, const std::string& mode, const std::map<ParticleId, Vec3>* refT, double eRef,
           GuardSettings* guardSettings = nullptr) {
    Row r;
    r.integrator = toString(w.params().integrator);
    r.mode = mode;
    r.dt = w.params().dt;
    r.skin = w.params().skin;
    r.threads = w.params().threads;
    GuardedStepper guard(guardSettings ? *guardSettings : GuardSettings{});
    const auto t0 = std::chrono::steady_clock::now();
    const std::uint64_t e0 = w.forceField().evaluations();
    double t = 0;
    bool passedT = false;
    StepResult s;
    const double start = w.totalEnergy();
    // guarded runs change their step: they give up after as many steps as a
    // fixed run at dt = 0.001 would take
    const std::uint64_t maxSteps = std::uint64_t(kGiveUp / 0.001);
    while (guardSettings ? r.stepsEq < maxSteps : t < kGiveUp) {
        const double h = guardSettings ? 0 : w.effectiveDt();
        s = guardSettings ? guard.step(w) : w.step();
        t += guardSettings ? w.effectiveDt() : h;   // guarded: the step just taken (approximately)
        ++r.stepsEq;
        // ran away (guarded runs: the guard's business)
        if (!s.ok || (!guardSettings && (!std::isfinite(s.potential) || s.potential > start + 0.5 * std::abs(start)))) break;
        if (!passedT && t >= kT - 1e-12) {
            passedT = true;
            r.wallT = seconds(t0);
            r.evalsT = w.forceField().evaluations() - e0;
            if (refT && std::abs(t - kT) < 1e-9) r.errT = rmsDistance(w, *refT);
        }
        if (s.maxForce < kBalanced && s.kinetic < 1e-6 * w.particles().size()) {
            r.settled = true;
            break;
        }
    }
    r.rollbacks = guard.rollbacks();
    if (r.settled) {
        r.wallEq = seconds(t0);
        r.evalsEq = w.forceField().evaluations() - e0;
        r.energyErr = std::abs(s.potential - eRef) / std::abs(eRef);
        r.planarity = planeRms(w);
    }
    return r;
}

void markPareto(std::vector<Row>& rows) {
    // over the runs that settled: a step past the limit may still be accurate at T
    for (Row& a : rows) {
        if (!std::isfinite(a.errT) || !a.settled) continue;
        a.pareto = std::none_of(rows.begin(), rows.end(), [&](const Row& b) {
            return std::isfinite(b.errT) && b.settled && &a != &b && b.wallT <= a.wallT && b.errT <= a.errT &&
                   (b.wallT < a.wallT || b.errT < a.errT);
        });
    }
}

QLogValueAxis* logAxis(const QString& title, const char* format) {
    auto* a = new QLogValueAxis;
    a->setTitleText(title);
    a->setLabelFormat(format);
    a->setBase(10);
    return a;
}

/// Log axes do not range themselves over several series: whole decades around [lo, hi].
void decades(QLogValueAxis* a, double lo, double hi) {
    a->setRange(std::pow(10, std::floor(std::log10(lo))), std::pow(10, std::ceil(std::log10(hi))));
}

void accuracyChart(const std::vector<Row>& rows, const QString& path) {
    auto* chart = new QChart;
    chart->setTitle(QString("Integrators on a %1-particle sheet: error at t = 1 against wall time").arg(g_side * g_side));
    std::map<std::string, QScatterSeries*> series;
    std::vector<const Row*> front;
    double tlo = 1e300, thi = 0, elo = 1e300, ehi = 0;
    for (const Row& r : rows) {
        if (r.mode != "fixed" || !r.settled || !std::isfinite(r.errT) || r.errT <= 0) continue;
        auto*& s = series[r.integrator];
        if (!s) {
            s = new QScatterSeries;
            s->setName(QString::fromStdString(r.integrator));
            s->setMarkerSize(9);
        }
        s->append(r.wallT * 1e3, r.errT);
        if (r.pareto) front.push_back(&r);
        tlo = std::min(tlo, r.wallT * 1e3), thi = std::max(thi, r.wallT * 1e3);
        elo = std::min(elo, r.errT), ehi = std::max(ehi, r.errT);
    }
    std::sort(front.begin(), front.end(), [](const Row* a, const Row* b) { return a->wallT < b->wallT; });
    auto* line = new QLineSeries;
    line->setName("Pareto front");
    QPen pen(Qt::black);
    pen.setStyle(Qt::DashLine);
    pen.setWidth(2);
    line->setPen(pen);
    for (const Row* r : front) line->append(r->wallT * 1e3, r->errT);
    auto* x = logAxis("wall time to t = 1 (ms)", "%g");
    auto* y = logAxis("RMS error at t = 1 against RK4 at dt 1/400 (r0)", "%.0e");
    decades(x, tlo, thi);
    decades(y, elo, ehi);
    chart->addAxis(x, Qt::AlignBottom);
    chart->addAxis(y, Qt::AlignLeft);
    for (auto& [name, s] : series) {
        chart->addSeries(s);
        s->attachAxis(x);
        s->attachAxis(y);
    }
    chart->addSeries(line);
    line->attachAxis(x);
    line->attachAxis(y);
    surfel::bench::saveChart(chart, path, 1000, 650);
}

void stabilityChart(const std::vector<Row>& rows, const std::map<std::string, double>& predicted, const QString& path) {
    auto* chart = new QChart;
    chart->setTitle("Wall time to equilibrium against the step; squares: predicted stability limit of each explicit method");
    std::map<std::string, QLineSeries*> series;
    double lo = 1e300, hi = 0, dlo = 1e300, dhi = 0;
    for (const Row& r : rows) {
        if (r.mode != "fixed" || !r.settled) continue;
        auto*& s = series[r.integrator];
        if (!s) {
            s = new QLineSeries;
            s->setName(QString::fromStdString(r.integrator));
            s->setPointsVisible(true);
        }
        s->append(r.dt, r.wallEq * 1e3);
        lo = std::min(lo, r.wallEq * 1e3);
        hi = std::max(hi, r.wallEq * 1e3);
        dlo = std::min(dlo, r.dt), dhi = std::max(dhi, r.dt);
    }
    auto* limits = new QScatterSeries;
    limits->setName("predicted limit (omega_max)");
    limits->setMarkerShape(QScatterSeries::MarkerShapeRectangle);
    limits->setMarkerSize(12);
    for (const auto& [name, dt] : predicted)
        if (std::isfinite(dt)) {
            limits->append(dt, lo / 1.5);
            dhi = std::max(dhi, dt);
        }
    auto* x = logAxis("time step dt", "%g");
    auto* y = logAxis("wall time to equilibrium (ms)", "%g");
    decades(x, dlo, dhi);
    decades(y, lo / 2, hi);
    chart->addAxis(x, Qt::AlignBottom);
    chart->addAxis(y, Qt::AlignLeft);
    for (auto& [name, s] : series) {
        chart->addSeries(s);
        s->attachAxis(x);
        s->attachAxis(y);
    }
    chart->addSeries(limits);
    limits->attachAxis(x);
    limits->attachAxis(y);
    surfel::bench::saveChart(chart, path, 1000, 650);
}

void writeCsv(const std::vector<Row>& rows, const QString& path) {
    std::ofstream out(path.toStdString());
    out << "integrator,mode,dt,skin,threads,settled,wall_to_T_s,evals_to_T,error_at_T_r0,pareto,"
           "wall_to_equilibrium_s,steps_to_equilibrium,evals_to_equilibrium,energy_error,plane_rms_r0,rollbacks\n";
    for (const Row& r : rows)
        out << r.integrator << ',' << r.mode << ',' << r.dt << ',' << r.skin << ',' << r.threads << ',' << r.settled << ','
            << r.wallT << ',' << r.evalsT << ',' << r.errT << ',' << r.pareto << ',' << r.wallEq << ',' << r.stepsEq << ','
            << r.evalsEq << ',' << r.energyErr << ',' << r.planarity << ',' << r.rollbacks << '\n';
}

/// Steps that land exactly on T: T / m for integer m, spread geometrically.
std::vector<double> steps(double lo, double hi, double ratio) {
    std::vector<double> out;
    for (double d = hi; d >= lo * 0.999; d /= ratio) {
        const double m = std::max(1.0, std::round(kT / d));
        const double dt = d >= kT ? d : kT / m;
        if (out.empty() || std::abs(dt - out.back()) > 1e-12) out.push_back(dt);
    }
    std::reverse(out.begin(), out.end());
    return out;
}

// --- stability boundaries on the reference scenes ----------------------------

using SceneMaker = World (*)();

World sphereScene() {
    World w = scenes::sphere(500);
    std::uint32_t s = 11;
    for (Vec3& x : w.particles().p) {
        s = s * 1103515245u + 12345u;
        x *= 1 + 0.02 * (double((s >> 16) % 1000) / 1000 - 0.5);
    }
    w.touch();
    return w;
}

World sheetScene() { return sheet(IntegratorKind::SymplecticEuler, 0.01); }

struct ReferenceScene {
    const char* name;
    SceneMaker make;
    int steps;   // steps that must stay stable (timelines play in steps)
};

/// Stable: `steps` steps without a non-finite state and without a step in
/// which a tenth of the particles hit the displacement clamp (a diverging
/// run melts: the clamp fires everywhere).
bool stableAt(const ReferenceScene& sc, IntegratorKind k, double dt) {
    World w = sc.make();
    Params p = w.params();
    p.integrator = k;
    p.dt = dt;
    p.threads = 1;
    w.setParams(p);
    for (int i = 0; i < sc.steps; ++i) {
        const StepResult r = w.step();
        if (!r.ok || r.clamped > std::max(2, w.particles().size() / 10)) return false;
    }
    for (const Vec3& x : w.particles().p)
        if (!x.allFinite()) return false;
    return true;
}

/// The largest stable dt to 5%, bisecting in log dt between 1e-4 and 50.
double boundary(const ReferenceScene& sc, IntegratorKind k) {
    double lo = 1e-4, hi = 50;
    if (!stableAt(sc, k, lo)) return 0;
    if (stableAt(sc, k, hi)) return hi;
    while (hi / lo > 1.05) {
        const double mid = std::sqrt(lo * hi);
        (stableAt(sc, k, mid) ? lo : hi) = mid;
    }
    return lo;
}

void boundaryChart(const std::vector<ReferenceScene>& scenes, const std::map<std::string, std::vector<double>>& limits,
                   const QString& path) {
    auto* chart = new QChart;
    chart->setTitle("Largest stable time step per integrator and reference scene (log scale)");
    auto* bars = new QBarSeries;
    double lo = 1e300, hi = 0;
    for (IntegratorKind k : kIntegrators) {
        auto* set = new QBarSet(toString(k));
        for (double v : limits.at(toString(k))) {
            *set << v;
            if (v > 0) lo = std::min(lo, v), hi = std::max(hi, v);
        }
        bars->append(set);
    }
    QStringList names;
    for (const ReferenceScene& sc : scenes) names << sc.name;
    auto* x = new QBarCategoryAxis;
    x->append(names);
    auto* y = logAxis("largest stable dt", "%g");
    y->setRange(lo / 2, hi * 2);
    chart->addSeries(bars);
    chart->addAxis(x, Qt::AlignBottom);
    chart->addAxis(y, Qt::AlignLeft);
    bars->attachAxis(x);
    bars->attachAxis(y);
    surfel::bench::saveChart(chart, path, 1000, 600);
}

}  // namespace

int main(int argc, char** argv) {
    surfel::bench::offscreenByDefault();
    QApplication app(argc, argv);
    const surfel::bench::BenchArgs args(app.arguments(), "bench_integrators.csv", "bench_integrators.png");
    if (args.quick) g_side = 20;

    // references: the trajectory at T, and the equilibrium energy
    World ref = sheet(IntegratorKind::RK4, kT / 400);
    for (int i = 0; i < 400; ++i) ref.step();
    const auto refT = byId(ref);
    World eq = sheet(IntegratorKind::SymplecticEuler, 0.05);
    for (int i = 0; i < 20000 && !(i > 0 && eq.lastStep().maxForce < 1e-9); ++i) eq.step();
    const double eRef = eq.potentialEnergy();
    std::printf("%d particles; equilibrium energy %.9f (max force %.1e), plane RMS %.1e r0\n", g_side * g_side, eRef,
                eq.lastStep().maxForce, planeRms(eq));

    std::map<std::string, double> predicted;
    for (IntegratorKind k : kIntegrators) {
        Params p = eq.params();
        p.integrator = k;
        eq.setParams(p);
        predicted[toString(k)] = estimateStability(eq, 40).stepLimit;
    }

    std::vector<Row> rows;
    std::map<std::string, const Row*> fastest;
    const double ratio = args.quick ? 2.0 : std::sqrt(2.0);
    std::printf("\n%-17s %8s %8s %10s %9s %10s %9s %9s %9s\n", "integrator", "dt", "settled", "err(T)", "ms(T)",
                "ms(eq)", "evals", "E err", "plane");
    for (IntegratorKind k : kIntegrators) {
        const double limit = predicted[toString(k)];
        const double hi = std::isfinite(limit) ? 1.6 * limit : 12.0;
        const double lo = k == IntegratorKind::ExplicitEuler ? hi / 4 : (k == IntegratorKind::ImplicitEuler ? 0.02 : hi / 16);
        int unsettledInARow = 0;
        for (double dt : steps(lo, hi, ratio)) {
            rows.push_back(runOne(sheet(k, dt), "fixed", &refT, eRef));
            const Row& r = rows.back();
            std::printf("%-17s %8.4f %8s %10.2e %9.1f %10.1f %9llu %9.1e %9.1e\n", r.integrator.c_str(), r.dt,
                        r.settled ? "yes" : "no", r.errT, r.wallT * 1e3, r.wallEq * 1e3,
                        (unsigned long long)r.evalsEq, r.energyErr, r.planarity);
            unsettledInARow = r.settled ? 0 : unsettledInARow + 1;
            if (unsettledInARow >= 2) break;
        }
    }
    markPareto(rows);
    for (const Row& r : rows)
        if (r.settled && (!fastest.count(r.integrator) || r.wallEq < fastest[r.integrator]->wallEq)) fastest[r.integrator] = &r;

    std::printf("\nPareto front (error at T against wall time):\n");
    for (const Row& r : rows)
        if (r.pareto) std::printf("  %-17s dt %.4f: %.2e r0 in %.1f ms\n", r.integrator.c_str(), r.dt, r.errT, r.wallT * 1e3);

    // adaptive against the fastest fixed step of the same integrator, the two
    // interleaved and the median of three each: on this machine the sweep's
    // times drift by up to a third over its minutes, so a ratio against the
    // sweep's own run would measure the drift
    std::printf("\n%-17s %12s %12s %8s %12s %8s %10s %8s\n", "adaptive", "fixed ms", "adaptive ms", "ratio", "evals f/a",
                "ratio", "rollbacks", "E err");
    std::vector<Row> adaptive;
    const int reps = args.quick ? 1 : 3;
    const auto median = [](std::vector<double> v) {
        std::sort(v.begin(), v.end());
        return v[v.size() / 2];
    };
    for (IntegratorKind k : kIntegrators) {
        GuardSettings g;
        g.adaptive = true;
        const Row* f = fastest.count(toString(k)) ? fastest[toString(k)] : nullptr;
        std::vector<double> fixedWall, adaptiveWall;
        Row a;
        for (int rep = 0; rep < reps; ++rep) {
            if (f) fixedWall.push_back(runOne(sheet(k, f->dt), "fixed", nullptr, eRef).wallEq);
            a = runOne(sheet(k, 0.01), "adaptive", nullptr, eRef, &g);
            adaptiveWall.push_back(a.wallEq);
        }
        a.wallEq = median(adaptiveWall);
        adaptive.push_back(a);
        const double fw = f ? median(fixedWall) : NAN;
        std::printf("%-17s %12.1f %12.1f %8.2f %5llu/%-6llu %8.3f %10d %8.1e\n", a.integrator.c_str(), fw * 1e3,
                    a.wallEq * 1e3, a.wallEq / fw, f ? (unsigned long long)f->evalsEq : 0ull,
                    (unsigned long long)a.evalsEq, f ? double(a.evalsEq) / f->evalsEq : NAN, a.rollbacks, a.energyErr);
    }

    // skin x threads at each integrator's fastest step
    std::printf("\n%-17s %8s %6s %8s %12s %8s\n", "integrator", "dt", "skin", "threads", "ms(eq)", "vs 0.3/1");
    std::vector<Row> sweep;
    for (const auto& [name, best] : fastest) {
        IntegratorKind k;
        parseIntegratorKind(name, k);
        for (double skin : args.quick ? std::vector<double>{0.1, 0.3, 1.0} : std::vector<double>{0.1, 0.2, 0.3, 0.5, 1.0})
            for (int threads : {1, 2}) {
                sweep.push_back(runOne(sheet(k, best->dt, skin, threads), "skin/threads", nullptr, eRef));
                const Row& r = sweep.back();
                std::printf("%-17s %8.4f %6.2f %8d %12.1f %8.2f\n", name.c_str(), r.dt, skin, threads, r.wallEq * 1e3,
                            r.wallEq / best->wallEq);
            }
    }

    // float against double kernel
    std::printf("\n%-17s %8s %10s %10s %7s %10s %10s %9s %9s\n", "integrator", "dt", "double ms", "float ms", "ratio",
                "err T dbl", "err T flt", "E err flt", "plane flt");
    for (const auto& [name, best] : fastest) {
        IntegratorKind k;
        parseIntegratorKind(name, k);
        if (k == IntegratorKind::ImplicitEuler) {   // refused by Params::problems: it did not settle in float
            std::printf("%-17s %8s  float kernel refused (Jacobian products difference the forces)\n", name.c_str(), "");
            continue;
        }
        Row d, f;
        for (int round = 0; round < 2; ++round) {
            Row a = runOne(sheet(k, best->dt), "double", &refT, eRef);
            World w = sheet(k, best->dt);
            Params p = w.params();
            p.floatKernel = true;
            w.setParams(p);
            Row b = runOne(std::move(w), "float", &refT, eRef);
            if (round == 0 || a.wallEq < d.wallEq) d = a;
            if (round == 0 || b.wallEq < f.wallEq) f = b;
        }
        std::printf("%-17s %8.4f %10.1f %10.1f %7.2f %10.2e %10.2e %9.1e %9.1e\n", name.c_str(), d.dt, d.wallEq * 1e3,
                    f.wallEq * 1e3, f.wallEq / d.wallEq, d.errT, f.errT, f.energyErr, f.planarity);
        sweep.push_back(d);
        sweep.push_back(f);
    }

    // stability boundaries on the four reference scenes
    const int scale = args.quick ? 2 : 1;
    const std::vector<ReferenceScene> refScenes = {{"perturbed sheet", sheetScene, 400 / scale},
                                                   {"sphere", sphereScene, 400 / scale},
                                                   {"stretch (ball pushing)", scenes::stretchScene, 800 / scale},
                                                   {"cloth drape", scenes::drapeScene, 400 / scale}};
    std::map<std::string, std::vector<double>> limits;
    std::printf("\nlargest stable dt%-17s", "");
    for (const ReferenceScene& sc : refScenes) std::printf(" %22s", sc.name);
    std::printf("\n");
    for (IntegratorKind k : kIntegrators) {
        std::printf("%-34s", toString(k));
        for (const ReferenceScene& sc : refScenes) {
            limits[toString(k)].push_back(boundary(sc, k));
            std::printf(" %22.4g", limits[toString(k)].back());
            std::fflush(stdout);
        }
        std::printf("\n");
    }
    QString limitsCsv = args.csv;
    limitsCsv.replace(".csv", "-limits.csv");
    {
        std::ofstream out(limitsCsv.toStdString());
        out << "integrator";
        for (const ReferenceScene& sc : refScenes) out << ",\"" << sc.name << '"';
        out << '\n';
        for (IntegratorKind k : kIntegrators) {
            out << toString(k);
            for (double v : limits[toString(k)]) out << ',' << v;
            out << '\n';
        }
    }
    QString third = args.chart;
    third.replace(".png", "-limits.png");
    boundaryChart(refScenes, limits, third);

    std::vector<Row> all = rows;
    all.insert(all.end(), adaptive.begin(), adaptive.end());
    all.insert(all.end(), sweep.begin(), sweep.end());
    writeCsv(all, args.csv);
    accuracyChart(rows, args.chart);
    QString second = args.chart;
    second.replace(".png", "-stability.png");
    stabilityChart(rows, predicted, second);
    std::printf("\nwrote %s, %s, %s, %s and %s\n", qPrintable(args.csv), qPrintable(limitsCsv), qPrintable(args.chart),
                qPrintable(second), qPrintable(third));
    return 0;
}
