// SPDX-License-Identifier: GPL-3.0-or-later
#include "figures.h"

#include "generators.h"

#include <cmath>
#include <numbers>

namespace surfel::model::scenes {

namespace {

const double kRow = std::sqrt(3.0) / 2;   // hexagonal row spacing / r0

ParticleInit like(const World& w, const Vec3& p, const Quat& q) {
    ParticleInit init;
    init.p = p;
    init.q = q;
    init.mass = w.params().mass;
    init.inertia = w.params().inertia;
    return init;
}

Solid makeSolid(SolidShape shape, SolidRole role, const Vec3& at, const Vec3& size) {
    Solid s;
    s.shape = shape;
    s.role = role;
    s.position = at;
    s.size = size;
    return s;
}

void key(World& w, std::uint32_t solid, std::uint64_t step, const Vec3& at, const Quat& q = Quat::Identity()) {
    w.timeline().keys.push_back({solid, step, at, q});
}

void action(World& w, std::uint64_t step, ActionKind kind, const Solid& region, double amount = 1) {
    TimelineAction a;
    a.step = step;
    a.kind = kind;
    a.region = region;
    a.amount = amount;
    w.timeline().actions.push_back(a);
}

void toggle(World& w, std::uint64_t step, ActionKind kind, std::uint32_t solid) {
    TimelineAction a;
    a.step = step;
    a.kind = kind;
    a.solid = solid;
    w.timeline().actions.push_back(a);
}

}  // namespace

std::vector<ParticleId> appendSheet(World& w, int rows, int cols, const Vec3& origin, const Quat& frame) {
    std::vector<ParticleId> ids;
    const double r0 = w.params().r0;
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) {
            const Vec3 local((c + 0.5 * (r & 1)) * r0, r * kRow * r0, 0);
            ids.push_back(w.add(like(w, origin + frame * local, frame)));
        }
    return ids;
}

World weldScene() {
    World w;
    w.setPlaying(true);
    // the second sheet continues the first's lattice (10 rows on), 3 r0 away
    const double pitch = 10 * kRow, gap = 3;
    appendSheet(w, 10, 10, Vec3::Zero());
    appendSheet(w, 10, 10, Vec3(0, pitch + gap, 0));
    // a mover box holding the second sheet carries it to the seam, then lets go
    const Vec3 start(4.75, pitch + gap + 4.5 * kRow, 0);
    const std::uint32_t box =
        w.addSolid(makeSolid(SolidShape::Box, SolidRole::Mover, start, Vec3(6, 4.5 * kRow + 0.4, 1)));
    w.solid(box)->name = "carrier";
    key(w, box, 0, start);
    key(w, box, 200, start - Vec3(0, gap - 0.3, 0));
    toggle(w, 201, ActionKind::Deactivate, box);
    w.timeline().length = 1200;
    return w;
}

World cutScene() {
    Params p;
    p.heatDecay = 0.5;
    World w(p);
    w.setPlaying(true);
    appendSheet(w, 16, 14, Vec3::Zero());
    const double xCut = 6.6, yEnd = 15 * kRow;
    // a hot wire across the sheet: a thin rod normal to it, moved along y
    Solid wire = makeSolid(SolidShape::Cylinder, SolidRole::Shaper, Vec3(xCut, -3, 0), Vec3(1.1, 1, 3));
    wire.name = "hot wire";
    wire.heat = 2;
    wire.heatReach = 1;
    wire.margin = 0.5;
    const std::uint32_t id = w.addSolid(wire);
    key(w, id, 0, wire.position);
    key(w, id, 1200, Vec3(xCut, yEnd + 3, 0));
    toggle(w, 1201, ActionKind::Deactivate, id);
    w.timeline().length = 2000;
    return w;
}

