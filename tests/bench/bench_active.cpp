// SPDX-License-Identifier: GPL-3.0-or-later
// Cost follows the active region: a ball pushes up into the middle of a large
// settled sheet (pinned at its rim) while the solver runs. Steps per second
// with every particle integrated (sleeping off) against sleeping at two wake
// speeds, for 30k, 100k and 150k particles on all cores; the ratio is the
// cost of a step of local work against a full step. Goal: 60 steps/s at 150k.
//
// usage: bench_active [--quick] [--csv FILE] [--chart FILE.png]
//   --quick: 30k only
#include "model/scenes/generators.h"

#include "bench_common.h"

#include <QApplication>
#include <QBarCategoryAxis>
#include <QBarSeries>
#include <QBarSet>
#include <QChart>
#include <QLineSeries>
#include <QValueAxis>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>

using namespace surfel::model;

namespace {

struct Variant {
    const char* name;
    bool sleeping;
    double wakeSpeed;
};

struct Result {
    int particles;
    Variant variant;
    double stepsPerSecond;
    double meanAwake;   // particles awake per step
};

/// A flat sheet pinned within 1.2 r0 of its rim, settled.
World settledSheet(int count, const Variant& v) {
    Params p;
    p.sleeping = v.sleeping;
    p.wakeSpeed = v.wakeSpeed;
    World w = scenes::hexSheet(count, p);
    ParticleSet& s = w.particles();
    Eigen::AlignedBox3d box;
    for (const Vec3& x : s.p) box.extend(x);
    for (int i = 0; i < s.size(); ++i) {
        const Vec3 x = s.p[i];
        const double edge = std::min({x.x() - box.min().x(), box.max().x() - x.x(), x.y() - box.min().y(), box.max().y() - x.y()});
        if (edge < 1.2) s.flags[i] |= ParticleFlag::Fixed;
    }
    w.touch();
    for (int i = 0; i < 100; ++i) w.step();   // sleeping: the flat interior is asleep after 64 steps
    return w;
}

/// Steps per second while a ball of radius 3 r0 rises 0.005 r0 per step into
/// the sheet's middle from just below it.
Result pushBall(int count, const Variant& v, int steps) {
    World w = settledSheet(count, v);
    Eigen::AlignedBox3d box;
    for (const Vec3& x : w.particles().p) box.extend(x);
    const Vec3 c = box.center();
    Solid ball;
    ball.shape = SolidShape::Sphere;
    ball.role = SolidRole::Shaper;
    ball.size = Vec3::Constant(3);
    const Vec3 start = c - Vec3(0, 0, 3.4);
    ball.position = start;
    const std::uint32_t id = w.addSolid(ball);
    w.step();
    double awake = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int s = 0; s < steps; ++s) {
        w.placeSolid(id, start + Vec3(0, 0, 0.005 * (s + 1)), Quat::Identity());
        const StepResult r = w.step();
        awake += w.particles().size() - r.asleep;
    }
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return {count, v, steps / sec, awake / steps};
}

void writeChart(const std::vector<Result>& results, const std::vector<Variant>& variants, const std::vector<int>& sizes,
                const QString& path) {
    auto* chart = new QChart;
    chart->setTitle("A ball pushing into a settled sheet: solver steps per second (2 cores)");
    auto* bars = new QBarSeries;
    double hi = 60;
    for (const Variant& v : variants) {
        auto* set = new QBarSet(v.name);
        for (int n : sizes)
            for (const Result& r : results)
                if (r.particles == n && r.variant.name == v.name) {
                    *set << r.stepsPerSecond;
                    hi = std::max(hi, r.stepsPerSecond);
                }
        bars->append(set);
    }
    QStringList labels;
    for (int n : sizes) labels << QString("%1k particles").arg(n / 1000);
    auto* x = new QBarCategoryAxis;
    x->append(labels);
    auto* y = new QValueAxis;
    y->setTitleText("steps / s");
    y->setRange(0, hi * 1.1);
    y->applyNiceNumbers();
    auto* goal = new QLineSeries;
    goal->setName("goal: 60 steps/s");
    goal->append(-0.5, 60);
    goal->append(sizes.size() - 0.5, 60);
    chart->addSeries(bars);
    chart->addSeries(goal);
    chart->addAxis(x, Qt::AlignBottom);
    chart->addAxis(y, Qt::AlignLeft);
    bars->attachAxis(x);
    bars->attachAxis(y);
    auto* gx = new QValueAxis;
    gx->setRange(-0.5, sizes.size() - 0.5);
    gx->setVisible(false);
    chart->addAxis(gx, Qt::AlignTop);
    goal->attachAxis(gx);
    goal->attachAxis(y);
    surfel::bench::saveChart(chart, path, 900, 560);
}

}  // namespace

int main(int argc, char** argv) {
    surfel::bench::offscreenByDefault();
    QApplication app(argc, argv);
    const surfel::bench::BenchArgs args(app.arguments(), "bench_active.csv", "bench_active.png");
    const std::vector<Variant> variants = {
        {"every particle (sleeping off)", false, 2e-4},
        {"sleeping, wake speed 2e-4 (default)", true, 2e-4},
        {"sleeping, wake speed 3e-3", true, 3e-3},
    };
    const std::vector<int> sizes = args.quick ? std::vector<int>{30000} : std::vector<int>{30000, 100000, 150000};
    std::vector<Result> results;
    std::printf("%10s  %-38s %10s %12s %10s\n", "particles", "variant", "steps/s", "mean awake", "vs full");
    for (int n : sizes) {
        double full = 0;
        for (const Variant& v : variants) {
            const Result r = pushBall(n, v, v.sleeping ? 300 : 60);
            if (!v.sleeping) full = r.stepsPerSecond;
            results.push_back(r);
            std::printf("%10d  %-38s %10.1f %12.0f %9.2fx\n", n, v.name, r.stepsPerSecond, r.meanAwake, r.stepsPerSecond / full);
        }
    }
    std::ofstream csv(args.csv.toStdString());
    csv << "particles,variant,steps_per_s,mean_awake,speedup_vs_full\n";
    for (const Result& r : results) {
        double full = 0;
        for (const Result& f : results)
            if (f.particles == r.particles && !f.variant.sleeping) full = f.stepsPerSecond;
        csv << r.particles << ",\"" << r.variant.name << "\"," << r.stepsPerSecond << ',' << r.meanAwake << ','
            << r.stepsPerSecond / full << '\n';
    }
    writeChart(results, variants, sizes, args.chart);
    std::printf("wrote %s and %s\n", qPrintable(args.csv), qPrintable(args.chart));
    return 0;
}
