// SPDX-License-Identifier: GPL-3.0-or-later
// The paper's fit (section 7.3-7.4, Figures 9 and 10), kept beside Surfel's
// own so the two can be compared on the same points.
#include "creation.h"
#include "fit.h"
#include "fit_stages.h"

#include <algorithm>

namespace surfel::model {

namespace {

constexpr double kMostGrowth = 6;   // particles grown a sample, at most

/// The median distance from a sample to its nearest other sample: with a
/// fixed particle at every sample, a spacing that the samples themselves
/// keep. (The lattice spacing of the samples' density, Surfel's r0, is about
/// 2.3 times it for random samples: those particles would stand at a third
/// of r0 from each other, and the released surface buckled into 25 to 35
/// pieces on 1,000 points of a sphere.) For samples on a grid it is the grid's step.
double nearestSampleDistance(const std::vector<Vec3>& points) {
    const SpatialIndex index(points);
    std::vector<int> near;
    std::vector<double> d;
    d.reserve(points.size());
    for (const Vec3& p : points) {
        index.nearestK(p, 2, near);
        for (int j : near)
            if (points[j] != p) d.push_back((points[j] - p).norm());
    }
    if (d.empty()) return 0;
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    return d[d.size() / 2];
}

/// Steps the world, reporting every 20; false when cancelled.
bool relax(World& w, int steps, const FitOptions& o, const std::string& stage) {
    for (int k = 0; k < steps; ++k) {
        w.step();
        if (k % 20 == 0 && !fitting::report(o, stage, double(k) / steps)) return false;
    }
    return true;
}

}  // namespace

FitResult fitPaper(const std::vector<Vec3>& input, const FitOptions& o) {
    using namespace fitting;
    validate(input);
    FitResult res;
    FitStats& st = res.stats;
    if (!report(o, "analysing the points", 0)) return res.cancelled = true, res;
    const SampleAnalysis a = analyseSamples(input, o, st);
    setSpacing(o.spacing > 0 ? o.spacing : nearestSampleDistance(a.points), a, o, st);
    const double r0 = st.r0;
    if (!report(o, "placing particles", 0)) return res.cancelled = true, res;

    // A particle at every sample, its position and orientation fixed, and
    // the surface potentials on from the start: the particles themselves
    // carry the surface between the samples (no sampled surface to hold them).
    World& w = res.world;
    w = World(fitParams(r0, o.threads));
    for (std::size_t i = 0; i < a.points.size(); ++i) {
        ParticleInit init;
        init.p = a.points[i];
        init.q = frameFromNormal(a.normals[i]);
        init.flags = ParticleFlag::Fixed;
        w.add(init);
    }
    st.seeds = w.particles().size();

    // Closed data grow from isolated points and edges by the growing rule;
    // open data interpolate between samples by the stretching rule, whose
    // search range (the largest gap) decides which gaps fill (note 7.4).
    StretchRule bridge;
    bridge.dMax = std::max(bridge.dMin, st.maxGap / r0);
    // Until nothing more grows, or the growth has made kMostGrowth particles
    // a sample: nothing in the method keeps it near the samples, and where
    // the normals of real data disagree it grows sheets without end (CGAL's
    // bunny at 2,000 points: 1,519 pieces after 507 s). A uniform sample of
    // a sphere needs 2.9 a sample at this spacing.
    const std::size_t most = std::size_t(kMostGrowth * st.seeds);
    for (st.rounds = 0; st.rounds < o.maxRounds; ++st.rounds) {
        const std::size_t room = most > std::size_t(st.grown) ? most - std::size_t(st.grown) : 0;
        const int made = room == 0 ? 0 : int(st.closed ? grow(w, GrowRule{}, -1, {}, room).size()
                                                       : stretch(w, bridge, -1, {}, room).size());
        st.grown += made;
        if (made == 0) break;
        if (!relax(w, o.settleSteps, o, "growing")) return res.cancelled = true, res;
    }

    // Once a rough surface exists the samples are released, so the surface
    // smooths and the noise goes.
    ParticleSet& s = w.particles();
    for (int i = 0; i < s.size(); ++i) s.flags[i] &= ~ParticleFlag::Fixed;
    w.touch();
    if (!relax(w, o.releaseSteps, o, "smoothing")) return res.cancelled = true, res;
    if (!report(o, "triangulating", 0)) return res.cancelled = true, res;
    res.mesh = triangulate(s, r0, TriangulationOptions{.threads = o.threads});
    finish(res, SpatialIndex(a.points));
    report(o, "done", 1);
    return res;
}

}  // namespace surfel::model
