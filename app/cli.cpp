// SPDX-License-Identifier: GPL-3.0-or-later
#include "cli.h"

#include "model/io/mesh_io.h"
#include "model/io/scene_file.h"
#include "model/triangulate.h"
#include "model/analysis.h"
#include "model/fit.h"
#include "model/guarded_run.h"
#include "model/scenes/figures.h"
#include "model/scenes/generators.h"
#include "model/world.h"
#include "views/render/osmesa_context.h"
#include "views/render/renderer.h"

#include <QBuffer>
#include <QCommandLineParser>
#include <QCoreApplication>
#include <QImage>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTextStream>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <sys/resource.h>
#include <unistd.h>

namespace surfel::app {

using namespace surfel::model;

namespace {

constexpr int kBadInput = 2;
constexpr int kDiverged = 1;
/// `run` plays at most this many steps of a timeline unless --steps asks for
/// more: about three hours at the figures' speed, and no end for a timeline
/// whose length comes from a mistyped or hostile file.
constexpr std::uint64_t kLongestTimeline = 10'000'000;

/// Thrown for bad input; main turns it into one stderr line and exit 2.
struct UsageError {
    QString message;
};

/// Thrown when the simulation diverges beyond the guard: one line, exit 1.
struct Diverged {
    QString message;
};

QTextStream& out() {
    static QTextStream s(stdout);
    return s;
}

/// The one line a diverged run prints (relax and run write nothing then).
int diverged(const QString& scene, const RunReport& run) {
    std::fprintf(stderr, "surfel: %s: %s; nothing written\n", qPrintable(scene), run.error.c_str());
    return kDiverged;
}

/// The step the run took and its stability margin, in the scene's time unit.
QString stepLine(const World& w, const RunReport& run) {
    QString line = QString("dt %1 tau (scene %2").arg(run.dt, 0, 'g', 3).arg(w.params().dt, 0, 'g', 3);
    if (run.dt < w.params().dt) line += ", lowered to stay inside the stability limit";
    line += ")";
    if (run.margin > 0 && std::isfinite(run.margin)) line += QString(", stability margin %1x").arg(run.margin, 0, 'f', 1);
    if (run.rollbacks > 0) line += QString(", %1 rollbacks").arg(run.rollbacks);
    if (w.cappedSteps() > 0)
        line += QString(", particle creation capped in %1 steps (a step makes at most as many as the world holds)")
                    .arg(w.cappedSteps());
    return line;
}

/// `:default` and `:weld`, `:cut`, ... name the scenes embedded in the executable.
QString scenePath(const QString& arg) {
    if (arg.startsWith(':') && !arg.startsWith(":/")) return ":/scenes/" + arg.mid(1) + ".surfel";
    return arg;
}

World load(const QString& arg) {
    try {
        return io::loadScene(scenePath(arg));
    } catch (const io::SceneError& e) {
        throw UsageError{QString::fromStdString(e.what())};
    }
}

void save(const World& w, const QString& path) {
    try {
        io::saveScene(w, path);
    } catch (const io::SceneError& e) {
        throw UsageError{QString::fromStdString(e.what())};
    }
}

/// The output named by option `name`, checked before any work is done: its
/// folder exists and is writable, and nothing is there that may not be
/// replaced (a folder, a device, a FIFO, a read-only file).
QString checkedOutput(const QCommandLineParser& p, const QString& name) {
    const QString path = p.value(name);
    try {
        io::checkOutput(path);
    } catch (const io::FileError& e) {
        throw UsageError{QString::fromStdString(e.what())};
    }
    return path;
}

/// "relax: 1200 of 20000 steps (6%)" on stderr, redrawn twice a second, when
/// stderr is a terminal and the command's output is not machine-read.
class Progress {
public:
    Progress(QString what, bool quiet) : m_what(std::move(what)), m_on(!quiet && ::isatty(2)) {}
    ~Progress() { finish(); }
    /// Clears the line: the command's own report follows.
    void finish() {
        if (m_drawn) std::fputs("\r\033[K", stderr);
        m_drawn = false;
        m_on = false;
    }
    void show(const QString& text) {
        if (!m_on) return;
        const auto now = std::chrono::steady_clock::now();
        if (m_drawn && now - m_last < std::chrono::milliseconds(500)) return;
        m_last = now;
        m_drawn = true;
        std::fprintf(stderr, "\r\033[K%s: %s", qPrintable(m_what), qPrintable(text));
        std::fflush(stderr);
    }
    void steps(long long done, long long total) {
        if (total > 0) show(QString("%1 of %2 steps (%3%)").arg(done).arg(total).arg(100.0 * double(done) / double(total), 0, 'f', 0));
        else show(QString("%1 steps").arg(done));
    }
    std::function<void(long long)> stepper(long long total) {
        return [this, total](long long done) { steps(done, total); };
    }

private:
    QString m_what;
    bool m_on;
    bool m_drawn = false;
    std::chrono::steady_clock::time_point m_last;
};

QStringList parse(QCommandLineParser& p, const QStringList& args, const QString& usage, int positional) {
    p.addHelpOption();
    if (!p.parse(args)) throw UsageError{p.errorText()};
    if (p.isSet("help")) {
        // Qt's own first line names the executable's path and "[options]": ours says more
        const QString help = p.helpText();
        out() << "usage: " << usage << "\n\n" << help.mid(std::max<qsizetype>(0, help.indexOf("Options:")));
        out().flush();
        std::exit(0);
    }
    QStringList pos = p.positionalArguments();
    pos.removeFirst();   // the subcommand
    if (pos.size() != positional) throw UsageError{"usage: " + usage};
    return pos;
}

double positiveNumber(const QCommandLineParser& p, const QString& name, double fallback) {
    if (!p.isSet(name)) return fallback;
    bool ok = false;
    const double v = p.value(name).toDouble(&ok);
    if (!ok || !std::isfinite(v) || v <= 0)
        throw UsageError{QString("--%1 must be a positive number, got '%2'").arg(name, p.value(name))};
    return v;
}

int positiveInt(const QCommandLineParser& p, const QString& name, int fallback, int maxValue) {
    if (!p.isSet(name)) return fallback;
    bool ok = false;
    const long long v = p.value(name).toLongLong(&ok);
    if (!ok || v < 1 || v > maxValue)
        throw UsageError{QString("--%1 must be an integer in 1..%2, got '%3'").arg(name).arg(maxValue).arg(p.value(name))};
    return int(v);
}

QString figureList(const QString& sep) {
    QStringList names;
    for (const std::string& n : scenes::figureNames()) names << QString::fromStdString(n);
    return names.join(sep);
}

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
    if (!p.isSet("output")) throw UsageError{"missing -o SCENE; " + usage};
    const QString output = checkedOutput(p, "output");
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
    p.addOption({"threads", "Threads for the force pass (default: all cores).", "T"});
    const QString usage = "surfel run SCENE [--steps N] -o OUT";
    const QStringList pos = parse(p, args, usage, 1);
    if (!p.isSet("output")) throw UsageError{"missing -o OUT; " + usage};
    const QString output = checkedOutput(p, "output");
    World w = load(pos[0]);
    if (p.isSet("threads")) {
        Params prm = w.params();
        prm.threads = positiveInt(p, "threads", 1, 256);
        w.setParams(prm);
    }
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
    p.addOption({"threads", "Threads for the force pass (default: all cores).", "T"});
    const QString usage = "surfel relax SCENE --steps N [-o OUT] [--threads T]";
    const QStringList pos = parse(p, args, usage, 1);
    const int steps = positiveInt(p, "steps", 100, 100'000'000);
    if (p.isSet("output")) checkedOutput(p, "output");
    World w = load(pos[0]);
    if (p.isSet("threads")) {
        Params prm = w.params();
        prm.threads = positiveInt(p, "threads", 1, 256);
        w.setParams(prm);
    }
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

/// Relaxes for --steps before an export or a render; a run that diverges
/// is bad input to them (nothing is written).
void relaxFor(World& w, const QCommandLineParser& p, const QString& name) {
    if (!p.isSet("steps")) return;
    const int steps = positiveInt(p, "steps", 1, 100'000'000);
    Progress progress("relax", false);
    const RunReport run = runGuarded(w, steps, {}, progress.stepper(steps));
    progress.finish();
    if (run.failed) throw Diverged{name + ": " + QString::fromStdString(run.error) + "; nothing written"};
}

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
        m = path.endsWith(".xyz", Qt::CaseInsensitive) || path.endsWith(".txt", Qt::CaseInsensitive) ? io::importPoints(path)
                                                                                                   : io::importMesh(path);
    } catch (const io::MeshError& e) {
        throw UsageError{QString::fromStdString(e.what())};
    }
    QJsonObject o{{"file", path}, {"kind", "mesh"}};
    addTopology(o, m);
    o["vertices"] = int(m.vertices.size());
    print(o, json);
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
        {"r0", prm.r0},
        {"spacing", toString(prm.spacing)},
        {"integrator", toString(prm.integrator)},
        {"dt", prm.dt},
        {"alpha_lj", prm.alphaLJ},
        {"alpha_p", prm.alphaP},
        {"alpha_n", prm.alphaN},
        {"alpha_c", prm.alphaC},
        {"psi_a", prm.psiA},
        {"psi_b", prm.psiB},
        {"cutoff", prm.cutoff},
        {"bbox_min", QJsonArray{lo.x(), lo.y(), lo.z()}},
        {"bbox_max", QJsonArray{hi.x(), hi.y(), hi.z()}},
        {"mean_nearest_spacing", meanNearestSpacing(w)},
        {"potential_energy", w.potentialEnergy()},
        {"kinetic_energy", w.kineticEnergy()},
    };
    addTopology(o, triangulate(w));
    print(o, p.isSet("json"));
    return 0;
}

