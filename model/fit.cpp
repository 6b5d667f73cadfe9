// SPDX-License-Identifier: GPL-3.0-or-later
#include "fit.h"
#include "fit_stages.h"

#include "analysis.h"
#include "creation.h"
#include "sample_surface.h"
#include "scenes/generators.h"
#include "spatial_index.h"
#include "thread_governor.h"

#include <algorithm>
#include <cmath>

namespace surfel::model {

namespace fitting {

constexpr int kSurfaceNeighbours = 40;
constexpr int kMostSurfaceNeighbours = 400;
// No two particles of the fit are handed over closer than this (r0). Held
// to the samples' surface, particles pile up where it folds sharply (a
// bunny's ear, where the projection draws both sides to the ridge): 11 of a
// 10,000-point bunny's stood 0.35 to 0.65 r0 from a neighbour, where the LJ
// wall pushes them with up to 1,500 eps / r0, and let go they flew off the
// surface (6 sets of particles after 500 steps, 4 after 2,000). Of the 54
// fits of bench_fit let go for 2,000 steps, 27 kept their topology and
// particle sets with this bound (bench_fit --relax 2000), 18 with none and
// 25 with 0.68 or 0.82 r0 (scratch runs).
constexpr double kHandoverSpacing = 0.75;
/// (r0) no particle is made farther than this from the nearest sample
/// (or half the largest gap to bridge, when one is given).
constexpr double kContainment = 2.0;
/// (r0) default largest gap bridged: white-noise sampling at the density of r0 leaves gaps of up to ~5 r0.
constexpr double kDefaultGap = 5;
constexpr int kProjectEvery = 4;
/// Boundary loops of at most this many vertices are holes of the fit, not of the data.
constexpr std::size_t kSmallHole = 12;
/// A surface needing more particles than this is a mistaken spacing, not a fit.
constexpr double kMaxFitParticles = 4e6;

/// Reports progress; false when the caller cancels.
bool report(const FitOptions& o, const std::string& stage, double fraction) {
    return !o.progress || o.progress(stage, fraction);
}

Params fitParams(double r0, int threads) {
    Params p = scenes::sphereParams();   // spacing, co-normality and co-circularity
    p.r0 = r0;
    p.dampingV = 4;    // settle, do not oscillate: the fit wants the equilibrium
    // a fit moves every particle by up to maxStep a step while it grows and
    // evens out: at the solver's 0.3 the list was rebuilt every second step
    p.skin = 0.6;
    p.threads = threads;
    return p;
}

/// Puts every particle on the sample surface, turning its frame the short way
/// to the surface normal; velocities are dropped (the projection is the
/// constraint, the spacing forces only slide particles along it).
/// `nearest`: each particle's nearest sample at its last hold, by particle id.
void holdToSurface(ParticleSet& s, const SampleSurface& surface, int threads, std::vector<int>& nearest) {
    if (nearest.size() < s.nextId()) nearest.resize(s.nextId(), -1);   // ids are below nextId
#pragma omp parallel for schedule(dynamic, 64) num_threads(threads) if (threads > 1)
    for (int i = 0; i < s.size(); ++i) {
        const Vec3 n = surface.hold(s.p[i], s.normal(i), &nearest[s.id[i]]);
        s.q[i] = (Quat::FromTwoVectors(s.normal(i), n) * s.q[i]).normalized();
        s.v[i].setZero();
        s.omega[i].setZero();
    }
}

/// Threads for the fit's stages outside the solver (the surface's fields,
/// the triangulations): as given, else all unless another process keeps a
/// core busy, which every join would wait for (the fields of a 2,000-point
/// fit took 70 ms against 57 on one thread beside one). Looked at once, as
/// the fit starts. The solver's steps measure their own choice
/// (ThreadGovernor).
int parallelThreads(const FitOptions& o) {
    return o.threads > 0 ? o.threads : ThreadGovernor::threadsForShortWork();
}

/// Runs steps holding the particles to the surface, reporting every 20;
/// false when cancelled.
bool relaxOnSurface(World& w, const SampleSurface& surface, int steps, const FitOptions& o,
                    const std::string& stage, std::vector<int>& nearest) {
    // A step moves a particle at most maxStep (0.1 r0), mostly along the
    // surface: projecting every few steps costs a quarter and changes little.
    for (int k = 0; k < steps; ++k) {
        w.step();
        if (k % kProjectEvery == kProjectEvery - 1 || k == steps - 1) {
            // on the threads the solver's governor chose for this step: a
            // fixed two beside a busy process waits at every join (the fits
            // of bench_fit ran at 0.76-0.81x of one thread that way)
            holdToSurface(w.particles(), surface, w.stepThreads(), nearest);
            w.moved();
        }
        if (k % 20 == 0 && !report(o, stage, double(k) / steps)) return false;
    }
    return true;
}


void setSpacing(double r0, const SampleAnalysis& a, const FitOptions& o, FitStats& st) {
    if (!(r0 > 0) || !std::isfinite(r0)) throw FitError("cannot find a spacing in these points");
    const double particlesNeeded = double(a.points.size()) * (a.spacing / r0) * (a.spacing / r0);
    if (particlesNeeded > kMaxFitParticles)
        throw FitError("a spacing of " + std::to_string(r0) + " would need about " + std::to_string(std::llround(particlesNeeded)) +
                       " particles; choose a larger spacing");
    st.r0 = r0;
    st.maxGap = o.maxGap > 0 ? o.maxGap : kDefaultGap * r0;
}

void finish(FitResult& res, const SpatialIndex& samples) {
    ParticleSet& s = res.world.particles();
    FitStats& st = res.stats;
    for (int i = 0; i < s.size(); ++i) s.flags[i] &= ~ParticleFlag::Fixed;
    res.world.touch();
    st.particles = s.size();
    for (int i = 0; i < s.size(); ++i) {
        double d = 0;
        samples.nearest(s.p[i], &d);
        st.farthest = std::max(st.farthest, d / st.r0);
    }
    res.topology = analyze(res.mesh);
    if (res.mesh.faces.empty())
        throw FitError("no surface came out: the points are too few or too scattered for a spacing of " + std::to_string(st.r0));
}

}  // namespace fitting

using namespace fitting;

FitResult fit(const std::vector<Vec3>& input, const FitOptions& o) {
    validate(input);
    const int threads = parallelThreads(o);
    FitResult res;
    FitStats& st = res.stats;
    if (!report(o, "analysing the points", 0)) return res.cancelled = true, res;
    const SampleAnalysis a = analyseSamples(input, o, st);
    const std::vector<Vec3>& pts = a.points;
    const std::vector<Vec3>& normals = a.normals;
    const std::vector<bool>& onBoundary = a.onBoundary;
    const double sampleSpacing = a.spacing;
    // No finer than the noise allows: particles closer than a few times the
    // noise follow its wiggles, fold and tear. 10,000 points of nine of
    // CGAL's models with noise of 1% of the diagonal (about 0.8 of the
    // samples' spacing) fitted with genus 8 to 335 where the source has 0 to
    // 2, in 4.0 to 12.7 s; at 2.5 times the noise, genus 1 to 99 in 2.3 to
    // 5.8 s, each nearer its source (median chamfer 3.12e-3 against
    // 3.42e-3). At three times, 2,000 noisy points of the thin models lost
    // detail (the elk's chamfer 7.6e-3 against 6.1e-3); at 2.5 they fit as
    // before.
    const double r0 = o.spacing > 0 ? o.spacing : std::max(sampleSpacing, kNoiseSpacing * st.noise);
    setSpacing(r0, a, o, st);
    if (!report(o, "placing particles", 0)) return res.cancelled = true, res;

    // The paper's start: a fixed particle at each sample of a thinning (no
    // two closer than 0.8 r0), oriented by its neighbourhood. Relaxation runs
    // on spacing forces alone: the surface supplies the orientation.
    World& w = res.world;
    Params relaxing = fitParams(r0, o.threads);
    relaxing.alphaP = relaxing.alphaN = relaxing.alphaC = 0;
    w = World(relaxing);
    // A spacing coarser than the samples' keeps the surface's reach in
    // spacings: as many more samples shape a particle's surface as the
    // coarser lattice has fewer particles (at 1% noise, median normal
    // consistency 0.930 against 0.894 with the 40 samples of the samples'
    // spacing)
    const double coarser = r0 / sampleSpacing;
    const int surfaceK = std::clamp(int(std::lround(kSurfaceNeighbours * coarser * coarser)), kSurfaceNeighbours, kMostSurfaceNeighbours);
    SampleSurface surface(pts, normals, surfaceK, threads);
    std::vector<int> nearest;   // each particle's nearest sample at its last hold (holdToSurface)
    if (!st.closed) surface.setRegion(st.maxGap, 0.5 * r0);
    // a gap the user asked to bridge has its middle half its width from the samples
    const double containment = std::max(kContainment * r0, o.maxGap > 0 ? 0.5 * st.maxGap : 0.0);
    surface.setContainment(containment);
    std::vector<ParticleId> rimSeeds;   // an open surface's edge stays on its boundary samples
    // The thinning is of the samples, the spacing is of their projections:
    // noise a few tenths of r0 deep puts samples 0.8 r0 apart, one above the
    // other, onto nearly one spot. Kept, such seeds stayed crowded (pinned
    // pairs are never thinned), and CGAL's noisy sphere_20k.xyz was fitted
    // at 0.75 r0 with 51% more particles than its area holds; let go in
    // the editor, it burst into 530 pieces within 830 steps.
    PointGrid placed(0.8 * r0);
    for (int i : thin(pts, 0.8 * r0)) {
        ParticleInit init;
        init.p = pts[i];
        // no facing: noise may have turned this sample's normal, and its
        // neighbours' normals turn it back
        init.q = frameFromNormal(surface.project(init.p));
        if (placed.anyWithin(init.p, 0.8 * r0)) continue;
        placed.add(init.p);
        init.flags = ParticleFlag::Fixed;
        const ParticleId id = w.add(init);
        if (!st.closed && onBoundary[i]) rimSeeds.push_back(id);
    }
    st.seeds = w.particles().size();

    // Growth until the gaps close, each candidate first put on the surface;
    // an open surface grows only where samples surround the new particle.
    const SpatialIndex& sampleIndex = surface.index();
    std::vector<int> near;
    const bool closed = st.closed;
    // Containment, closed surfaces too: the moving-least-squares quadric
    // extrapolates far past the samples, and growth that trusted it sent flat
    // sheets many times a scanned bunny's size off its body.
    const auto contained = [&](const Vec3& at) {
        double d = 0;
        sampleIndex.nearest(at, &d);
        return d <= containment;
    };
    const PlacementFilter accept = [&](Vec3& at, Vec3& n) {
        const Vec3 facing = n;
        n = surface.project(at, &facing);
        return contained(at) && (closed || bridged(at, pts, sampleIndex, st.maxGap, 0.5 * r0, near));
    };
    // The stretching rule with a lower threshold than in editing closes the
    // tears that open where LJ bonds pass their inflection.
    StretchRule tear;
    tear.dMin = 1.5;
    tear.rEmpty = 0.75;
    const auto create = [&] {
        const int made = int(grow(w, GrowRule{}, -1, accept).size() + stretch(w, tear, -1, accept).size());
        st.grown += made;
        return made - removeCrowded(w, 0.5);
    };
    // until a round adds less than 1% of the seeds: after the first few
    // rounds creation and removal churn at the rims a few particles a round
    // for tens of rounds (an elk at 10,000 points ran 35 rounds, 30 of them
    // for 7% of its particles); the release below creates on, and the hole
    // closing at the end takes the last gaps
    const int few = std::max(1, st.seeds / 100);
    for (st.rounds = 0; st.rounds < o.maxRounds; ++st.rounds) {
        if (create() < few) break;
        if (!relaxOnSurface(w, surface, o.settleSteps, o, "growing", nearest)) return res.cancelled = true, res;
    }

    // Release: the samples' particles move too, held to the surface, so the
    // spacing evens out across the whole fit; creation goes on in the first
    // half, where the evening out opens gaps.
    ParticleSet& s = w.particles();
    for (int i = 0; i < s.size(); ++i) s.flags[i] &= ~ParticleFlag::Fixed;
    for (ParticleId id : rimSeeds)
        if (const int i = s.indexOf(id); i >= 0) s.flags[i] |= ParticleFlag::Fixed;
    w.touch();
    const int chunk = std::max(1, o.releaseSteps / 10);
    for (int done = 0; done < o.releaseSteps; done += chunk) {
        if (!relaxOnSurface(w, surface, chunk, o, "smoothing", nearest)) return res.cancelled = true, res;
        if (done < o.releaseSteps / 2) create();
    }
    w.setParams(fitParams(r0, o.threads));   // the editable surface keeps its shape with bending terms

    // Holes the rules left (a missing particle, a defect line): a particle at
    // the middle of each small boundary loop the surface should not have.
    for (int pass = 0;; ++pass) {
        if (!report(o, "triangulating", 0)) return res.cancelled = true, res;
        // the holes this may open are filled as the others are
        st.crowded += removeCrowded(w, kHandoverSpacing);
        res.mesh = triangulate(s, r0, TriangulationOptions{.threads = threads});
        // islands first: the holes they leave in the surface are filled below
        if (const int dropped = dropIslands(w, res.mesh, r0); dropped > 0) {
            st.islands += dropped;
            res.mesh = triangulate(s, r0, TriangulationOptions{.threads = threads});
        }
        if (pass == 3) break;
        int filled = 0;
        for (const std::vector<int>& loop : boundaryLoops(res.mesh)) {
            if (loop.size() > kSmallHole) continue;
            Vec3 at = Vec3::Zero();
            Eigen::AlignedBox3d extent;
            for (int v : loop) {
                at += res.mesh.vertices[v];
                extent.extend(res.mesh.vertices[v]);
            }
            at /= double(loop.size());
            Vec3 facing = Vec3::Zero();
            for (int v : loop) facing += res.mesh.normals[v];
            // an open surface keeps holes wider than the gap it may bridge (the
            // loop runs through particles: the gap is a spacing less than its
            // extent), unless the samples say the middle is inside (a slit)
            const bool narrow = extent.diagonal().norm() - r0 <= st.maxGap;
            if (!st.closed && !narrow && !bridged(at, pts, sampleIndex, st.maxGap, 0.5 * r0, near)) continue;
            const Vec3 n = surface.project(at, &facing);
            if (!contained(at)) continue;
            // a particle there that the triangles missed sits badly: replace it
            double gap = 0;
            const int there = SpatialIndex(s.p).nearest(at, &gap);
            if (gap < 0.5 * r0) s.remove(s.id[there]);
            ParticleInit init;
            init.p = at;
            init.q = frameFromNormal(n);
            w.add(init);
            ++filled;
        }
        if (filled == 0) break;
        st.grown += filled;
        w.setParams(relaxing);
        if (!relaxOnSurface(w, surface, o.settleSteps, o, "closing holes", nearest)) return res.cancelled = true, res;
        w.setParams(fitParams(r0, o.threads));
    }
    st.strays = dropStrays(res, TriangulationOptions{.threads = threads});
    finish(res, sampleIndex);
    report(o, "done", 1);
    return res;
}

}  // namespace surfel::model
