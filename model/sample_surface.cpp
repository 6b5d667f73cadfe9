// SPDX-License-Identifier: GPL-3.0-or-later
#include "sample_surface.h"

#include "thread_governor.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace surfel::model {

namespace {

/// Across a thin part about half of a particle's samples face away; the
/// samples facing its way alone shape its surface while they are at least
/// this share. Where most face away (noise turned the particle, or it sits
/// on the far side), all of them shape it and their normals turn it round:
/// a lower share let turned particles keep their way and grow patches of
/// their own (a noisy two-holed fit came out in two components).
constexpr double kTwoSided = 0.5;
/// Height fields blended at a point: its nearest samples' (one more is
/// fetched for the radius at which the blend's weight reaches zero).
constexpr int kBlend = 8;
/// Where the blended fields' distances, unsigned, average more than this
/// share of the blend's radius, they disagree too much to blend (a concave
/// junction, a spurious zero between fields of opposite slopes) and the
/// particle is projected by moving least squares instead. At 0.1, 2.1% and
/// 2.5% of the holds of test_fit's noisy two-holed fits fall back this way,
/// and they come out right; at 0.15 they still did, with a particle 1.1 r0
/// off the true surface; with no limit the uniform one had a loop, genus 3
/// and particles up to 1.9 r0 off.
constexpr double kDisagreement = 0.1;
/// Samples in each sample's ring (see SampleSurface::hold). A ring has to
/// reach past the blend's nearest by as far as a particle is from the ring's
/// sample: with 24, 11% of the holds of a 10,000-point bunny's fit fell back
/// to the k-d tree, and 23% with noise of 1% of the diagonal (the particles
/// lie on the smoothed surface, the samples up to a spacing off it); with
/// 32, 1.2% and 6.6%; with 48, 0.1% and 1.2%, but each hold looks at more.
constexpr int kRing = 32;

/// True when a segment between two of the first `count` samples `near`
/// (all when count < 0), at most `gap` long, passes within `reach` of the point.
bool anySegmentNear(const Vec3& at, const std::vector<Vec3>& p, const std::vector<int>& near, double gap, double reach,
                    int count = -1) {
    const std::size_t m = count < 0 ? near.size() : std::min(near.size(), std::size_t(count));
    for (std::size_t a = 0; a < m; ++a)
        for (std::size_t b = a + 1; b < m; ++b) {
            const Vec3 ab = p[near[b]] - p[near[a]];
            const double len2 = ab.squaredNorm();
            if (len2 > gap * gap || len2 == 0) continue;
            const double t = std::clamp((at - p[near[a]]).dot(ab) / len2, 0.0, 1.0);
            if ((p[near[a]] + t * ab - at).squaredNorm() <= reach * reach) return true;
        }
    return false;
}

}  // namespace

bool bridged(const Vec3& at, const std::vector<Vec3>& p, const SpatialIndex& index, double gap, double reach,
             std::vector<int>& near) {
    // Inside the samples a segment between two of the nearest passes close:
    // those first, then every sample within the gap (a hundred or so, and
    // their pairs, for the points near a boundary or in a hole).
    index.nearestK(at, kBlend, near);
    if (anySegmentNear(at, p, near, gap, reach)) return true;
    index.within(at, gap, near);
    return anySegmentNear(at, p, near, gap, reach);
}

SampleSurface::SampleSurface(const std::vector<Vec3>& points, const std::vector<Vec3>& normals, int k, int threads)
    : m_p(points), m_n(normals), m_index(points), m_k(k), m_fields(points.size()),
      m_ring(points.size() * kRing, -1), m_ringReach(points.size(), 0) {
    // Fitted once per sample, not per projection: a fit relaxes for hundreds
    // of steps and projects every particle every few, and refitting 40
    // samples at every projection was two thirds of a 10,000-point fit.
    const int n = int(points.size());
    if (threads <= 0) threads = ThreadGovernor::threadsAllowed();
#pragma omp parallel num_threads(threads) if (threads > 1)
    {
        std::vector<int> near;
        std::vector<double> dist;
#pragma omp for schedule(dynamic, 256)
        for (int i = 0; i < n; ++i) {
            // one search for both: the ring is the first kRing of the field's
            // k nearest (or the field's the first k of the ring's)
            m_index.nearestK(m_p[i], std::max(m_k, kRing), near, &dist);
            const int ring = std::min<int>(kRing, int(near.size()));
            std::copy(near.begin(), near.begin() + ring, m_ring.begin() + std::ptrdiff_t(i) * kRing);
            // fewer than kRing samples in all: the ring holds every one, and
            // the nearest are always among them
            m_ringReach[i] = ring < kRing ? std::numeric_limits<double>::infinity() : dist[kRing - 1];
            near.resize(std::min<std::size_t>(m_k, near.size()));
            dist.resize(near.size());
            m_fields[i] = fitNear(m_n[i], near, dist);
        }
    }
}

