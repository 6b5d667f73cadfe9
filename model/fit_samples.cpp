// SPDX-License-Identifier: GPL-3.0-or-later
// What a fit reads from its samples before it places a particle: their
// spacing, noise, normals (estimated or given) and boundaries.
#include "fit.h"
#include "fit_stages.h"

#include "analysis.h"
#include "spatial_index.h"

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
/// A boundary of the samples is a run of at least this many boundary samples, as many spacings long.
constexpr int kBoundaryRun = 8;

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


}  // namespace fitting

}  // namespace surfel::model
