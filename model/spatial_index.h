// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// A k-d tree over a fixed point set (nanoflann), for the queries the solver's
/// cell grid does not serve: radius searches around arbitrary points and
/// "is any other point inside this sphere" tests.

#include <Eigen/Core>
#include <memory>
#include <vector>

namespace surfel::model {

class SpatialIndex {
public:
    explicit SpatialIndex(const std::vector<Eigen::Vector3d>& points);
    ~SpatialIndex();
    SpatialIndex(const SpatialIndex&) = delete;
    SpatialIndex& operator=(const SpatialIndex&) = delete;

    /// Indices of the points strictly closer than `radius` to `centre`.
    void within(const Eigen::Vector3d& centre, double radius, std::vector<int>& out) const;
    /// True when a point other than those in `except` lies strictly closer than
    /// `radius` to `centre`; stops at the first one.
    bool anyWithin(const Eigen::Vector3d& centre, double radius, const int* except, int exceptCount) const;
    /// Index of the nearest point, or -1 when empty.
    int nearest(const Eigen::Vector3d& q, double* distance = nullptr) const;

    const std::vector<Eigen::Vector3d>& points() const { return m_points; }

private:
    struct Tree;
    std::vector<Eigen::Vector3d> m_points;
    std::unique_ptr<Tree> m_tree;
};

}  // namespace surfel::model
