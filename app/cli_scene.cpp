// SPDX-License-Identifier: GPL-3.0-or-later
// The commands that make, step and describe scenes: new, run, relax, info.
#include "cli_support.h"

#include "model/analysis.h"
#include "model/io/mesh_io.h"
#include "model/io/scene_file.h"
#include "model/param_table.h"
#include "model/scenes/figures.h"
#include "model/scenes/generators.h"
#include "model/triangulate.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <cmath>

namespace surfel::app::cli {

using namespace surfel::model;

namespace {

/// `run` plays at most this many steps of a timeline unless --steps asks for
/// more: about three hours at the figures' speed, and no end for a timeline
/// whose length comes from a mistyped or hostile file.
constexpr std::uint64_t kLongestTimeline = 10'000'000;

/// Mean distance to the nearest neighbour, from the solver's neighbour list.
double meanNearestSpacing(World& w) {
    ForceField& ff = w.forceField();
    const auto& pts = w.particles().p;
    if (pts.size() < 2) return 0;
    ff.rebuild(pts);
    std::vector<double> best(pts.size(), INFINITY);
    const auto& list = ff.list();
    for (int k = 0; k < int(pts.size()); ++k) {
        const int i = list.order()[k];
        for (int e = list.offset()[k]; e < list.offset()[k + 1]; ++e) {
            const int j = list.partner()[e];
            const double d = (pts[i] - pts[j]).norm();
            best[i] = std::min(best[i], d);
            best[j] = std::min(best[j], d);
        }
    }
    double sum = 0;
    int n = 0;
    for (double d : best)
        if (std::isfinite(d)) { sum += d; ++n; }
    return n ? sum / n : 0;
}

void addTopology(QJsonObject& o, const Mesh& m) {
    const TopologyReport t = analyze(m);
    o["faces"] = t.faces;
    o["vertices"] = t.vertices;
    o["edges"] = t.edges;
    o["components"] = t.components;
    o["boundary_loops"] = t.boundaryLoops;
    o["genus"] = t.genus;
    o["euler_characteristic"] = t.eulerCharacteristic;
    o["non_manifold_edges"] = t.nonManifoldEdges;
    o["non_manifold_vertices"] = t.nonManifoldVertices;
    o["flipped_faces"] = t.flippedFaces;
    o["inconsistent_edges"] = t.inconsistentEdges;
    o["degenerate_faces"] = t.degenerateFaces;
    o["duplicate_faces"] = t.duplicateFaces;
    o["area"] = t.area;
}

void print(const QJsonObject& o, bool json) {
    if (json) {
        out() << QJsonDocument(o).toJson(QJsonDocument::Compact) << "\n";
        return;
    }
    for (auto it = o.begin(); it != o.end(); ++it) {
        const QJsonValue v = it.value();
        QString text = v.isArray() ? QString("[%1, %2, %3]").arg(v[0].toDouble()).arg(v[1].toDouble()).arg(v[2].toDouble())
                                   : v.toVariant().toString();
        out() << it.key() << ": " << text << "\n";
    }
}

bool isScenePath(const QString& arg) {
    return (arg.startsWith(':') && !arg.startsWith(":/")) || !io::isMeshPath(arg);
}

int infoMesh(const QString& path, bool json) {
    Mesh m;
    try {
        m = io::isPointTextPath(path) ? io::importPoints(path) : io::importMesh(path);
    } catch (const io::MeshError& e) {
        throw UsageError{QString::fromStdString(e.what())};
    }
    QJsonObject o{{"file", path}, {"kind", "mesh"}};
    addTopology(o, m);
    o["vertices"] = int(m.vertices.size());
    print(o, json);
    return 0;
}

}  // namespace

int cmdNew(const QStringList& args) {
    QCommandLineParser p;
    p.addOption({"count", "Number of particles (about).", "N", "400"});
    p.addOption({"r0", "Natural spacing.", "R", "1"});
    p.addOption({"noise", "Perturb positions by up to A r0 and frames by A rad.", "A"});
    p.addOption({"seed", "Seed of the noise.", "S", "1"});
    p.addOption({{"o", "output"}, "Scene file to write.", "SCENE"});
    const QString usage = "surfel new sheet|sphere|cylinder|torus|" + figureList("|") +
                          " [--count N] [--r0 R] [--noise A] -o SCENE";
    const QStringList pos = parse(p, args, usage, 1);
    const QString output = requiredOutput(p, "SCENE", usage);
    const int count = positiveInt(p, "count", 400, 5'000'000);
    const double r0 = positiveNumber(p, "r0", 1.0);
    World w;
    const bool figure = scenes::figureByName(pos[0].toStdString(), w);
    if (figure && (p.isSet("count") || p.isSet("r0")))
        throw UsageError{QString("'%1' is a figure scene of fixed size; --count and --r0 do not apply").arg(pos[0])};
    if (!figure && count < scenes::minimumCount(pos[0].toStdString()))
        throw UsageError{QString("a %1 of fewer than %2 particles does not hold together at spacing r0")
                             .arg(pos[0]).arg(scenes::minimumCount(pos[0].toStdString()))};
    if (!figure && !scenes::byName(pos[0].toStdString(), count, r0, w))
        throw UsageError{QString("unknown shape '%1' (sheet, sphere, cylinder, torus, or a figure: %2)")
                             .arg(pos[0], figureList(", "))};
    if (p.isSet("noise")) {
        const double amp = positiveNumber(p, "noise", 0);
        if (amp > 1) throw UsageError{"--noise must be at most 1"};
        scenes::perturb(w, amp, unsigned(positiveInt(p, "seed", 1, 1 << 30)));
    }
    // the scene is read back as any reader will read it: a scene that its own
    // reader refuses (r0 1e12 puts particles past the coordinate limit) is not written
    const QByteArray data = io::serializeScene(w);
    try {
        io::parseScene(data, output);
        io::saveSceneData(data, output);
    } catch (const io::SceneError& e) {
        throw UsageError{QString::fromStdString(e.what()) + "; nothing written"};
    }
    out() << "wrote " << output << ": " << w.particles().size() << " particles, r0 " << w.params().r0;
    if (!w.timeline().empty()) out() << ", " << w.solids().size() << " solids, a timeline of " << w.timeline().end() + 1 << " steps";
    out() << "\n";
    return 0;
}

/// Plays a scene's timeline to its end (or for --steps) and saves the result.
int cmdRun(const QStringList& args) {
    QCommandLineParser p;
    p.addOption({"steps", "Steps to run (default: to the end of the timeline).", "N"});
    p.addOption({{"o", "output"}, "Scene file to write.", "OUT"});
    p.addOption({"threads", "Solver threads (default: all cores, or one while that measures faster).", "T"});
    const QString usage = "surfel run SCENE [--steps N] -o OUT";
    const QStringList pos = parse(p, args, usage, 1);
    const QString output = requiredOutput(p, "OUT", usage);
    World w = load(pos[0]);
    applyThreads(w, p);
    const bool hasTimeline = !w.timeline().empty();
    if (!hasTimeline && !p.isSet("steps"))
        throw UsageError{pos[0] + ": the scene has no timeline; give --steps N to run it anyway"};
    if (hasTimeline && w.timelineDone() && !p.isSet("steps"))
        throw UsageError{pos[0] + ": the timeline has already been played to its end; give --steps N to run on"};
    const std::uint64_t left = hasTimeline ? w.timeline().end() + 1 - w.timelineClock() : 0;
    if (hasTimeline && !p.isSet("steps") && left > kLongestTimeline)
        throw UsageError{QString("%1: the timeline has %2 steps to play, more than the %3 that run plays unless asked; "
                                 "give --steps N to play its first N")
                             .arg(pos[0]).arg(left).arg(kLongestTimeline)};
    if (hasTimeline) w.setPlaying(true);
    const long long limit = p.isSet("steps") ? positiveInt(p, "steps", 1, 100'000'000) : -1;
    const int before = w.particles().size();
    const auto t0 = std::chrono::steady_clock::now();
    Progress progress("run", false);
    const RunReport run = runGuarded(w, limit, {}, progress.stepper(limit > 0 ? limit : (long long)left));
    progress.finish();
    if (run.failed) return diverged(pos[0], run);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out() << QString("%1 steps in %2 s (%3 steps/s); particles %4 -> %5 (%6 created, %7 removed); %8 connected components\n")
                 .arg(run.steps).arg(secs, 0, 'f', 2).arg(run.steps / std::max(secs, 1e-9), 0, 'f', 0).arg(before)
                 .arg(w.particles().size()).arg(w.createdCount()).arg(w.deletedCount())
                 .arg(connectedComponents(w.particles().p, 1.5 * w.params().r0));
    out() << stepLine(w, run) << "\n";
    save(w, output);
    out() << "wrote " << output << "\n";
    return 0;
}

int cmdRelax(const QStringList& args) {
    QCommandLineParser p;
    p.addOption({"steps", "Number of time steps.", "N", "100"});
    p.addOption({{"o", "output"}, "Scene file to write (default: none).", "OUT"});
    p.addOption({"threads", "Solver threads (default: all cores, or one while that measures faster).", "T"});
    const QString usage = "surfel relax SCENE --steps N [-o OUT] [--threads T]";
    const QStringList pos = parse(p, args, usage, 1);
    const int steps = positiveInt(p, "steps", 100, 100'000'000);
    if (p.isSet("output")) checkedOutput(p, "output");
    World w = load(pos[0]);
    applyThreads(w, p);
    const auto t0 = std::chrono::steady_clock::now();
    Progress progress("relax", false);
    const RunReport run = runGuarded(w, steps, {}, progress.stepper(steps));
    progress.finish();
    if (run.failed) return diverged(pos[0], run);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double potential = w.potentialEnergy(), kinetic = w.kineticEnergy();
    out() << QString("%1 particles, %2 steps in %3 s: %4 steps/s\n")
                 .arg(w.particles().size()).arg(steps).arg(secs, 0, 'f', 3).arg(steps / secs, 0, 'f', 1);
    out() << QString("energy %1 (potential %2, kinetic %3), max force %4\n")
                 .arg(potential + kinetic, 0, 'g', 10).arg(potential, 0, 'g', 10)
                 .arg(kinetic, 0, 'g', 6).arg(w.lastStep().maxForce, 0, 'g', 6);
    out() << stepLine(w, run) << "\n";
    if (p.isSet("output")) {
        save(w, p.value("output"));
        out() << "wrote " << p.value("output") << "\n";
    }
    return 0;
}

int cmdInfo(const QStringList& args) {
    QCommandLineParser p;
    p.addOption({"json", "Print one JSON object."});
    const QString usage = "surfel info SCENE|MESH [--json]";
    const QStringList pos = parse(p, args, usage, 1);
    if (!isScenePath(pos[0])) return infoMesh(pos[0], p.isSet("json"));
    World w = load(pos[0]);
    const ParticleSet& s = w.particles();
    int fixed = 0, unoriented = 0, asleep = 0, hot = 0;
    Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
    for (int i = 0; i < s.size(); ++i) {
        fixed += s.has(i, Fixed);
        unoriented += s.has(i, Unoriented);
        asleep += s.has(i, Asleep);
        hot += s.heat[i] > w.params().coldBelow;
        lo = i ? lo.cwiseMin(s.p[i]) : s.p[i];
        hi = i ? hi.cwiseMax(s.p[i]) : s.p[i];
    }
    const Params& prm = w.params();
    QJsonObject o{
        {"file", pos[0]},
        {"kind", "scene"},
        {"particles", s.size()},
        {"fixed", fixed},
        {"unoriented", unoriented},
        {"asleep", asleep},
        {"springs", int(w.springs().size())},
        {"solids", int(w.solids().size())},
        {"timeline_steps", double(w.timeline().empty() ? 0 : w.timeline().end() + 1)},
        {"timeline_clock", double(w.timelineClock())},
        {"connected_components", connectedComponents(s.p, 1.5 * w.params().r0)},
        {"hot", hot},
        {"spacing", toString(prm.spacing)},
        {"integrator", toString(prm.integrator)},
        {"bbox_min", QJsonArray{lo.x(), lo.y(), lo.z()}},
        {"bbox_max", QJsonArray{hi.x(), hi.y(), hi.z()}},
        {"mean_nearest_spacing", meanNearestSpacing(w)},
        {"potential_energy", w.potentialEnergy()},
        {"kinetic_energy", w.kineticEnergy()},
    };
    for (const ParamDef& d : paramTable())
        if (d.summary) o[d.key] = d.get(prm);
    addTopology(o, triangulate(w));
    o["particles_off_mesh"] = s.size() - o["vertices"].toInt();   // no face has them (a lump's second layer, a stray)
    print(o, p.isSet("json"));
    return 0;
}

}  // namespace surfel::app::cli
