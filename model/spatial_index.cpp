// SPDX-License-Identifier: GPL-3.0-or-later
#include "spatial_index.h"

#include <nanoflann.hpp>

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
    bool found = false;
    std::size_t size() const { return found ? 1 : 0; }
    bool full() const { return true; }
    double worstDist() const { return radius2; }
    bool addPoint(double d2, int index) {
        if (d2 >= radius2) return true;
        for (int k = 0; k < exceptCount; ++k)
            if (except[k] == index) return true;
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

bool SpatialIndex::anyWithin(const Eigen::Vector3d& c, double radius, const int* except, int exceptCount) const {
    if (m_points.empty()) return false;
    AnyInside rs{radius * radius, except, exceptCount};
    m_tree->tree.findNeighbors(rs, c.data(), nanoflann::SearchParams());
    return rs.found;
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

}  // namespace surfel::model
