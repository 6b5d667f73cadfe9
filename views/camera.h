// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// An orbit camera: a target point, a distance, yaw and pitch, a vertical
/// field of view. Pure math (no GL, no Qt) so views and tests share it.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace surfel::views {

using Vec3 = Eigen::Vector3d;
using Mat4 = Eigen::Matrix4d;

struct Camera {
    Vec3 target = Vec3::Zero();
    double distance = 10;
    double yaw = 0.5;      ///< radians about +z
    double pitch = 0.45;   ///< radians above the x-y plane
    double fovY = 0.7;     ///< radians
    int width = 300, height = 300;

    Vec3 eye() const;
    Vec3 forward() const { return (target - eye()).normalized(); }
    Mat4 view() const;
    Mat4 projection() const;
    /// Near and far planes around the target, scaled by the distance.
    double nearPlane() const { return 0.01 * distance; }
    double farPlane() const { return 100 * distance; }

    /// Frames an axis-aligned box: target at its centre, distance so it fits.
    void frame(const Vec3& lo, const Vec3& hi);
    /// Pixel (origin top-left) and view depth of a world point.
    Eigen::Vector3d project(const Vec3& world) const;
    /// World-space ray through a pixel: origin (the eye) and unit direction.
    void ray(double px, double py, Vec3& origin, Vec3& direction) const;

    void orbit(double dYaw, double dPitch);
    /// Zoom by a factor (< 1 closer).
    void zoom(double factor) { distance = std::max(1e-6, distance * factor); }
};

}  // namespace surfel::views
