// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// The surface a set of oriented samples describes, for holding particles to
/// it while a fit relaxes: each sample carries a quadratic height field fitted
/// once to its neighbourhood, and a point is projected onto the blend of the
/// height fields of the samples around it.

#include "spatial_index.h"
#include "particles.h"

#include <array>
#include <vector>

namespace surfel::model {

/// True when the point lies within `reach` of a segment joining two samples
/// at most `gap` apart: inside the samples, or in a gap they bridge. Beyond
/// a boundary, or deeper into a hole than the chords of length `gap` reach,
/// no such segment passes. `near` is scratch space.
bool bridged(const Vec3& at, const std::vector<Vec3>& p, const SpatialIndex& index, double gap, double reach,
             std::vector<int>& near);

class SampleSurface {
public:
    /// Fits every sample's height field to its k nearest samples (on up to
    /// `threads` threads; 0: all). The points and normals must outlive this.
    SampleSurface(const std::vector<Vec3>& points, const std::vector<Vec3>& normals, int k, int threads);

    /// An open surface's region: points farther than `reach` from every
    /// segment of samples at most `gap` apart are pulled back towards their
    /// nearest sample before they are projected (the quadric extrapolates
    /// past a rim, and the particles of a free edge drift out along it).
    void setRegion(double gap, double reach) {
        m_gap = gap;
        m_reach = reach;
    }
    /// Nothing the surface holds lies farther than `limit` from its nearest
    /// sample: past the samples the quadric extrapolates, and particles
    /// relaxing along it drift out as far as their spacing pushes them.
    void setContainment(double limit) { m_contain = limit; }

    /// Moves x onto the surface and returns the unit normal there, by
    /// moving least squares: a height field fitted to the samples around x
    /// (twice). With a `facing` direction (the particle's own normal), only
    /// samples whose normals face that way shape the surface: across a part
    /// thinner than the neighbourhood (an ear, a fin) the nearest samples
    /// include the far side, and a surface through both sides is their
    /// middle. For points off the surface: new particles, seeds.
    Vec3 project(Vec3& x, const Vec3* facing = nullptr) const;

    /// The same for a particle already on the surface, a few times faster:
    /// onto the blend of the height fields fitted once around its nearest
    /// samples. Away from the samples the blend has zeros of its own, where
    /// fields of different slopes cancel (a noisy two-holed fit grew a sheet
    /// inside itself, 2-3 r0 deep, when new particles were placed with it).
    /// `lastNearest`, when given, is the sample nearest x at its last hold (-1:
    /// none yet), and is set to the one nearest now: a held particle moves a
    /// fraction of the spacing between holds, and its samples are then found
    /// among that sample's ring of neighbours instead of in the k-d tree.
    Vec3 hold(Vec3& x, const Vec3& facing, int* lastNearest = nullptr) const;

    const SpatialIndex& index() const { return m_index; }

private:
    /// h(u, v) = c0 + c1 u + c2 v + c3 u^2 + c4 uv + c5 v^2 over the frame
    /// (t1, t2, n) at `origin`, in units of `scale`; a plane when `flat`.
    struct HeightField {
        Vec3 origin, t1, t2, n;
        double scale = 1;
        std::array<double, 6> c{};
        bool flat = true;
        /// Signed distance from x to the height field (positive on the side
        /// n points to), and the field's normal below x.
        double offset(const Vec3& x, Vec3& normal) const;
        /// Moves x onto the height field along n; the field's normal there.
        void project(Vec3& x, Vec3& normal) const;

    private:
        /// Where x lies over the field: its offset from the origin in units
        /// of scale (d), its coordinates (u, v), the height there and the
        /// field's upward normal, not normalised.
        struct Over {
            Vec3 d, up;
            double u, v, h;
        };
        Over over(const Vec3& x) const;
    };

    HeightField fitAt(const Vec3& at, const Vec3& facing, std::vector<int>& near, std::vector<double>& dist) const;
    HeightField fitNear(const Vec3& facing, std::vector<int>& near, std::vector<double>& dist) const;
    void keepInRegion(Vec3& x) const;
    void contain(Vec3& x) const;
    bool keepFacing(const Vec3& facing, std::vector<int>& near, std::vector<double>& dist) const;
    bool nearestFromRing(const Vec3& x, int from, std::vector<int>& near, std::vector<double>& dist) const;

    const std::vector<Vec3>& m_p;
    const std::vector<Vec3>& m_n;
    SpatialIndex m_index;
    int m_k;
    std::vector<HeightField> m_fields;
    /// Each sample's kRing nearest samples (itself first), and the distance
    /// to the farthest of them.
    std::vector<int> m_ring;
    std::vector<double> m_ringReach;
    double m_gap = 0, m_reach = 0, m_contain = 0;
};

}  // namespace surfel::model
