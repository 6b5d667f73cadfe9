// SPDX-License-Identifier: GPL-3.0-or-later
// The commands that write what other programs read: export, fit, render.
#include "cli_support.h"

#include "model/analysis.h"
#include "model/fit.h"
#include "model/guarded_run.h"
#include "model/io/mesh_io.h"
#include "model/io/safe_file.h"
#include "model/subdivide.h"
#include "model/triangulate.h"
#include "views/render/osmesa_context.h"
#include "views/render/renderer.h"

#include <QBuffer>
#include <QImage>
#include <QJsonDocument>
#include <QJsonObject>
#include <cmath>
#include <cstring>
#include <optional>

namespace surfel::app::cli {

using namespace surfel::model;

namespace {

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

/// The box around the particles (a point at the origin when there are none).
Eigen::AlignedBox3d boxOf(const ParticleSet& s) {
    Eigen::AlignedBox3d box(Vec3::Zero(), Vec3::Zero());
    for (int i = 0; i < s.size(); ++i) i ? box.extend(s.p[i]) : box = Eigen::AlignedBox3d(s.p[i], s.p[i]);
    return box;
}

/// Frames the box, then applies "--camera yaw,pitch[,zoom]" (degrees,
/// zoom multiplies the framing distance).
views::Camera cameraFor(const Eigen::AlignedBox3d& box, int w, int h, const QString& spec) {
    views::Camera cam;
    cam.width = w;
    cam.height = h;
    cam.frame(box.min(), box.max());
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

/// What one picture of a sequence shows.
struct Frame {
    ParticleSet particles;
    Mesh mesh;                  ///< for the mesh modes
    std::vector<Mesh> solids;   ///< outlines
    long long step = 0;         ///< steps played before it
};

Frame frameOf(const World& w, render::RenderMode mode, long long step) {
    return {w.particles(), render::needsMesh(mode) ? triangulate(w) : Mesh{}, render::solidOutlines(w.solids(), w.params().r0),
            step};
}

/// --sequence N: plays the scene's timeline (or --steps N steps of it, or of
/// a scene without one) and keeps N frames evenly spaced from start to end.
std::vector<Frame> playFrames(World& w, const QCommandLineParser& p, const QString& name, render::RenderMode mode) {
    const int count = positiveInt(p, "sequence", 4, 8);
    if (count < 2) throw UsageError{"--sequence needs at least 2 frames"};
    const bool timeline = !w.timeline().empty() && !w.timelineDone();
    if (!timeline && !p.isSet("steps"))
        throw UsageError{name + ": the scene has no timeline left to play; give --steps N to spread the frames over N steps"};
    const long long total = p.isSet("steps") ? positiveInt(p, "steps", 1, 100'000'000)
                                             : (long long)(w.timeline().end() + 1 - w.timelineClock());
    if (total > 100'000'000) throw UsageError{name + ": the timeline is too long for a sequence; give --steps N"};
    if (timeline) w.setPlaying(true);
    std::vector<Frame> frames{frameOf(w, mode, 0)};
    long long done = 0;
    for (int k = 1; k < count; ++k) {
        const long long target = std::llround(double(k) * double(total) / double(count - 1));
        const RunReport run = runGuarded(w, target - done);
        if (run.failed) throw Diverged{name + ": " + QString::fromStdString(run.error) + "; nothing written"};
        done = target;
        frames.push_back(frameOf(w, mode, done));
    }
    return frames;
}

}  // namespace

namespace {

/// What `export` makes of the surface besides triangulating it.
struct ExportChoices {
    bool heatColours = false;
    std::optional<Subdivision> subdivision;
    double scale = 1;
};

/// The export options, read and checked before any work is done.
ExportChoices exportChoices(const QCommandLineParser& p) {
    ExportChoices c;
    c.heatColours = p.isSet("heat-colours");
    if (p.isSet("subdivide")) {
        const QString scheme = p.value("subdivide");
        if (scheme != "discs" && scheme != "loop")
            throw UsageError{"--subdivide: '" + scheme + "' is not a scheme (use discs or loop)"};
        c.subdivision = scheme == "loop" ? Subdivision::Loop : Subdivision::Discs;
    }
    c.scale = positiveNumber(p, "scale", 1);
    return c;
}

/// The triangulated surface as exported: coloured by heat, subdivided and
/// scaled as chosen.
Mesh exportedMesh(const World& w, const ExportChoices& c) {
    Mesh m = triangulate(w);
    if (c.heatColours)
        for (double h : w.particles().heat) {
            const float t = float(std::clamp(h, 0.0, 1.0));   // cold blue to hot red
            m.colours.push_back((1 - t) * Eigen::Vector3f(0.45f, 0.65f, 0.9f) + t * Eigen::Vector3f(0.95f, 0.15f, 0.1f));
        }
    if (c.subdivision) {
        std::vector<char> sharp(w.particles().size());
        for (int i = 0; i < w.particles().size(); ++i) sharp[i] = w.particles().has(i, ParticleFlag::Unoriented);
        m = subdivide(m, *c.subdivision, sharp);
    }
    for (Vec3& v : m.vertices) {
        v *= c.scale;
        if (!v.allFinite()) throw UsageError{QString("--scale %1 takes the model past the range of numbers").arg(c.scale)};
    }
    return m;
}

}  // namespace

int cmdExport(const QStringList& args) {
    QCommandLineParser p;
    p.addOption({{"o", "output"}, "Mesh file to write; the extension picks the format.", "MESH"});
    p.addOption({"format", "Force a format: objnomtl, ply, plyb, stl, stlb, gltf2, glb2, collada, 3mf.", "F"});
    p.addOption({"steps", "Relax this many steps first.", "N"});
    p.addOption({"heat-colours", "Colour vertices by heat (PLY, glTF, COLLADA)."});
    p.addOption({"subdivide", "One level of subdivision: discs (through the particles, tangent to their discs) or "
                              "loop (Loop's, smoother, a little inside).", "SCHEME"});
    p.addOption({"scale", "Multiply coordinates by S (scene units to the file's: glTF's are metres, 3MF's "
                          "millimetres).", "S"});
    const QString usage =
        "surfel export SCENE -o MESH [--format F] [--steps N] [--heat-colours] [--subdivide discs|loop] [--scale S]";
    const QStringList pos = parse(p, args, usage, 1);
    const QString output = requiredOutput(p, "MESH", usage);
    if (!p.isSet("format") && !io::formatForPath(output))
        throw UsageError{output + ": unknown mesh extension (use .obj, .ply, .stl, .gltf, .glb, .dae or .3mf)"};
    const ExportChoices choices = exportChoices(p);
    World w = load(pos[0]);
    relaxFor(w, p, pos[0]);
    const Mesh m = exportedMesh(w, choices);
    try {
        io::exportMesh(m, p.value("output"), p.value("format"));
    } catch (const io::MeshError& e) {
        throw UsageError{QString::fromStdString(e.what())};
    }
    const TopologyReport t = analyze(m);
    // the particles no face has: a lump's second layer (see dropLayers), a stray
    const int off = int(m.vertices.size()) - t.vertices;
    out() << QString("wrote %1: %2 vertices, %3 faces, %4 components, genus %5, %6 boundary loops%7\n")
                 .arg(p.value("output")).arg(t.vertices).arg(t.faces).arg(t.components).arg(t.genus)
                 .arg(t.boundaryLoops)
                 .arg(off > 0 ? QString("; %1 particle(s) off the mesh, standing on the surface or alone").arg(off) : QString());
    return 0;
}

int cmdFit(const QStringList& args) {
    QCommandLineParser p;
    p.addOption({{"o", "output"}, "Mesh to write (any export format by extension), or a .surfel scene of the particles.", "MESH"});
    p.addOption({"open", "Fit an open surface: boundaries and holes wider than --max-gap stay."});
    p.addOption({"closed", "Fit a closed surface: gaps are grown over until they close."});
    p.addOption({"spacing", "Particle spacing r0 (default: from the points' density).", "R"});
    p.addOption({"max-gap", "Largest gap an open surface bridges (default: 5 r0).", "G"});
    p.addOption({"report", "Write the figures printed as JSON.", "REPORT"});
    p.addOption({"threads", "Solver threads (default: all cores, or one while that measures faster).", "T"});
    p.addOption({"paper", "The paper's method: a fixed particle at every point, the surface potentials on, "
                          "the growing rule (closed) or the stretching rule (open); for comparison."});
    const QString usage = "surfel fit POINTS -o MESH [--open|--closed] [--spacing R] [--max-gap G] [--paper] [--report REPORT.json]";
    const QStringList pos = parse(p, args, usage, 1);
    const QString output = requiredOutput(p, "MESH", usage);
    if (p.isSet("open") && p.isSet("closed")) throw UsageError{"--open and --closed exclude each other"};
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
        r = p.isSet("paper") ? fitPaper(points, fo) : fit(points, fo);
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
        {"input", pos[0]}, {"output", output}, {"method", p.isSet("paper") ? "paper" : "surfel"}, {"columns", columns}, {"normals_given", !fo.normals.empty()}, {"input_points", st.samples}, {"distinct_points", st.distinctSamples},
        {"topology", st.closed ? "closed" : "open"}, {"spacing", st.r0}, {"noise", st.noise}, {"max_gap", st.maxGap},
        {"particles", st.particles}, {"seeds", st.seeds}, {"grown", st.grown}, {"strays_removed", st.strays}, {"islands_removed", st.islands}, {"crowded_removed", st.crowded}, {"normals_turned", st.normalsTurned}, {"farthest_from_samples_r0", st.farthest},
        {"vertices", t.vertices}, {"faces", t.faces}, {"seconds", seconds}, {"peak_memory_mib", peakMemoryMiB()},
        {"mean_distance", d.mean / diag}, {"max_distance", d.max / diag}, {"components", t.components},
        {"boundary_loops", t.boundaryLoops}, {"genus", t.genus}, {"non_manifold_edges", t.nonManifoldEdges},
        {"non_manifold_vertices", t.nonManifoldVertices}, {"flipped_faces", t.flippedFaces}};
    out() << QString("read %1 points with columns %2 (%3)\n")
                 .arg(points.size())
                 .arg(columns, fo.normals.empty() ? "normals estimated"
                               : st.normalsTurned ? QString("normals as given, %1 of them turned over: the file's signs "
                                                            "are not consistent").arg(st.normalsTurned)
                                                  : "normals as given");
    out() << QString("fitted %1 points (%2 surface, spacing %3, noise %16%17) in %4 s, peak memory %5 MiB\n"
                     "wrote %6: %7 vertices, %8 faces, %9 components, %10 boundary loops, genus %11, "
                     "%12 non-manifold edges, %13 flipped faces\n"
                     "distance from the points to the surface: mean %14, max %15 of the bounding-box diagonal\n")
                 .arg(st.samples).arg(st.closed ? "closed" : "open").arg(st.r0, 0, 'g', 4).arg(seconds, 0, 'f', 2)
                 .arg(peakMemoryMiB(), 0, 'f', 0).arg(output).arg(t.vertices).arg(t.faces).arg(t.components)
                 .arg(t.boundaryLoops).arg(t.genus).arg(t.nonManifoldEdges).arg(t.flippedFaces)
                 .arg(d.mean / diag, 0, 'e', 2).arg(d.max / diag, 0, 'e', 2).arg(st.noise, 0, 'g', 2)
                 .arg(p.isSet("paper") ? ", the paper's method" : "");
    if (p.isSet("report")) io::writeFileAtomically(p.value("report"), QJsonDocument(report).toJson());
    return 0;
}

int cmdRender(const QStringList& args) {
    QCommandLineParser p;
    p.addOption({{"o", "output"}, "PNG file to write.", "PNG"});
    p.addOption({"mode", "points, axes, discs, wireframe, flat or smooth.", "MODE", "smooth"});
    p.addOption({"size", "Image size.", "WxH", "800x600"});
    p.addOption({"steps", "Relax this many steps first.", "N"});
    p.addOption({"camera", "Orbit angles in degrees and a zoom factor.", "YAW,PITCH[,ZOOM]"});
    p.addOption({"no-solids", "Leave the solids (tools) out of the picture."});
    p.addOption({"sequence", "N frames (2 to 8) side by side, evenly spaced from the scene as it is to the end of "
                             "its timeline, or over --steps N steps of it.", "N"});
    const QString usage = "surfel render SCENE -o out.png [--mode M] [--size WxH] [--steps N] [--camera YAW,PITCH[,ZOOM]] "
                          "[--no-solids] [--sequence N]";
    const QStringList pos = parse(p, args, usage, 1);
    const QString output = requiredOutput(p, "PNG", usage);
    render::RenderMode mode;
    if (!render::parseRenderMode(p.value("mode").toStdString(), mode))
        throw UsageError{QString("unknown --mode '%1' (points, axes, discs, wireframe, flat, smooth)").arg(p.value("mode"))};
    int w = 0, h = 0;
    parseSize(p.value("size"), w, h);
    World world = load(pos[0]);
    (void)cameraFor(boxOf(world.particles()), w, h, p.value("camera"));   // a bad --camera fails before the steps
    std::vector<Frame> frames;
    if (p.isSet("sequence")) {
        frames = playFrames(world, p, pos[0], mode);
    } else {
        relaxFor(world, p, pos[0]);
        frames.push_back(frameOf(world, mode, 0));
    }
    // one camera for every frame: the sequence's motion shows, not the framing's
    Eigen::AlignedBox3d box = boxOf(frames.front().particles);
    for (const Frame& f : frames) box.extend(boxOf(f.particles));
    const views::Camera cam = cameraFor(box, w, h, p.value("camera"));
    QImage strip(w * int(frames.size()), h, QImage::Format_RGBA8888);
    const double r0 = world.params().r0;
    for (std::size_t k = 0; k < frames.size(); ++k) {
        const Frame& f = frames[k];
        std::vector<float> heat;
        render::RenderScene scene = render::sceneOf(f.particles, r0, &f.mesh, heat);
        if (!p.isSet("no-solids")) scene.solids = &f.solids;
        std::vector<std::uint8_t> rgba;
        std::string error;
        if (!render::renderOffscreen(scene, cam, mode, rgba, &error)) {
            std::fprintf(stderr, "surfel: headless rendering failed: %s\n", error.c_str());
            return 1;
        }
        for (int y = 0; y < h; ++y)   // frames side by side, left to right in time
            std::memcpy(strip.scanLine(y) + 4 * w * k, rgba.data() + std::size_t(4 * w) * y, std::size_t(4 * w));
    }
    // encoded in memory, then staged: a full disk gives its reason in one line
    QByteArray png;
    QBuffer buffer(&png);
    buffer.open(QIODevice::WriteOnly);
    if (!strip.save(&buffer, "PNG")) throw UsageError{output + ": cannot encode the image as PNG"};
    io::writeFileAtomically(output, png);
    out() << "wrote " << output << " (" << strip.width() << "x" << h << ", " << render::toString(mode);
    if (frames.size() > 1) {
        QStringList steps;
        for (const Frame& f : frames) steps << QString::number(f.step);
        out() << ", " << frames.size() << " frames at steps " << steps.join(", ");
    }
    out() << ")\n";
    return 0;
}

}  // namespace surfel::app::cli