int cmdExport(const QStringList& args) {
    QCommandLineParser p;
    p.addOption({{"o", "output"}, "Mesh file to write; the extension picks the format.", "MESH"});
    p.addOption({"format", "Force a format: objnomtl, ply, plyb, stl, stlb, gltf2, glb2, collada, 3mf.", "F"});
    p.addOption({"steps", "Relax this many steps first.", "N"});
    p.addOption({"heat-colours", "Colour vertices by heat (PLY, glTF, COLLADA)."});
    const QString usage = "surfel export SCENE -o MESH [--format F] [--steps N] [--heat-colours]";
    const QStringList pos = parse(p, args, usage, 1);
    if (!p.isSet("output")) throw UsageError{"missing -o MESH; " + usage};
    const QString output = checkedOutput(p, "output");
    if (!p.isSet("format") && !io::formatForPath(output))
        throw UsageError{output + ": unknown mesh extension (use .obj, .ply, .stl, .gltf, .glb, .dae or .3mf)"};
    World w = load(pos[0]);
    relaxFor(w, p, pos[0]);
    Mesh m = triangulate(w);
    if (p.isSet("heat-colours"))
        for (double h : w.particles().heat) {
            const float t = float(std::clamp(h, 0.0, 1.0));   // cold blue to hot red
            m.colours.push_back((1 - t) * Eigen::Vector3f(0.45f, 0.65f, 0.9f) + t * Eigen::Vector3f(0.95f, 0.15f, 0.1f));
        }
    try {
        io::exportMesh(m, p.value("output"), p.value("format"));
    } catch (const io::MeshError& e) {
        throw UsageError{QString::fromStdString(e.what())};
    }
    const TopologyReport t = analyze(m);
    out() << QString("wrote %1: %2 vertices, %3 faces, %4 components, genus %5, %6 boundary loops\n")
                 .arg(p.value("output")).arg(t.vertices).arg(t.faces).arg(t.components).arg(t.genus)
                 .arg(t.boundaryLoops);
    return 0;
}

