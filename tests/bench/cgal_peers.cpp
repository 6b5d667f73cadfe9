// SPDX-License-Identifier: GPL-3.0-or-later
#include "cgal_peers.h"

#include <CGAL/Advancing_front_surface_reconstruction.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/compute_average_spacing.h>
#include <CGAL/jet_estimate_normals.h>
#include <CGAL/mst_orient_normals.h>
#include <CGAL/poisson_surface_reconstruction.h>
#include <CGAL/property_map.h>

#include <array>
#include <chrono>
#include <exception>
#include <utility>

namespace surfel::bench {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Vector = Kernel::Vector_3;
using PointNormal = std::pair<Point, Vector>;
using PointMap = CGAL::First_of_pair_property_map<PointNormal>;
using NormalMap = CGAL::Second_of_pair_property_map<PointNormal>;
constexpr int kNeighbours = 18;

double since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

model::Mesh toMesh(const CGAL::Surface_mesh<Point>& sm) {
    model::Mesh m;
    std::vector<int> index(sm.number_of_vertices() + sm.number_of_removed_vertices(), -1);
    for (auto v : sm.vertices()) {
        index[v.idx()] = int(m.vertices.size());
        const Point& p = sm.point(v);
        m.vertices.emplace_back(p.x(), p.y(), p.z());
    }
    for (auto f : sm.faces()) {
        std::vector<int> corners;
        for (auto v : sm.vertices_around_face(sm.halfedge(f))) corners.push_back(index[v.idx()]);
        for (std::size_t k = 1; k + 1 < corners.size(); ++k) m.faces.push_back({corners[0], corners[k], corners[k + 1]});
    }
    return m;
}

}  // namespace

bool havePeers() { return true; }

PeerResult poisson(const std::vector<model::Vec3>& points, const std::vector<model::Vec3>& normals) {
    PeerResult r;
    const auto t0 = std::chrono::steady_clock::now();
    try {
        std::vector<PointNormal> pn;
        for (std::size_t i = 0; i < points.size(); ++i) {
            const model::Vec3 n = i < normals.size() ? normals[i] : model::Vec3::Zero();
            pn.emplace_back(Point(points[i].x(), points[i].y(), points[i].z()), Vector(n.x(), n.y(), n.z()));
        }
        const auto params = CGAL::parameters::point_map(PointMap()).normal_map(NormalMap());
        if (normals.size() != points.size()) {
            CGAL::jet_estimate_normals<CGAL::Sequential_tag>(pn, kNeighbours, params);
            pn.erase(CGAL::mst_orient_normals(pn, kNeighbours, params), pn.end());
        }
        const double spacing = CGAL::compute_average_spacing<CGAL::Sequential_tag>(pn, 6, params);
        CGAL::Surface_mesh<Point> out;
        if (!CGAL::poisson_surface_reconstruction_delaunay(pn.begin(), pn.end(), PointMap(), NormalMap(), out, spacing)) {
            r.error = "Poisson reconstruction failed";
        } else {
            r.mesh = toMesh(out);
            r.ran = true;
        }
    } catch (const std::exception& e) {
        r.error = e.what();
    }
    r.seconds = since(t0);
    return r;
}

PeerResult advancingFront(const std::vector<model::Vec3>& points) {
    PeerResult r;
    const auto t0 = std::chrono::steady_clock::now();
    try {
        std::vector<Point> pts;
        for (const model::Vec3& p : points) pts.emplace_back(p.x(), p.y(), p.z());
        std::vector<std::array<std::size_t, 3>> facets;
        CGAL::advancing_front_surface_reconstruction(pts.begin(), pts.end(), std::back_inserter(facets));
        r.mesh.vertices = points;
        for (const auto& f : facets) r.mesh.faces.push_back({int(f[0]), int(f[1]), int(f[2])});
        r.ran = true;
    } catch (const std::exception& e) {
        r.error = e.what();
    }
    r.seconds = since(t0);
    return r;
}

}  // namespace surfel::bench
