// SPDX-License-Identifier: GPL-3.0-or-later
#include "camera.h"

#include <algorithm>
#include <cmath>

namespace surfel::views {

Vec3 Camera::eye() const {
    const Vec3 dir(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch));
    return target + distance * dir;
}

Mat4 Camera::view() const {
    const Vec3 e = eye(), f = (target - e).normalized();
    const Vec3 up = std::abs(f.z()) > 0.999 ? Vec3::UnitY() : Vec3::UnitZ();
    const Vec3 s = f.cross(up).normalized(), u = s.cross(f);
    Mat4 m = Mat4::Identity();
    m.block<1, 3>(0, 0) = s.transpose();
    m.block<1, 3>(1, 0) = u.transpose();
    m.block<1, 3>(2, 0) = -f.transpose();
    m(0, 3) = -s.dot(e);
    m(1, 3) = -u.dot(e);
    m(2, 3) = f.dot(e);
    return m;
}

Mat4 Camera::projection() const {
    const double aspect = double(std::max(1, width)) / std::max(1, height);
    const double t = 1 / std::tan(0.5 * fovY), n = nearPlane(), f = farPlane();
    Mat4 m = Mat4::Zero();
    m(0, 0) = t / aspect;
    m(1, 1) = t;
    m(2, 2) = (f + n) / (n - f);
    m(2, 3) = 2 * f * n / (n - f);
    m(3, 2) = -1;
    return m;
}

void Camera::frame(const Vec3& lo, const Vec3& hi) {
    target = 0.5 * (lo + hi);
    const double radius = std::max(1e-6, 0.5 * (hi - lo).norm());
    const double aspect = double(std::max(1, width)) / std::max(1, height);
    const double half = 0.5 * fovY * std::min(1.0, aspect);
    distance = 1.1 * radius / std::sin(half);
}

Eigen::Vector3d Camera::project(const Vec3& world) const {
    const Eigen::Vector4d v = view() * world.homogeneous();
    const Eigen::Vector4d c = projection() * v;
    const double x = c.x() / c.w(), y = c.y() / c.w();
    return {(x + 1) * 0.5 * width, (1 - y) * 0.5 * height, -v.z()};
}

void Camera::ray(double px, double py, Vec3& origin, Vec3& direction) const {
    const double aspect = double(std::max(1, width)) / std::max(1, height);
    const double t = std::tan(0.5 * fovY);
    const double x = (2 * px / width - 1) * t * aspect, y = (1 - 2 * py / height) * t;
    const Mat4 inv = view().inverse();
    origin = eye();
    direction = (inv.block<3, 3>(0, 0) * Vec3(x, y, -1)).normalized();
}

void Camera::orbit(double dYaw, double dPitch) {
    yaw += dYaw;
    pitch = std::clamp(pitch + dPitch, -1.55, 1.55);
}

}  // namespace surfel::views