World creaseScene(bool crease) {
    Params p;
    // bending between nearest neighbours only: the oriented rows either side
    // of the crease are sqrt(3) r0 apart and must not bend each other (note 6.5)
    p.orientCutoff = 1.5;
    World w(p);
    w.setPlaying(true);
    // a flat 15-row sheet, middle row (7) on the x axis
    const int rows = 15, cols = 14, middle = 7;
    appendSheet(w, rows, cols, Vec3(-6.75, -middle * kRow, 0));
    if (crease)
        action(w, 0, ActionKind::Crease, makeSolid(SolidShape::Box, SolidRole::Shaper, Vec3::Zero(), Vec3(8, 0.3, 0.3)));
    // the near half is pinned; a mover folds the far half 60 degrees up about the row and holds it
    action(w, 0, ActionKind::Pin,
           makeSolid(SolidShape::Box, SolidRole::Shaper, Vec3(0, -4.5 * kRow, 0), Vec3(8, 2.6 * kRow, 0.5)));
    const Vec3 centre(0, 4.5 * kRow, 0);
    Solid hand = makeSolid(SolidShape::Box, SolidRole::Mover, centre, Vec3(8, 2.6 * kRow, 0.5));
    hand.name = "folding hand";
    const std::uint32_t id = w.addSolid(hand);
    const int turnSteps = 300, keys = 6;
    for (int k = 0; k <= keys; ++k) {
        const Quat turn(Eigen::AngleAxisd(std::numbers::pi / 3 * k / keys, Vec3::UnitX()));
        key(w, id, std::uint64_t(turnSteps * k / keys), turn * centre, turn);
    }
    w.timeline().length = 1500;   // the hand holds the fold while the sheet settles
    return w;
}

World stretchScene() {
    Params p;
    p.stretchEvery = 2;
    p.crowdEvery = 10;
    // the paper's d_min = 2 r0 (the default). The scene had 1.5, which changed
    // nothing: the midpoint must be r_empty = 1 r0 clear of the parents too,
    // so no pair closer than 2 r0 qualifies (the same counts and topology at
    // 1,000 to 4,001 steps)
    World w(p);
    w.setPlaying(true);
    const int rows = 24, cols = 21;
    appendSheet(w, rows, cols, Vec3::Zero());
    const Vec3 centre(10.25, 11.5 * kRow, 0);
    // pin the rim: rows 1 to 21 and columns 1.5 to 19 stay free. The box's
    // edges lie half a row from any particle, so no rounding of the scene
    // (scaled by 1e-3, say) decides whether a row is pinned
    Solid rim = makeSolid(SolidShape::Box, SolidRole::Shaper, Vec3(centre.x(), 11 * kRow, 0), Vec3(9.2, 10.5 * kRow, 1));
    action(w, 0, ActionKind::Pin, makeSolid(SolidShape::Box, SolidRole::Shaper, centre, Vec3(20, 20, 1)));
    action(w, 0, ActionKind::Unpin, rim);
    Solid ball = makeSolid(SolidShape::Sphere, SolidRole::Shaper, centre - Vec3(0, 0, 4), Vec3(3, 3, 3));
    ball.name = "ball";
    const std::uint32_t id = w.addSolid(ball);
    key(w, id, 0, ball.position);
    key(w, id, 4000, centre + Vec3(0, 0, 6));
    return w;
}

World handleScene() {
    Params p;
    // the torus scene's softer bending: with the default weights (3 and 5)
    // the run ends in two components and four boundary loops, no handle
    p.alphaN = 0.5;
    p.alphaC = 2;
    // no stretching or crowding passes (off by default): the presses move
    // particles, they neither open gaps nor trap any (with both passes every
    // 5 steps they made and removed none, and the run took 1.6 to 1.8 times as long)
    World w(p);
    w.setPlaying(true);
    // a 14-wide strip laid along the profile: a lower layer (z = 0, normal up)
    // from x = -20 to 0, a half turn of radius 2.1 about x = 0, and an upper
    // layer (z = 4.2, face down) back to x = -13. The profile is walked by arc
    // length, so the lattice is bent, not stretched; the layers sit beyond the
    // 3 r0 cutoff, so they do not pull each other together.
    const double bend = 2.1, lower = 20, upper = 13, turn = std::numbers::pi * bend;
    const int cols = 14, rows = int((lower + turn + upper) / kRow) + 1;
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) {
            const double s = r * kRow, y = c + 0.5 * (r & 1) - 0.5 * cols + 0.25;
            Vec3 at, n;
            if (s <= lower) {
                at = Vec3(s - lower, y, 0);
                n = Vec3::UnitZ();
            } else if (s <= lower + turn) {
                const double a = (s - lower) / bend;
                at = Vec3(bend * std::sin(a), y, bend * (1 - std::cos(a)));
                n = Vec3(-std::sin(a), 0, std::cos(a));   // the front side faces into the loop
            } else {
                at = Vec3(lower + turn - s, y, 2 * bend);
                n = -Vec3::UnitZ();
            }
            w.add(like(w, at, frameFromNormal(n)));
        }
    // the lower layer's far edge is pinned, so the loop stays where it is
    action(w, 0, ActionKind::Pin, makeSolid(SolidShape::Box, SolidRole::Shaper, Vec3(-lower, 0, 0), Vec3(1.5, cols, 0.5)));
    // two balls press the layers together 7 r0 inside the loop, overlap by 2 r0
    // (so the particles between them are pushed out to the rims, which fuse),
    // hold, and draw back 2.5 r0 from the layers so the fused rims open into a tunnel
    const double tool = 3.6, xh = -7;
    for (int side = -1; side <= 1; side += 2) {
        Solid ball = makeSolid(SolidShape::Sphere, SolidRole::Shaper, Vec3(xh, 0, bend + side * (bend + tool + 1)),
                               Vec3(tool, tool, tool));
        ball.name = side < 0 ? "lower press" : "upper press";
        ball.friction = 1;   // the layers go in with the balls rather than sliding off them
        // what the presses pinch is squeezed out into the rims that fuse, not
        // deleted: with the 3 particles they trap deleted, the tunnel wall
        // tore within 4,000 steps of relaxing (2 components, 4 loops)
        ball.traps = false;
        const std::uint32_t id = w.addSolid(ball);
        const Vec3 pressed(xh, 0, bend + side * (tool - 1)), drawnBack(xh, 0, bend + side * (tool + 2.5));
        key(w, id, 0, ball.position);
        key(w, id, 3000, pressed);
        key(w, id, 3500, pressed);
        key(w, id, 6500, drawnBack);
    }
    w.timeline().length = 9500;
    return w;
}