/// x's kBlend + 1 nearest samples, nearest first, found among the ring of
/// sample `from`: every sample within reach(from) - |x - from| of x is in that
/// ring, so when the last of them is that near, they are the nearest of all
/// (the k-d tree's answer). False when they may not be.
bool SampleSurface::nearestFromRing(const Vec3& x, int from, std::vector<int>& near, std::vector<double>& dist) const {
    if (from < 0 || from >= int(m_p.size())) return false;
    const int* ring = m_ring.data() + std::ptrdiff_t(from) * kRing;
    std::array<std::pair<double, int>, kRing> found;
    int count = 0;
    for (int a = 0; a < kRing && ring[a] >= 0; ++a) found[count++] = {(x - m_p[ring[a]]).squaredNorm(), ring[a]};
    const int want = std::min(count, kBlend + 1);
    std::partial_sort(found.begin(), found.begin() + want, found.begin() + count);
    const double sure = m_ringReach[from] - (x - m_p[from]).norm();
    if (want < kBlend + 1 && std::isfinite(m_ringReach[from])) return false;
    if (!(std::sqrt(found[want - 1].first) <= sure)) return false;
    near.resize(want);
    dist.resize(want);
    for (int a = 0; a < want; ++a) {
        near[a] = found[a].second;
        dist[a] = std::sqrt(found[a].first);
    }
    return true;
}

/// The weighted quadratic height field over the plane of the k samples
/// nearest to `at` that face `facing`'s way (Gaussian weights, the farthest
/// at e^-2; all k when fewer than kTwoSided face it, and a zero `facing`
/// keeps all): averaging over k samples smooths the noise; the quadratic
/// term removes the inward bias a plane has on curved surfaces.
SampleSurface::HeightField SampleSurface::fitAt(const Vec3& at, const Vec3& facing, std::vector<int>& near,
                                                std::vector<double>& dist) const {
    m_index.nearestK(at, m_k, near, &dist);
    return fitNear(facing, near, dist);
}

