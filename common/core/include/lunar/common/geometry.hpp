#pragma once
/// Vectors, quaternions (Hamilton, scalar first, q_IB rotates body into inertial) and the
/// small rotation helpers every core needs.

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <array>
#include <cmath>

namespace lunar {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;  ///< Eigen's quaternion is Hamilton; we store it scalar first.

/// Unit quaternion of the rotation vector theta_rad (axis * angle), exact for any angle.
inline Quat quat_from_rotvec(const Vec3& theta_rad) {
  const double angle = theta_rad.norm();
  if (angle < 1e-12) {
    // Second-order series keeps small increments exact to rounding.
    Quat q(1.0 - angle * angle / 8.0, 0.5 * theta_rad.x(), 0.5 * theta_rad.y(), 0.5 * theta_rad.z());
    return q.normalized();
  }
  const Vec3 axis = theta_rad / angle;
  return Quat(Eigen::AngleAxisd(angle, axis));
}

/// Rotation vector (axis * angle, angle in [0, pi]) of a unit quaternion.
inline Vec3 rotvec_from_quat(const Quat& q_in) {
  Quat q = q_in.w() < 0.0 ? Quat(-q_in.w(), -q_in.x(), -q_in.y(), -q_in.z()) : q_in;
  const Vec3 v(q.x(), q.y(), q.z());
  const double s = v.norm();
  if (s < 1e-12) {
    return 2.0 * v;
  }
  const double angle = 2.0 * std::atan2(s, q.w());
  return v * (angle / s);
}

/// Array [w, x, y, z] from a quaternion.
inline std::array<double, 4> to_array(const Quat& q) {
  return {q.w(), q.x(), q.y(), q.z()};
}
/// Quaternion from an array [w, x, y, z].
inline Quat quat_from_array(const std::array<double, 4>& a) {
  return Quat(a[0], a[1], a[2], a[3]);
}
inline std::array<double, 3> to_array(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}
inline Vec3 vec_from_array(const std::array<double, 3>& a) {
  return Vec3(a[0], a[1], a[2]);
}

/// True when every component is finite.
inline bool all_finite(const Vec3& v) {
  return v.allFinite();
}

/// Quaternion rotating the unit vector a onto the unit vector b by the shortest arc.
inline Quat quat_between(const Vec3& a, const Vec3& b) {
  return Quat::FromTwoVectors(a, b);
}

}  // namespace lunar
