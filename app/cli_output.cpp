// SPDX-License-Identifier: GPL-3.0-or-later
// The commands that write what other programs read: export, fit, render.
#include "cli_support.h"

#include "model/analysis.h"
#include "model/fit.h"
#include "model/io/mesh_io.h"
#include "model/io/safe_file.h"
#include "model/triangulate.h"
#include "views/render/osmesa_context.h"
#include "views/render/renderer.h"

#include <QBuffer>
#include <QImage>
#include <QJsonDocument>
#include <QJsonObject>
#include <cmath>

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

}  // namespace

int cmdExport(const QStringList& args) {
    QCommandLineParser p;
    p.addOption({{"o", "output"}, "Mesh file to write; the extension picks the format.", "MESH"});
    p.addOption({"format", "Force a format: objnomtl, ply, plyb, stl, stlb, gltf2, glb2, collada, 3mf.", "F"});
    p.addOption({"steps", "Relax this many steps first.", "N"});
    p.addOption({"heat-colours", "Colour vertices by heat (PLY, glTF, COLLADA)."});
    const QString usage = "surfel export SCENE -o MESH [--format F] [--steps N] [--heat-colours]";
    const QStringList pos = parse(p, args, usage, 1);
    const QString output = requiredOutput(p, "MESH", usage);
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

int cmdFit(const QStringList& args) {
    QCommandLineParser p;
    p.addOption({{"o", "output"}, "Mesh to write (any export format by extension), or a .surfel scene of the particles.", "MESH"});
    p.addOption({"open", "Fit an open surface: boundaries and holes wider than --max-gap stay."});
    p.addOption({"closed", "Fit a closed surface: gaps are grown over until they close."});
    p.addOption({"spacing", "Particle spacing r0 (default: from the points' density).", "R"});
    p.addOption({"max-gap", "Largest gap an open surface bridges (default: 5 r0).", "G"});
    p.addOption({"report", "Write the figures printed as JSON.", "REPORT"});
    p.addOption({"threads", "Solver threads (default: all cores, or one while that measures faster).", "T"});
    const QString usage = "surfel fit POINTS -o MESH [--open|--closed] [--spacing R] [--max-gap G] [--report REPORT.json]";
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
        {"topology", st.closed ? "closed" : "open"}, {"spacing", st.r0}, {"noise", st.noise}, {"max_gap", st.maxGap},
        {"particles", st.particles}, {"seeds", st.seeds}, {"grown", st.grown}, {"farthest_from_samples_r0", st.farthest},
        {"vertices", t.vertices}, {"faces", t.faces}, {"seconds", seconds}, {"peak_memory_mib", peakMemoryMiB()},
        {"mean_distance", d.mean / diag}, {"max_distance", d.max / diag}, {"components", t.components},
        {"boundary_loops", t.boundaryLoops}, {"genus", t.genus}, {"non_manifold_edges", t.nonManifoldEdges},
        {"non_manifold_vertices", t.nonManifoldVertices}, {"flipped_faces", t.flippedFaces}};
    out() << QString("read %1 points with columns %2 (%3)\n")
                 .arg(points.size()).arg(columns, fo.normals.empty() ? "normals estimated" : "normals as given");
    out() << QString("fitted %1 points (%2 surface, spacing %3, noise %16) in %4 s, peak memory %5 MiB\n"
                     "wrote %6: %7 vertices, %8 faces, %9 components, %10 boundary loops, genus %11, "
                     "%12 non-manifold edges, %13 flipped faces\n"
                     "distance from the points to the surface: mean %14, max %15 of the bounding-box diagonal\n")
                 .arg(st.samples).arg(st.closed ? "closed" : "open").arg(st.r0, 0, 'g', 4).arg(seconds, 0, 'f', 2)
                 .arg(peakMemoryMiB(), 0, 'f', 0).arg(output).arg(t.vertices).arg(t.faces).arg(t.components)
                 .arg(t.boundaryLoops).arg(t.genus).arg(t.nonManifoldEdges).arg(t.flippedFaces)
                 .arg(d.mean / diag, 0, 'e', 2).arg(d.max / diag, 0, 'e', 2).arg(st.noise, 0, 'g', 2);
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
    const QString usage = "surfel render SCENE -o out.png [--mode M] [--size WxH] [--steps N] [--camera YAW,PITCH[,ZOOM]] [--no-solids]";
    const QStringList pos = parse(p, args, usage, 1);
    const QString output = requiredOutput(p, "PNG", usage);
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

}  // namespace surfel::app::cli
