// SPDX-License-Identifier: GPL-3.0-or-later
// The editor at scale: a sheet of 10,000 and 100,000 particles opened in the
// real main window, with sleeping off and on, drawn as points and as discs.
// For each mode it reports
//   - orbit: the frame time of the view turning around a paused scene (the
//     solver idle: what the renderer alone costs), median of the frames;
//   - stroke: a Stretch stroke dragged across the view for a few seconds
//     with the solver running, as a person drags it: the frames the view
//     drew per second and the solver's steps per second meanwhile.
// Needs an OpenGL 3.3 display: run it under a virtual X server,
//   xvfb-run -a -s "-screen 0 1366x768x24" bench_editor [--quick] [--particles N] [--csv FILE]
// --quick runs the 10,000-particle sheet only, --particles a sheet of about N.
#include "app/main_window.h"
#include "model/io/scene_file.h"
#include "model/scenes/generators.h"
#include "views/particle_view.h"

#include <QApplication>
#include <QElapsedTimer>
#include <QMouseEvent>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QTemporaryDir>
#include <QTimer>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <vector>

using namespace surfel;

namespace {

constexpr double kPull = 10;   // (r0) the stroke's pull, the same at every size

struct Figures {
    double openSeconds = 0;      ///< window built to the first frame of the scene
    double orbitFrameMs = 0;     ///< median frame of a paused orbit
    double runFps = 0;           ///< frames drawn a second with the solver running, no tool
    double runStepsPerS = 0;     ///< solver steps a second meanwhile
    double strokeFps = 0;        ///< frames drawn a second during the stroke
    double strokeStepsPerS = 0;  ///< solver steps a second during the stroke
    int particlesAfter = 0;
};

void sendMouse(QWidget* w, QEvent::Type type, QPointF at, Qt::MouseButton button, Qt::MouseButtons held) {
    QMouseEvent e(type, at, w->mapToGlobal(at), button, held, Qt::NoModifier);
    QApplication::sendEvent(w, &e);
}

/// Runs the event loop until `done` or `seconds` pass; false on the timeout.
bool waitFor(const std::function<bool()>& done, double seconds) {
    QElapsedTimer t;
    t.start();
    while (!done()) {
        if (t.elapsed() > seconds * 1e3) return false;
        QApplication::processEvents(QEventLoop::AllEvents, 2);
    }
    return true;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}

/// Orbits the paused scene: each frame turns the camera, asks for a paint
/// and runs the event loop until the view has drawn it (composed and
/// swapped to the display). The median of the frames' wall times.
double orbitFrameMs(app::MainWindow& window, views::ParticleView& view, int frames) {
    std::vector<double> ms;
    for (int f = 0; f < frames; ++f) {
        view.camera().yaw += 0.02;
        const std::uint64_t before = view.framesDrawn();
        QElapsedTimer t;
        t.start();
        window.view().refresh();
        if (!waitFor([&] { return view.framesDrawn() > before; }, 10)) break;
        ms.push_back(t.nsecsElapsed() * 1e-6);
    }
    return median(ms);
}

/// The solver running with no tool for `seconds`: frames and steps a second.
void run(app::MainWindow& window, views::ParticleView& view, double seconds, Figures& out) {
    model::SolverHost& host = window.document().host();
    if (!host.running()) window.action("sim.run")->trigger();
    const std::uint64_t frames0 = view.framesDrawn(), steps0 = host.steps();
    QElapsedTimer clock;
    clock.start();
    waitFor([&] { return clock.elapsed() >= seconds * 1e3; }, seconds + 1);
    const double elapsed = clock.nsecsElapsed() * 1e-9;
    out.runFps = double(view.framesDrawn() - frames0) / elapsed;
    out.runStepsPerS = double(host.steps() - steps0) / elapsed;
    window.action("sim.run")->trigger();   // paused again
}

/// A Stretch stroke from the sheet's middle up the view, pulling it kPull
/// spacings out of its plane (the tool's dragging plane holds the normal),
/// one mouse move every 30 ms for `seconds`, with the solver running.
void stroke(app::MainWindow& window, views::ParticleView& view, double seconds, Figures& out) {
    model::SolverHost& host = window.document().host();
    window.selectTool("stretch");
    if (!host.running()) window.action("sim.run")->trigger();
    // the same pull in spacings at every size: 10 r0 up from the sheet's middle
    const model::SnapshotPtr snap = host.snapshot();
    Eigen::AlignedBox3d box;
    for (const model::Vec3& p : snap->p) box.extend(p);
    const model::Vec3 a = view.camera().project(box.center()),
                      b = view.camera().project(box.center() + model::Vec3(0, 0, kPull));   // the sheets' r0 is 1
    const double dpr = view.devicePixelRatioF();
    const QPointF from(a.x() / dpr, a.y() / dpr), to(b.x() / dpr, b.y() / dpr);
    sendMouse(&view, QEvent::MouseButtonPress, from, Qt::LeftButton, Qt::LeftButton);
    const std::uint64_t frames0 = view.framesDrawn(), steps0 = host.steps();
    QElapsedTimer clock;
    clock.start();
    QTimer mover;
    mover.setInterval(30);
    QObject::connect(&mover, &QTimer::timeout, [&] {
        const double a = std::min(1.0, clock.elapsed() * 1e-3 / seconds);
        sendMouse(&view, QEvent::MouseMove, from + a * (to - from), Qt::NoButton, Qt::LeftButton);
    });
    mover.start();
    waitFor([&] { return clock.elapsed() >= seconds * 1e3; }, seconds + 1);
    mover.stop();
    const double elapsed = clock.nsecsElapsed() * 1e-9;
    out.strokeFps = double(view.framesDrawn() - frames0) / elapsed;
    out.strokeStepsPerS = double(host.steps() - steps0) / elapsed;
    sendMouse(&view, QEvent::MouseButtonRelease, to, Qt::LeftButton, Qt::NoButton);
    window.action("sim.run")->trigger();   // paused again
    window.document().sync();
    out.particlesAfter = window.document().host().snapshot()->size();
}

bool measure(const QString& path, render::RenderMode mode, double strokeSeconds, Figures& out) {
    QElapsedTimer open;
    open.start();
    app::MainWindow window(path);
    window.setAskBeforeClosing(false);
    window.resize(1366, 768);
    window.show();
    auto* view = dynamic_cast<views::ParticleView*>(&window.view());
    if (!view) return false;
    view->setMode(mode);
    if (!waitFor([&] { return view->framesDrawn() > 0; }, 60)) return false;
    out.openSeconds = open.nsecsElapsed() * 1e-9;
    if (window.document().host().running()) window.action("sim.run")->trigger();   // paused for the orbit
    view->camera().pitch = 0.6;
    window.view().frameAll();
    orbitFrameMs(window, *view, 3);   // warm up: buffers grow to the scene
    out.orbitFrameMs = orbitFrameMs(window, *view, 30);
    view->camera().pitch = 0.5;   // from above at a slant: a drag up the view lifts the sheet
    window.view().frameAll();
    run(window, *view, 3.0, out);
    stroke(window, *view, strokeSeconds, out);
    return true;
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<int> sizes{10000, 100000};
    std::string csvPath = "bench_editor.csv";
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--quick")) sizes = {10000};
        if (!std::strcmp(argv[i], "--particles") && i + 1 < argc) sizes = {std::atoi(argv[++i])};
        if (!std::strcmp(argv[i], "--csv") && i + 1 < argc) csvPath = argv[++i];
    }
    QApplication::setAttribute(Qt::AA_ShareOpenGLContexts);
    QSurfaceFormat::setDefaultFormat(views::viewFormat());
    QApplication app(argc, argv);
    QStandardPaths::setTestModeEnabled(true);   // leave the user's settings and recent files alone
    QString why;
    if (!views::openGlAvailable(&why)) {
        std::fprintf(stderr, "bench_editor: %s; run it under a virtual X server:\n"
                             "  xvfb-run -a -s \"-screen 0 1366x768x24\" bench_editor\n",
                     qPrintable(why));
        return 2;
    }
    QTemporaryDir dir;
    std::ofstream csv(csvPath);
    csv << "particles,sleeping,mode,open_s,orbit_frame_ms,run_fps,run_steps_per_s,stroke_fps,stroke_steps_per_s,particles_after\n";
    std::printf("window 1366x768; stroke: Stretch dragged for 4 s with the solver running\n");
    std::printf("%9s  %-8s %-6s %8s %14s %8s %11s %11s %14s %9s\n", "particles", "sleeping", "mode", "open s",
                "orbit frame ms", "run fps", "run steps/s", "stroke fps", "stroke steps/s", "after");
    for (int n : sizes) {
        // the generator's sheet as it is (sleeping off) and with sleeping on,
        // as the default scene has it: settled particles then cost nothing
        for (bool sleeping : {false, true}) {
            model::World w;
            model::scenes::byName("sheet", n, 1.0, w);
            model::Params p = w.params();
            p.sleeping = sleeping;
            w.setParams(p);
            const QString path = dir.filePath(QString("sheet-%1-%2.surfel").arg(n).arg(sleeping ? "sleeping" : "awake"));
            model::io::saveScene(w, path);
            for (render::RenderMode mode : {render::RenderMode::Points, render::RenderMode::Discs}) {
                Figures f;
                if (!measure(path, mode, 4.0, f)) {
                    std::fprintf(stderr, "bench_editor: the view drew no frame of %s\n", qPrintable(path));
                    return 1;
                }
                std::printf("%9d  %-8s %-6s %8.2f %14.1f %8.1f %11.1f %11.1f %14.1f %9d\n", w.particles().size(),
                            sleeping ? "on" : "off", render::toString(mode), f.openSeconds, f.orbitFrameMs, f.runFps,
                            f.runStepsPerS, f.strokeFps, f.strokeStepsPerS, f.particlesAfter);
                std::fflush(stdout);
                csv << w.particles().size() << "," << (sleeping ? "on" : "off") << "," << render::toString(mode) << ","
                    << f.openSeconds << "," << f.orbitFrameMs << "," << f.runFps << "," << f.runStepsPerS << ","
                    << f.strokeFps << "," << f.strokeStepsPerS << "," << f.particlesAfter << "\n";
            }
        }
    }
    std::printf("wrote %s\n", csvPath.c_str());
    return 0;
}