World drapeScene() {
    Params p;
    p.gravity = Vec3(0, 0, -0.15);
    p.dampingV = 1;   // light damping: the cloth falls and swings a little
    // bending terms stay at 1: softer cloth (0.3) buckles into crumples under
    // the next-neighbour compression of the spacing potential
    World w(p);
    w.setPlaying(true);
    // a towel over a bar: a cylinder is developable, so the cloth can wrap it
    // without in-plane strain (over a ball it would have to crumple)
    appendSheet(w, 20, 16, Vec3(-7.75, -8.25, 0.6));
    Solid bar = makeSolid(SolidShape::Cylinder, SolidRole::Shaper, Vec3(0, 0, -2), Vec3(2, 1, 9));
    bar.frame = Quat(Eigen::AngleAxisd(std::numbers::pi / 2, Vec3::UnitY()));   // axis along x
    bar.name = "bar";
    w.addSolid(bar);
    w.timeline().length = 4000;
    return w;
}

World torusScene() {
    Params p = sphereParams();
    // softer bending than the sphere preset, so the poles can dimple in
    // rather than the shell tearing at the ridge around each tool
    p.alphaN = 0.5;
    p.alphaC = 2;
    p.stretchEvery = 5;   // the inner ring may need new particles as it forms
    p.crowdEvery = 5;
    World w = sphere(800, p);
    w.setPlaying(true);
    // the tools close until they overlap by 1 r0: what lies between them
    // then is trapped (inside both margins) and deleted, as in the paper
    const double R = sphereRadius(800, p.r0), tool = 0.45 * R, start = R + tool + 1, end = tool - 0.5;
    for (int side = -1; side <= 1; side += 2) {
        Solid s = makeSolid(SolidShape::Sphere, SolidRole::Shaper, Vec3(0, 0, side * start), Vec3(tool, tool, tool));
        s.name = side < 0 ? "lower tool" : "upper tool";
        s.friction = 1;   // the pole is pushed in, not slid off the tool
        const std::uint32_t id = w.addSolid(s);
        key(w, id, 0, s.position);
        key(w, id, 4000, Vec3(0, 0, side * end));
    }
    w.timeline().length = 5500;
    return w;
}

std::vector<std::string> figureNames() {
    return {"weld", "cut", "crease", "stretch", "handle", "sphere-to-torus", "drape"};
}

bool figureByName(const std::string& name, World& out) {
    if (name == "weld") out = weldScene();
    else if (name == "cut") out = cutScene();
    else if (name == "crease") out = creaseScene(true);
    else if (name == "crease-control") out = creaseScene(false);
    else if (name == "stretch") out = stretchScene();
    else if (name == "drape") out = drapeScene();
    else if (name == "handle") out = handleScene();
    else if (name == "sphere-to-torus") out = torusScene();
    else return false;
    return true;
}

}  // namespace surfel::model::scenes