/// Peak resident memory of this process so far, in MiB.
double peakMemoryMiB() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_maxrss) / 1024.0;   // Linux reports KiB
}

int cmdFit(const QStringList& args) {
    QCommandLineParser p;
    p.addOption({{"o", "output"}, "Mesh to write (any export format by extension), or a .surfel scene of the particles.", "MESH"});
    p.addOption({"open", "Fit an open surface: boundaries and holes wider than --max-gap stay."});
    p.addOption({"closed", "Fit a closed surface: gaps are grown over until they close."});
    p.addOption({"spacing", "Particle spacing r0 (default: from the points' density).", "R"});
    p.addOption({"max-gap", "Largest gap an open surface bridges (default: 5 r0).", "G"});
    p.addOption({"report", "Write the figures printed as JSON.", "REPORT"});
    p.addOption({"threads", "Solver threads (default: all cores).", "T"});
    const QString usage = "surfel fit POINTS -o MESH [--open|--closed] [--spacing R] [--max-gap G] [--report REPORT.json]";
    const QStringList pos = parse(p, args, usage, 1);
    if (!p.isSet("output")) throw UsageError{"missing -o MESH; " + usage};
    if (p.isSet("open") && p.isSet("closed")) throw UsageError{"--open and --closed exclude each other"};
    const QString output = checkedOutput(p, "output");
    if (!output.endsWith(".surfel") && !io::formatForPath(output))
        throw UsageError{output + ": unknown mesh format (use .obj, .ply, .stl, .gltf, .glb, .dae, .3mf or .surfel)"};
    if (p.isSet("report")) checkedOutput(p, "report");
    FitOptions fo;
    fo.topology = p.isSet("open") ? FitTopology::Open : p.isSet("closed") ? FitTopology::Closed : FitTopology::Auto;
    fo.spacing = positiveNumber(p, "spacing", 0);
    fo.maxGap = positiveNumber(p, "max-gap", 0);
    fo.threads = positiveInt(p, "threads", 0, 256);

    const auto start = std::chrono::steady_clock::now();
    std::vector<Vec3> points;
    QString columns;
    try {
        const Mesh read = io::importPoints(pos[0]);
        points.assign(read.vertices.begin(), read.vertices.end());
        fo.normals.assign(read.normals.begin(), read.normals.end());   // a scan's own normals are used as given
        columns = io::pointColumns(read);
    } catch (const io::MeshError& e) {
        throw UsageError{QString::fromStdString(e.what())};
    }
    Progress progress("fit", false);
    fo.progress = [&progress](const std::string& stage, double fraction) {
        progress.show(QString("%1 (%2%)").arg(QString::fromStdString(stage)).arg(100 * fraction, 0, 'f', 0));
        return true;
    };
    FitResult r;
    try {
        r = fit(points, fo);
        progress.finish();
    } catch (const FitError& e) {
        throw UsageError{pos[0] + ": " + QString::fromStdString(e.what())};
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    try {
        if (output.endsWith(".surfel")) save(r.world, output);
        else io::exportMesh(r.mesh, output);
    } catch (const io::MeshError& e) {
        throw UsageError{QString::fromStdString(e.what())};
    }
    Eigen::AlignedBox3d box;
    for (const Vec3& x : points) box.extend(x);
    const double diag = box.diagonal().norm();
    const MeshDistance d = distanceToMesh(points, r.mesh);
    const TopologyReport& t = r.topology;
    const FitStats& st = r.stats;
    const QJsonObject report{
        {"input", pos[0]}, {"output", output}, {"columns", columns}, {"normals_given", !fo.normals.empty()}, {"input_points", st.samples}, {"distinct_points", st.distinctSamples},
        {"topology", st.closed ? "closed" : "open"}, {"spacing", st.r0}, {"max_gap", st.maxGap},
        {"particles", st.particles}, {"seeds", st.seeds}, {"grown", st.grown}, {"farthest_from_samples_r0", st.farthest},
        {"vertices", t.vertices}, {"faces", t.faces}, {"seconds", seconds}, {"peak_memory_mib", peakMemoryMiB()},
        {"mean_distance", d.mean / diag}, {"max_distance", d.max / diag}, {"components", t.components},
        {"boundary_loops", t.boundaryLoops}, {"genus", t.genus}, {"non_manifold_edges", t.nonManifoldEdges},
        {"non_manifold_vertices", t.nonManifoldVertices}, {"flipped_faces", t.flippedFaces}};
    out() << QString("read %1 points with columns %2 (%3)\n")
                 .arg(points.size()).arg(columns, fo.normals.empty() ? "normals estimated" : "normals as given");
    out() << QString("fitted %1 points (%2 surface, spacing %3) in %4 s, peak memory %5 MiB\n"
                     "wrote %6: %7 vertices, %8 faces, %9 components, %10 boundary loops, genus %11, "
                     "%12 non-manifold edges, %13 flipped faces\n"
                     "distance from the points to the surface: mean %14, max %15 of the bounding-box diagonal\n")
                 .arg(st.samples).arg(st.closed ? "closed" : "open").arg(st.r0, 0, 'g', 4).arg(seconds, 0, 'f', 2)
                 .arg(peakMemoryMiB(), 0, 'f', 0).arg(output).arg(t.vertices).arg(t.faces).arg(t.components)
                 .arg(t.boundaryLoops).arg(t.genus).arg(t.nonManifoldEdges).arg(t.flippedFaces)
                 .arg(d.mean / diag, 0, 'e', 2).arg(d.max / diag, 0, 'e', 2);
    if (p.isSet("report")) io::writeFileAtomically(p.value("report"), QJsonDocument(report).toJson());
    return 0;
}

/// Parses "WxH".
void parseSize(const QString& text, int& w, int& h) {
    const QStringList parts = text.toLower().split('x');
    bool okW = false, okH = false;
    if (parts.size() == 2) {
        w = parts[0].toInt(&okW);
        h = parts[1].toInt(&okH);
    }
    if (!okW || !okH || w < 1 || h < 1 || w > 8192 || h > 8192)
        throw UsageError{QString("--size must be WxH with 1..8192 pixels, got '%1'").arg(text)};
}

/// Frames the particles, then applies "--camera yaw,pitch[,zoom]" (degrees,
/// zoom multiplies the framing distance).
views::Camera cameraFor(const ParticleSet& s, int w, int h, const QString& spec) {
    views::Camera cam;
    cam.width = w;
    cam.height = h;
    Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
    for (int i = 0; i < s.size(); ++i) {
        lo = i ? lo.cwiseMin(s.p[i]) : s.p[i];
        hi = i ? hi.cwiseMax(s.p[i]) : s.p[i];
    }
    cam.frame(lo, hi);
    if (spec.isEmpty()) return cam;
    const QStringList parts = spec.split(',');
    bool ok = parts.size() == 2 || parts.size() == 3;
    double v[3] = {0, 0, 1};
    for (int k = 0; ok && k < parts.size(); ++k) {
        v[k] = parts[k].toDouble(&ok);
        ok = ok && std::isfinite(v[k]);
    }
    if (!ok || v[2] <= 0) throw UsageError{QString("--camera must be yaw,pitch[,zoom] in degrees, got '%1'").arg(spec)};
    cam.yaw = v[0] * M_PI / 180;
    cam.pitch = std::clamp(v[1], -89.0, 89.0) * M_PI / 180;
    cam.zoom(v[2]);
    return cam;
}

int cmdRender(const QStringList& args) {
    QCommandLineParser p;
    p.addOption({{"o", "output"}, "PNG file to write.", "PNG"});
    p.addOption({"mode", "points, axes, discs, wireframe, flat or smooth.", "MODE", "smooth"});
    p.addOption({"size", "Image size.", "WxH", "800x600"});
    p.addOption({"steps", "Relax this many steps first.", "N"});
    p.addOption({"camera", "Orbit angles in degrees and a zoom factor.", "YAW,PITCH[,ZOOM]"});
    p.addOption({"no-solids", "Leave the solids (tools) out of the picture."});
    const QString usage = "surfel render SCENE -o out.png [--mode M] [--size WxH] [--steps N] [--camera YAW,PITCH[,ZOOM]] [--no-solids]";
    const QStringList pos = parse(p, args, usage, 1);
    if (!p.isSet("output")) throw UsageError{"missing -o PNG; " + usage};
    const QString output = checkedOutput(p, "output");
    render::RenderMode mode;
    if (!render::parseRenderMode(p.value("mode").toStdString(), mode))
        throw UsageError{QString("unknown --mode '%1' (points, axes, discs, wireframe, flat, smooth)").arg(p.value("mode"))};
    int w = 0, h = 0;
    parseSize(p.value("size"), w, h);
    World world = load(pos[0]);
    views::Camera cam = cameraFor(world.particles(), w, h, p.value("camera"));   // a bad --camera fails before the steps
    relaxFor(world, p, pos[0]);
    const ParticleSet& s = world.particles();
    cam = cameraFor(s, w, h, p.value("camera"));
    Mesh mesh;
    if (render::needsMesh(mode)) mesh = triangulate(world);
    std::vector<float> heat;
    render::RenderScene scene = render::sceneOf(s, world.params().r0, &mesh, heat);
    const std::vector<Mesh> solids = render::solidOutlines(world.solids(), world.params().r0);
    if (!p.isSet("no-solids")) scene.solids = &solids;
    std::vector<std::uint8_t> rgba;
    std::string error;
    if (!render::renderOffscreen(scene, cam, mode, rgba, &error)) {
        std::fprintf(stderr, "surfel: headless rendering failed: %s\n", error.c_str());
        return 1;
    }
    const QImage image(rgba.data(), w, h, 4 * w, QImage::Format_RGBA8888);
    // encoded in memory, then staged: a full disk gives its reason in one line
    QByteArray png;
    QBuffer buffer(&png);
    buffer.open(QIODevice::WriteOnly);
    if (!image.save(&buffer, "PNG")) throw UsageError{output + ": cannot encode the image as PNG"};
    io::writeFileAtomically(output, png);
    out() << "wrote " << output << " (" << w << "x" << h << ", " << render::toString(mode) << ")\n";
    return 0;
}

}  // namespace