/// fitAt's field over `near`, the k samples nearest a point, nearest first,
/// with their distances (those facing away are dropped from them).
SampleSurface::HeightField SampleSurface::fitNear(const Vec3& facing, std::vector<int>& near,
                                                  std::vector<double>& dist) const {
    if (!facing.isZero()) keepFacing(facing, near, dist);
    const double h2 = std::max(dist.back() * dist.back(), 1e-300) / 2;
    std::vector<double> w(near.size());
    Vec3 centroid = Vec3::Zero(), orient = Vec3::Zero();
    double total = 0;
    for (std::size_t a = 0; a < near.size(); ++a) {
        w[a] = std::exp(-dist[a] * dist[a] / h2);
        centroid += w[a] * m_p[near[a]];
        orient += w[a] * m_n[near[a]];
        total += w[a];
    }
    centroid /= total;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (std::size_t a = 0; a < near.size(); ++a) {
        const Vec3 d = m_p[near[a]] - centroid;
        cov += w[a] * d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
    eig.computeDirect(cov);
    HeightField f;
    f.origin = centroid;
    f.n = eig.eigenvectors().col(0).normalized();
    if (f.n.dot(orient) < 0) f.n = -f.n;
    f.t1 = eig.eigenvectors().col(2).normalized();
    f.t2 = f.n.cross(f.t1);
    f.scale = std::sqrt(2 * h2);
    Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
    for (std::size_t a = 0; a < near.size(); ++a) {
        const Vec3 d = (m_p[near[a]] - centroid) / f.scale;
        const double u = d.dot(f.t1), v = d.dot(f.t2);
        Eigen::Matrix<double, 6, 1> row;
        row << 1, u, v, u * u, u * v, v * v;
        ata += w[a] * row * row.transpose();
        atb += w[a] * d.dot(f.n) * row;
    }
    const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> solve(ata);
    const Eigen::Matrix<double, 6, 1> c = solve.solve(atb);
    // too few samples or too flat a spread for a quadric: the plane
    f.flat = solve.info() != Eigen::Success || !c.allFinite() || solve.rcond() < 1e-10;
    if (!f.flat)
        for (int j = 0; j < 6; ++j) f.c[j] = c[j];
    return f;
}

SampleSurface::HeightField::Over SampleSurface::HeightField::over(const Vec3& x) const {
    Over o;
    o.d = (x - origin) / scale;
    o.u = o.d.dot(t1);
    o.v = o.d.dot(t2);
    o.h = c[0] + c[1] * o.u + c[2] * o.v + c[3] * o.u * o.u + c[4] * o.u * o.v + c[5] * o.v * o.v;
    const double hu = c[1] + 2 * c[3] * o.u + c[4] * o.v, hv = c[2] + c[4] * o.u + 2 * c[5] * o.v;
    o.up = n - hu * t1 - hv * t2;
    return o;
}

double SampleSurface::HeightField::offset(const Vec3& x, Vec3& normal) const {
    if (flat) {
        normal = n;
        return (x - origin).dot(n);
    }
    const Over o = over(x);
    const double slope = o.up.norm();
    normal = o.up / slope;
    return scale * (o.d.dot(n) - o.h) / slope;   // to first order, the distance to the height field
}

void SampleSurface::HeightField::project(Vec3& x, Vec3& normal) const {
    if (flat) {
        x -= (x - origin).dot(n) * n;
        normal = n;
        return;
    }
    const Over o = over(x);
    x = origin + scale * (o.u * t1 + o.v * t2 + o.h * n);
    normal = o.up.normalized();
}

void SampleSurface::keepInRegion(Vec3& x) const {
    std::vector<int> near;
    if (m_gap > 0)
        for (int pull = 0; pull < 4 && !bridged(x, m_p, m_index, m_gap, m_reach, near); ++pull)
            x = 0.5 * (x + m_p[m_index.nearest(x)]);
}

void SampleSurface::contain(Vec3& x) const {
    if (!(m_contain > 0)) return;
    double d = 0;
    const int k = m_index.nearest(x, &d);
    if (d > m_contain) x = m_p[k] + (x - m_p[k]) * (m_contain / d);
}

Vec3 SampleSurface::project(Vec3& x, const Vec3* facing) const {
    keepInRegion(x);
    // Moving least squares: a field fitted around x itself, twice, the second
    // time around the point the first put on the surface.
    Vec3 normal = facing ? *facing : Vec3::Zero();
    std::vector<int> near;
    std::vector<double> dist;
    for (int pass = 0; pass < 2; ++pass) fitAt(x, facing ? normal : Vec3::Zero(), near, dist).project(x, normal);
    contain(x);
    return normal;
}

Vec3 SampleSurface::hold(Vec3& x, const Vec3& facing, int* lastNearest) const {
    // The zero set of a partition of unity over the nearest samples' fields:
    // their signed distances, weighted by (1 - d^2/R^2)^2 falling to zero at
    // the next sample out (so the surface does not jump where one sample
    // gives way to another). x moves along the blended normal by the
    // blended distance, twice, with the same samples (the first move was
    // along the normal, by a fraction of the spacing). A point on the
    // surface stays where it is: a blend of the fields' own projections
    // would move it sideways, by as much as their frames differ, at every
    // hold, and the particles drifted into clusters and tears.
    thread_local std::vector<int> near;
    thread_local std::vector<double> dist;
    if (!lastNearest || !nearestFromRing(x, *lastNearest, near, dist)) m_index.nearestK(x, kBlend + 1, near, &dist);
    if (lastNearest && !near.empty()) *lastNearest = near.front();
    // keepInRegion's first test is on these same nearest kBlend: when it
    // passes, keepInRegion would leave x alone (its own search for them was
    // a sixth of a 10,000-point fit); otherwise it decides, and the search
    // is redone where it put x
    if (m_gap > 0 && !anySegmentNear(x, m_p, near, m_gap, m_reach, kBlend)) {
        keepInRegion(x);
        m_index.nearestK(x, kBlend + 1, near, &dist);
    }
    const double r2 = std::max(dist.back() * dist.back(), 1e-300);
    if (near.size() > 1) {
        near.pop_back();
        dist.pop_back();
    }
    // Fields facing both ways cancel in the blend: where most of the nearest
    // samples face away (the particle turned, or its few nearest are a thin
    // part's far side) moving least squares over all k decides.
    if (!keepFacing(facing, near, dist)) return project(x, &facing);
    Vec3 normal = facing;
    const Vec3 start = x;
    for (int pass = 0; pass < 2; ++pass) {
        Vec3 turned = Vec3::Zero();
        double off = 0, spread = 0, total = 0;
        for (int j : near) {
            const double t = std::max(0.0, 1 - (x - m_p[j]).squaredNorm() / r2), w = t * t + 1e-12;
            Vec3 n;
            const double o = m_fields[j].offset(x, n);
            off += w * o;
            spread += w * std::abs(o);
            turned += w * n;
            total += w;
        }
        if (pass == 0 && spread / total > kDisagreement * std::sqrt(r2)) {   // see kDisagreement
            x = start;
            return project(x, &facing);
        }
        normal = turned.normalized();
        x -= (off / total) * normal;
    }
    // x moved a fraction of the spacing: when one of the samples it was
    // held by is within the containment, so is the nearest, and the search
    // for it (a third of a hold's k-d tree time) is not needed
    double nearest = 1e300;
    for (int j : near) nearest = std::min(nearest, (x - m_p[j]).squaredNorm());
    if (!(nearest <= m_contain * m_contain)) contain(x);
    return normal;
}

/// Drops the samples (nearest first, with their distances) whose normals
/// face away from `facing`, unless too few face its way (kTwoSided): then
/// keeps all and returns false.
bool SampleSurface::keepFacing(const Vec3& facing, std::vector<int>& near, std::vector<double>& dist) const {
    const auto faces = [&](int j) { return m_n[j].dot(facing) > 0; };
    const double share = double(std::count_if(near.begin(), near.end(), faces)) / double(near.size());
    if (share < kTwoSided) return false;
    std::size_t kept = 0;
    for (std::size_t a = 0; a < near.size(); ++a)
        if (faces(near[a])) {
            near[kept] = near[a];
            dist[kept++] = dist[a];
        }
    near.resize(kept);
    dist.resize(kept);
    return true;
}

}  // namespace surfel::model
