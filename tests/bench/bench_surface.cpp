// SPDX-License-Identifier: GPL-3.0-or-later
// Surface throughput: triangulation time and headless render time (OSMesa,
// llvmpipe) per mode for spheres of 1k, 10k and 100k particles. Median of
// three runs each.
//
// usage: bench_surface [--quick] [--csv FILE]
#include "model/scenes/generators.h"
#include "model/triangulate.h"
#include "views/render/osmesa_context.h"
#include "views/render/renderer.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <string>

using namespace surfel;
using namespace surfel::model;
using Clock = std::chrono::steady_clock;

namespace {

double medianSeconds(int runs, const std::function<void()>& f) {
    std::vector<double> t;
    for (int r = 0; r < runs; ++r) {
        const auto t0 = Clock::now();
        f();
        t.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
    bool quick = false;
    std::string csvPath = "bench_surface.csv";
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--quick")) quick = true;
        if (!std::strcmp(argv[i], "--csv") && i + 1 < argc) csvPath = argv[++i];
    }
    std::ofstream csv(csvPath);
    csv << "particles,task,mode,seconds\n";
    std::printf("%9s  %-14s %-10s %12s\n", "particles", "task", "mode", "ms");

    render::OffscreenContext context;
    std::string error;
    views::Camera cam;
    cam.width = 800;
    cam.height = 600;
    if (!context.create(cam.width, cam.height, &error)) {
        std::fprintf(stderr, "no OSMesa context: %s\n", error.c_str());
        return 1;
    }
    render::Renderer renderer;
    if (!renderer.initialize(&render::OffscreenContext::getProcAddress, nullptr, &error)) {
        std::fprintf(stderr, "renderer: %s\n", error.c_str());
        return 1;
    }
    for (int n : {1000, 10000, 100000}) {
        if (quick && n > 10000) break;
        const World w = scenes::sphere(n);
        const ParticleSet& s = w.particles();
        Mesh mesh;
        // on one thread and on the default (every core): the same mesh
        TriangulationOptions one;
        one.threads = 1;
        const double tri1 = medianSeconds(3, [&] { mesh = triangulate(s, w.params().r0, one); });
        const double tri = medianSeconds(3, [&] { mesh = triangulate(s, w.params().r0); });
        std::printf("%9d  %-14s %-10s %12.2f\n", n, "triangulate", "1 thread", 1e3 * tri1);
        std::printf("%9d  %-14s %-10s %12.2f\n", n, "triangulate", "default", 1e3 * tri);
        csv << n << ",triangulate,1 thread," << tri1 << "\n";
        csv << n << ",triangulate,default," << tri << "\n";

        const double R = scenes::sphereRadius(n, w.params().r0);
        cam.frame(Vec3::Constant(-R), Vec3::Constant(R));
        render::RenderScene scene;
        scene.positions = &s.p;
        scene.frames = &s.q;
        scene.flags = &s.flags;
        scene.mesh = &mesh;
        for (int m = 0; m < 6; ++m) {
            const auto mode = render::RenderMode(m);
            renderer.draw(scene, cam, mode);   // warm up: buffers, shader variants
            (void)context.pixels();
            const double t = medianSeconds(3, [&] {
                renderer.draw(scene, cam, mode);
                (void)context.pixels();   // includes glFinish: the frame is done
            });
            std::printf("%9d  %-14s %-10s %12.2f\n", n, "render", render::toString(mode), 1e3 * t);
            csv << n << ",render," << render::toString(mode) << "," << t << "\n";
        }
    }
    renderer.release();
    std::printf("wrote %s (frames %dx%d)\n", csvPath.c_str(), cam.width, cam.height);
    return 0;
}
