// SPDX-License-Identifier: GPL-3.0-or-later
#include "spatial_index.h"

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>

namespace surfel::model {

namespace {

struct Cloud {
    const std::vector<Eigen::Vector3d>* pts;
    std::size_t kdtree_get_point_count() const { return pts->size(); }
    double kdtree_get_pt(std::size_t i, std::size_t d) const { return (*pts)[i][int(d)]; }
    template <class Box>
    bool kdtree_get_bbox(Box&) const { return false; }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3, int>;

/// Result set that stops at the first point inside the radius not in `except`.
struct AnyInside {
    using DistanceType = double;
    using IndexType = int;
    double radius2;
    const int* except;
    int exceptCount;
    const std::function<bool(int)>* counts = nullptr;
    bool found = false;
    std::size_t size() const { return found ? 1 : 0; }
    bool full() const { return true; }
    double worstDist() const { return radius2; }
    bool addPoint(double d2, int index) {
        if (d2 >= radius2) return true;
        for (int k = 0; k < exceptCount; ++k)
            if (except[k] == index) return true;
        if (counts && !(*counts)(index)) return true;
        found = true;
        return false;
    }
};

/// Collects every index inside the radius.
struct AllInside {
    using DistanceType = double;
    using IndexType = int;
    double radius2;
    std::vector<int>* out;
    std::size_t size() const { return out->size(); }
    bool full() const { return true; }
    double worstDist() const { return radius2; }
    bool addPoint(double d2, int index) {
        if (d2 < radius2) out->push_back(index);
        return true;
    }
};

}  // namespace

struct SpatialIndex::Tree {
    Cloud cloud;
    surfel::model::Tree tree;
    explicit Tree(const std::vector<Eigen::Vector3d>* p)
        : cloud{p}, tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(12)) {
        tree.buildIndex();
    }
};

SpatialIndex::SpatialIndex(const std::vector<Eigen::Vector3d>& points)
    : m_points(points), m_tree(std::make_unique<Tree>(&m_points)) {}

SpatialIndex::~SpatialIndex() = default;

void SpatialIndex::within(const Eigen::Vector3d& c, double radius, std::vector<int>& out) const {
    out.clear();
    if (m_points.empty()) return;
    AllInside rs{radius * radius, &out};
    m_tree->tree.findNeighbors(rs, c.data(), nanoflann::SearchParams());
}

bool SpatialIndex::anyWithin(const Eigen::Vector3d& c, double radius, const int* except, int exceptCount,
                             const std::function<bool(int)>& counts) const {
    if (m_points.empty()) return false;
    AnyInside rs{radius * radius, except, exceptCount, counts ? &counts : nullptr};
    m_tree->tree.findNeighbors(rs, c.data(), nanoflann::SearchParams());
    return rs.found;
}

void SpatialIndex::nearestK(const Eigen::Vector3d& q, int k, std::vector<int>& out,
                            std::vector<double>* distances) const {
    k = std::min<int>(k, int(m_points.size()));
    out.resize(std::max(0, k));
    std::vector<double> d2(out.size());
    if (k > 0) {
        nanoflann::KNNResultSet<double, int> rs{std::size_t(k)};
        rs.init(out.data(), d2.data());
        m_tree->tree.findNeighbors(rs, q.data(), nanoflann::SearchParams());
        out.resize(rs.size());
        d2.resize(rs.size());
    }
    if (distances) {
        distances->resize(d2.size());
        for (std::size_t i = 0; i < d2.size(); ++i) (*distances)[i] = std::sqrt(d2[i]);
    }
}

int SpatialIndex::nearest(const Eigen::Vector3d& q, double* distance) const {
    if (m_points.empty()) return -1;
    int index = -1;
    double d2 = 0;
    nanoflann::KNNResultSet<double, int> rs(1);
    rs.init(&index, &d2);
    m_tree->tree.findNeighbors(rs, q.data(), nanoflann::SearchParams());
    if (distance) *distance = std::sqrt(d2);
    return index;
}

std::int64_t PointGrid::cell(double x) const { return std::int64_t(std::floor(x / m_cell)); }

std::uint64_t PointGrid::key(std::int64_t x, std::int64_t y, std::int64_t z) const {
    // 21 bits a coordinate: distinct keys over two million cells in every direction
    return (std::uint64_t(x & 0x1FFFFF) << 42) | (std::uint64_t(y & 0x1FFFFF) << 21) | std::uint64_t(z & 0x1FFFFF);
}

void PointGrid::add(const Eigen::Vector3d& p) {
    m_cells[key(cell(p.x()), cell(p.y()), cell(p.z()))].push_back(p);
    ++m_count;
}

bool PointGrid::anyWithin(const Eigen::Vector3d& at, double radius) const {
    if (m_count == 0) return false;
    const std::int64_t cx = cell(at.x()), cy = cell(at.y()), cz = cell(at.z());
    for (std::int64_t dx = -1; dx <= 1; ++dx)
        for (std::int64_t dy = -1; dy <= 1; ++dy)
            for (std::int64_t dz = -1; dz <= 1; ++dz) {
                const auto it = m_cells.find(key(cx + dx, cy + dy, cz + dz));
                if (it == m_cells.end()) continue;
                for (const Eigen::Vector3d& q : it->second)
                    if ((q - at).squaredNorm() < radius * radius) return true;
            }
    return false;
}

}  // namespace surfel::model
