// SPDX-License-Identifier: GPL-3.0-or-later
#include "fit.h"
#include "fit_stages.h"

#include "analysis.h"
#include "creation.h"
#include "sample_surface.h"
#include "scenes/generators.h"
#include "spatial_index.h"
#include "thread_governor.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <queue>

namespace surfel::model {

namespace fitting {

constexpr double kPi = std::numbers::pi;
constexpr int kSpacingNeighbours = 10;
constexpr int kNormalNeighbours = 12;
// Noisy samples' normals from more neighbours (normalNeighbours): this many
// where the noise is 1/kNoiseSpacing of the samples' spacing ...
constexpr int kNoisyNormalNeighbours = 24;
constexpr int kMostNormalNeighbours = 120;   // ... and never more
// Given normals whose signs disagree with the estimate's on more than this
// share are looked at again (givenNormals): on CGAL's scans with consistent
// normals at most 0.7% disagree (the fin's thin edge, a ball's).
constexpr double kSignDisagreement = 0.05;
// ... and turned where the estimate faces out of the samples' parts by this
// much more than they do (the cube 0.91 more; elsewhere at most 0.1 more).
constexpr double kOutwardMargin = 0.5;
constexpr int kBoundaryNeighbours = 16;
constexpr int kSurfaceNeighbours = 40;
constexpr int kMostSurfaceNeighbours = 400;
// No two particles of the fit are handed over closer than this (r0). Held
// to the samples' surface, particles pile up where it folds sharply (a
// bunny's ear, where the projection draws both sides to the ridge): 11 of a
// 10,000-point bunny's stood 0.35 to 0.65 r0 from a neighbour, where the LJ
// wall pushes them with up to 1,500 eps / r0, and let go they flew off the
// surface (6 sets of particles after 500 steps, 4 after 2,000). Over the 54 cases of
// bench_fit --relax 2000, 27 kept their topology with this bound, 18 with
// none, 25 with 0.68 and 0.82 r0.
constexpr double kHandoverSpacing = 0.75;
constexpr double kNoiseSpacing = 2.5;   // the finest spacing, in units of the samples' noise
/// (r0) no particle is made farther than this from the nearest sample
/// (or half the largest gap to bridge, when one is given).
constexpr double kContainment = 2.0;
/// (r0) default largest gap bridged: white-noise sampling at the density of r0 leaves gaps of up to ~5 r0.
constexpr double kDefaultGap = 5;
constexpr int kProjectEvery = 4;
/// A boundary of the samples is a run of at least this many boundary samples, as many spacings long.
constexpr int kBoundaryRun = 8;
/// Boundary loops of at most this many vertices are holes of the fit, not of the data.
constexpr std::size_t kSmallHole = 12;
/// A surface needing more particles than this is a mistaken spacing, not a fit.
constexpr double kMaxFitParticles = 4e6;

/// The best plane through the points: its unit normal (the smallest-
/// eigenvalue direction of their covariance) and the sum of their squared
/// distances from it (that eigenvalue).
struct Plane {
    Vec3 normal;
    double residual;
};
Plane fitPlane(const std::vector<Vec3>& p, const std::vector<int>& idx) {
    Vec3 mean = Vec3::Zero();
    for (int j : idx) mean += p[j];
    mean /= double(idx.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int j : idx) {
        const Vec3 d = p[j] - mean;
        cov += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
    eig.computeDirect(cov);
    return {eig.eigenvectors().col(0).normalized(), std::max(0.0, eig.eigenvalues()[0])};
}

void validate(const std::vector<Vec3>& p) {
    if (p.size() < 4) throw FitError("needs at least 4 points, got " + std::to_string(p.size()));
    for (std::size_t i = 0; i < p.size(); ++i)
        if (!p[i].allFinite()) throw FitError("point " + std::to_string(i + 1) + " has a coordinate that is not a finite number");
    Eigen::AlignedBox3d box;
    for (const Vec3& x : p) box.extend(x);
    const double diag = box.diagonal().norm();
    if (!(diag > 0)) throw FitError("all points are identical");
    if (!std::isfinite(diag) || diag > 1e150) throw FitError("the coordinates are too large to work with");
    // collinear: every point within a hair of the principal line
    Vec3 mean = Vec3::Zero();
    for (const Vec3& x : p) mean += x;
    mean /= double(p.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const Vec3& x : p) cov += (x - mean) * (x - mean).transpose();
    // the iterative solver: the closed form loses the small eigenvalues of a line
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    if (eig.eigenvalues()[1] <= 1e-10 * eig.eigenvalues()[2]) throw FitError("the points are collinear: they span no surface");
}

/// Greedy thinning in input order: keeps a point unless a kept one lies
/// within `radius`. Returns the kept indices.
std::vector<int> thin(const std::vector<Vec3>& p, double radius) {
    PointGrid grid(radius);
    std::vector<int> kept;
    for (int i = 0; i < int(p.size()); ++i) {
        if (grid.anyWithin(p[i], radius)) continue;
        grid.add(p[i]);
        kept.push_back(i);
    }
    return kept;
}

template <class T>
std::vector<T> pick(const std::vector<T>& v, const std::vector<int>& idx) {
    std::vector<T> out;
    out.reserve(idx.size());
    for (int i : idx) out.push_back(v[i]);
    return out;
}

/// Largest angle (degrees) between successive directions from `at` to the
/// points, seen in the plane normal to n; 360 when there are none.
double largestAngularGap(const Vec3& at, const Vec3& n, const std::vector<Vec3>& p, const std::vector<int>& idx) {
    const Quat q = frameFromNormal(n);
    const Vec3 t1 = q * Vec3::UnitX(), t2 = q * Vec3::UnitY();
    std::vector<double> angles;
    for (int j : idx) {
        const Vec3 r = p[j] - at;
        const double x = r.dot(t1), y = r.dot(t2);
        if (x * x + y * y > 0) angles.push_back(std::atan2(y, x));
    }
    if (angles.empty()) return 360;
    std::sort(angles.begin(), angles.end());
    double widest = angles.front() + 2 * kPi - angles.back();
    for (std::size_t k = 1; k < angles.size(); ++k) widest = std::max(widest, angles[k] - angles[k - 1]);
    return widest * 180 / kPi;
}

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

}  // namespace fitting

using namespace fitting;

double estimateSpacing(const std::vector<Vec3>& points) {
    const SpatialIndex index(points);
    const int k = std::min<int>(kSpacingNeighbours, int(points.size()) - 1);
    if (k < 1) return 0;
    std::vector<int> near;
    std::vector<double> dist;
    std::vector<double> spacing;
    spacing.reserve(points.size());
    for (const Vec3& x : points) {
        index.nearestK(x, k + 1, near, &dist);   // the point itself comes first
        const double rho = dist.back();
        if (!(rho > 0)) continue;
        const double density = k / (kPi * rho * rho);
        spacing.push_back(std::sqrt(2 / (std::sqrt(3.0) * density)));
    }
    if (spacing.empty()) return 0;
    std::nth_element(spacing.begin(), spacing.begin() + spacing.size() / 2, spacing.end());
    return spacing[spacing.size() / 2];
}

double estimateNoise(const std::vector<Vec3>& points) {
    const int n = int(points.size()), k = std::min(kNormalNeighbours, n);
    if (k < 4) return 0;
    const SpatialIndex index(points);
    std::vector<double> sigma(n);
    std::vector<int> near;
    for (int i = 0; i < n; ++i) {
        index.nearestK(points[i], k, near);
        // a plane fitted through k points takes 3 of their degrees of freedom
        sigma[i] = std::sqrt(fitPlane(points, near).residual / double(near.size() - 3));
    }
    std::nth_element(sigma.begin(), sigma.begin() + n / 2, sigma.end());
    return sigma[n / 2];
}

std::vector<Vec3> estimateNormals(const std::vector<Vec3>& points, int neighbours) {
    const int n = int(points.size());
    const SpatialIndex index(points);
    const int k = std::min(neighbours, n);
    std::vector<std::vector<int>> graph(n);
    std::vector<Vec3> normal(n);
    std::vector<int> near;
    for (int i = 0; i < n; ++i) {
        index.nearestK(points[i], k, near);
        normal[i] = fitPlane(points, near).normal;
        for (int j : near)
            if (j != i) {
                graph[i].push_back(j);
                graph[j].push_back(i);
            }
    }
    // Orientation: Prim's tree on weights 1 - |n_i . n_j| propagates the sign
    // through the flattest paths first, where it is least ambiguous. A step
    // out of the tangent planes costs too: across a part thinner than the
    // neighbourhood (an ear, a fin) the nearest points include the far side,
    // whose planes are parallel but whose normals must be opposite; the sign
    // should come round the rim, along the surface.
    const auto weight = [&](int i, int j) {
        const Vec3 d = (points[j] - points[i]).normalized();
        return 1 - std::abs(normal[i].dot(normal[j])) + std::abs(normal[i].dot(d)) + std::abs(normal[j].dot(d));
    };
    std::vector<char> done(n, 0);
    std::vector<int> component;
    using Item = std::pair<double, std::pair<int, int>>;   // weight, (from, to)
    for (int start = 0; start < n; ++start) {
        if (done[start]) continue;
        component.clear();
        std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
        queue.push({0.0, {start, start}});
        while (!queue.empty()) {
            const auto [wgt, edge] = queue.top();
            queue.pop();
            const int to = edge.second;
            if (done[to]) continue;
            done[to] = 1;
            component.push_back(to);
            if (normal[edge.first].dot(normal[to]) < 0) normal[to] = -normal[to];
            for (int j : graph[to])
                if (!done[j]) queue.push({weight(to, j), {to, j}});
        }
        // outwards on balance: the normals point away from the centroid
        Vec3 centroid = Vec3::Zero();
        for (int i : component) centroid += points[i];
        centroid /= double(component.size());
        double outward = 0;
        for (int i : component) outward += (points[i] - centroid).dot(normal[i]);
        if (outward < 0)
            for (int i : component) normal[i] = -normal[i];
    }
    return normal;
}

namespace {

/// How much the normals face away from the centre of their part of the
/// samples (parts: samples within 2.5 spacings): the mean over samples of
/// cos(normal, way out from the centre) over the mean of its size. Near 1
/// for a closed part oriented outwards, near 0 for one whose normals face
/// in and out by halves.
double outwardness(const std::vector<Vec3>& normals, const std::vector<Vec3>& points, const std::vector<int>& part,
                   int parts) {
    std::vector<Vec3> centre(std::size_t(parts), Vec3::Zero());
    std::vector<int> count(std::size_t(parts), 0);
    for (std::size_t i = 0; i < points.size(); ++i) {
        centre[std::size_t(part[i])] += points[i];
        ++count[std::size_t(part[i])];
    }
    for (int k = 0; k < parts; ++k) centre[std::size_t(k)] /= double(std::max(1, count[std::size_t(k)]));
    double sum = 0, size = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
        const double c = (points[i] - centre[std::size_t(part[i])]).normalized().dot(normals[i]);
        sum += c;
        size += std::abs(c);
    }
    return size > 0 ? sum / size : 0.0;
}

/// The normals that came with the points, unit length; a zero or non-finite
/// one is replaced by the estimate from its neighbours. Some files give
/// normals as directions without a consistent sign: CGAL's cube.pwn gives a
/// box's opposite faces the same normal, and its fit came out in 4 pieces
/// with genus 8 (1 piece of genus 0 without them). Where the estimate's
/// signs disagree with more than kSignDisagreement of the given ones and the
/// estimate faces out of its parts by far more (outwardness: the cube's
/// given 0.007 against the estimate's 0.917), the given directions are kept
/// with the estimate's signs. Where the estimate is the field in error
/// (touching spheres it orients as one, 0.62 against 0.99 given; a noisy
/// sphere whose estimate flips in patches, 0.48 against 1.00) the given
/// normals stand. `turned`: the normals whose sign was changed.
std::vector<Vec3> givenNormals(std::vector<Vec3> given, const std::vector<Vec3>& points, double spacing, int neighbours,
                               int& turned) {
    const std::vector<Vec3> estimate = estimateNormals(points, neighbours);
    int against = 0, along = 0;
    for (std::size_t i = 0; i < given.size(); ++i) {
        if (!given[i].allFinite() || given[i].norm() <= 1e-12) {
            given[i] = estimate[i];
            continue;
        }
        given[i].normalize();
        const double d = given[i].dot(estimate[i]);
        against += d < -0.3;
        along += d > 0.3;
    }
    turned = 0;
    const double minority = double(std::min(against, along)) / double(std::max(1, against + along));
    if (minority <= kSignDisagreement) return given;
    std::vector<int> part;
    const int parts = connectedComponents(points, 2.5 * spacing, &part);
    if (outwardness(estimate, points, part, parts) - outwardness(given, points, part, parts) <= kOutwardMargin) return given;
    for (std::size_t i = 0; i < given.size(); ++i)
        if (given[i].dot(estimate[i]) < 0) {
            given[i] = -given[i];
            ++turned;
        }
    return given;
}

}  // namespace

std::vector<bool> boundarySamples(const std::vector<Vec3>& points, const std::vector<Vec3>& normals, double gapDegrees) {
    const SpatialIndex index(points);
    std::vector<bool> out(points.size(), false);
    std::vector<int> near;
    for (std::size_t i = 0; i < points.size(); ++i) {
        index.nearestK(points[i], kBoundaryNeighbours + 1, near);
        out[i] = largestAngularGap(points[i], normals[i], points, near) > gapDegrees;
    }
    return out;
}

namespace fitting {

/// Neighbours for the samples' normals. A plane through the 12 nearest
/// tilts with noise of a third of the spacing or more, and the orientation
/// that propagates through those planes flips in patches: CGAL's
/// sphere_20k.xyz (noise half its spacing) fitted in 15 pieces with 31
/// loops. With the neighbourhood's radius growing with the noise (their
/// count with its square) it is one closed piece of genus 0. 10,000 points
/// of nine models with noise of 1% of the diagonal (0.8 of their spacing)
/// fit in 39 pieces where they were 73, nearer (median chamfer 3.00e-3
/// against 3.12e-3) and faster (median 2.23 s against 2.71); at 0.5%, 26
/// pieces against 31. Clean samples keep 12: 24 took detail off their
/// normals (median chamfer 5.28e-4 against 4.91e-4).
int normalNeighbours(double noise, double spacing) {
    const double reach = kNoiseSpacing * noise / spacing;
    const double k = kNoisyNormalNeighbours * reach * reach;
    return int(std::lround(std::clamp(k, double(kNormalNeighbours), double(kMostNormalNeighbours))));
}

SampleAnalysis analyseSamples(const std::vector<Vec3>& input, const FitOptions& o, FitStats& st) {
    SampleAnalysis a;
    st.samples = int(input.size());
    // duplicates carry no information and would fake a higher density
    Eigen::AlignedBox3d box;
    for (const Vec3& x : input) box.extend(x);
    const double diag = box.diagonal().norm();
    const std::vector<int> distinct = thin(input, 1e-9 * diag);
    a.points = pick(input, distinct);
    const std::vector<Vec3>& pts = a.points;
    st.distinctSamples = int(pts.size());
    if (pts.size() < 4) throw FitError("needs at least 4 distinct points, got " + std::to_string(pts.size()));
    a.spacing = estimateSpacing(pts);
    st.noise = estimateNoise(pts);
    const int k = normalNeighbours(st.noise, a.spacing);
    a.normals = o.normals.size() == input.size() ? givenNormals(pick(o.normals, distinct), pts, a.spacing, k, st.normalsTurned)
                                                 : estimateNormals(pts, k);
    a.onBoundary = boundarySamples(pts, a.normals);
    std::vector<Vec3> rim;
    for (std::size_t i = 0; i < pts.size(); ++i)
        if (a.onBoundary[i]) rim.push_back(pts[i]);
    st.boundarySamples = int(rim.size());
    // a boundary is a run of boundary samples, not a few strays of noise
    // (noise makes compact clusters; a boundary runs along the surface)
    std::vector<int> label;
    const int runs = connectedComponents(rim, 2.5 * a.spacing, &label);
    std::vector<Eigen::AlignedBox3d> extent(runs);
    std::vector<int> size(runs, 0);
    for (std::size_t i = 0; i < rim.size(); ++i) {
        ++size[label[i]];
        extent[label[i]].extend(rim[i]);
    }
    // with as many samples as a real boundary has: its length over the
    // spacing is at least 3.5 sqrt(N) for a disc of N samples, while gaps
    // in white-noise sampling of a closed surface stay a few samples long
    const int enough = std::max(kBoundaryRun, int(0.25 * std::sqrt(double(pts.size()))));
    for (int r = 0; r < runs; ++r)
        if (size[r] >= enough && extent[r].diagonal().norm() >= kBoundaryRun * a.spacing) ++st.boundaryChains;
    st.closed = o.topology == FitTopology::Closed || (o.topology == FitTopology::Auto && st.boundaryChains == 0);
    return a;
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
