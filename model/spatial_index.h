// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// A k-d tree over a fixed point set (nanoflann), for the queries the solver's
/// cell grid does not serve: radius searches around arbitrary points and
/// "is any other point inside this sphere" tests.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <unordered_map>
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
    /// True when a point other than those in `except` (and, when `counts` is
    /// given, one it is true for) lies strictly closer than `radius` to
    /// `centre`; stops at the first one.
    bool anyWithin(const Eigen::Vector3d& centre, double radius, const int* except, int exceptCount,
                   const std::function<bool(int)>& counts = {}) const;
    /// The k nearest points (fewer when the set is smaller), nearest first;
    /// `distances` (optional) receives their distances.
    void nearestK(const Eigen::Vector3d& q, int k, std::vector<int>& out,
                  std::vector<double>* distances = nullptr) const;
    /// Index of the nearest point, or -1 when empty.
    int nearest(const Eigen::Vector3d& q, double* distance = nullptr) const;

    const std::vector<Eigen::Vector3d>& points() const { return m_points; }

private:
    struct Tree;
    std::vector<Eigen::Vector3d> m_points;
    std::unique_ptr<Tree> m_tree;
};

/// Points added one at a time, for "is anything this close" while a set
/// grows (a nanoflann tree is static; rebuilding it per insertion is
/// quadratic). A hash grid with cells as large as the largest query radius
/// answers from the 27 cells around the query.
class PointGrid {
public:
    explicit PointGrid(double cell) : m_cell(cell) {}
    void add(const Eigen::Vector3d& p);
    /// True when an added point lies strictly closer than radius (<= cell).
    bool anyWithin(const Eigen::Vector3d& at, double radius) const;
    std::size_t size() const { return m_count; }

private:
    std::uint64_t key(std::int64_t x, std::int64_t y, std::int64_t z) const;
    std::int64_t cell(double x) const;
    double m_cell;
    std::size_t m_count = 0;
    std::unordered_map<std::uint64_t, std::vector<Eigen::Vector3d>> m_cells;
};

}  // namespace surfel::model