namespace {

struct Command {
    const char* name;
    int (*run)(const QStringList&);
};

/// The one list of subcommands: main decides by it whether a word is a
/// command or a scene to open in the editor.
const std::vector<Command>& commands() {
    static const std::vector<Command> list = {
        {"new", cmdNew},       {"relax", cmdRelax}, {"run", cmdRun},       {"info", cmdInfo},
        {"export", cmdExport}, {"fit", cmdFit},     {"render", cmdRender},
    };
    return list;
}

}  // namespace

bool isCommandWord(const QString& word) {
    if (word == "--help" || word == "-h" || word == "--version" || word == "-v") return true;
    for (const Command& c : commands())
        if (word == c.name) return true;
    return false;
}

int runCli(const QStringList& args) {
    io::installSignalCleanup();   // Ctrl-C mid-write leaves no staging files
    const QString usage =
        "usage: surfel [SCENE]          open the editor (on the embedded default scene without SCENE)\n"
        "       surfel <command> ...    headless:\n"
        "  new sheet|sphere|cylinder|torus [--count N] [--r0 R] [--noise A] -o SCENE\n"
        "  new " + figureList("|") + " -o SCENE      (the paper's figure scenes)\n"
        "  relax SCENE --steps N [-o OUT] [--threads T]\n"
        "  run SCENE [--steps N] -o OUT   play the scene's timeline to its end\n"
        "  info SCENE|MESH [--json]\n"
        "  export SCENE -o MESH [--format F] [--steps N] [--heat-colours]\n"
        "  fit POINTS -o MESH|SCENE [--open|--closed] [--spacing R] [--max-gap G] [--report REPORT.json]\n"
        "  render SCENE -o out.png [--mode points|axes|discs|wireframe|flat|smooth] [--size WxH]\n"
        "         [--steps N] [--camera YAW,PITCH[,ZOOM]] [--no-solids]\n"
        "SCENE may be ':default' or a figure scene embedded in surfel: ':" + figureList("', ':") + "'.\n"
        "surfel COMMAND --help describes a command; surfel --version prints the version.\n";
    if (args.size() < 2 || args[1] == "--help" || args[1] == "-h") {
        (args.size() < 2 ? std::fputs(qPrintable(usage), stderr) : std::fputs(qPrintable(usage), stdout));
        return args.size() < 2 ? kBadInput : 0;
    }
    if (args[1] == "--version" || args[1] == "-v") {
        out() << "surfel " << QCoreApplication::applicationVersion() << "\n";
        return 0;
    }
    try {
        for (const Command& c : commands())
            if (args[1] == c.name) return c.run(args);
        throw UsageError{QString("'%1' is neither a command nor a scene file; run 'surfel --help'").arg(args[1])};
    } catch (const UsageError& e) {
        std::fprintf(stderr, "surfel: %s\n", qPrintable(e.message));
        return kBadInput;
    } catch (const Diverged& e) {
        std::fprintf(stderr, "surfel: %s\n", qPrintable(e.message));
        return kDiverged;
    } catch (const io::FileError& e) {   // a write that failed after the work (disk full): nothing is left half-written
        std::fprintf(stderr, "surfel: %s\n", e.what());
        return kBadInput;
    }
}

}  // namespace surfel::app
