// Basic types of the ROS-free estimation core: vectors, the state layout of the two motion models, angles.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace dkff_localization {
namespace core {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;
using Vector2 = Eigen::Vector2d;
using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;
using Isometry3 = Eigen::Isometry3d;
/// Read-only views that bind to any contiguous vector or column-major matrix without a copy.
using ConstVectorRef = Eigen::Ref<const Vector>;
using ConstMatrixRef = Eigen::Ref<const Matrix>;

/// Where each physical quantity sits in a motion model's state vector; -1 where the model lacks it.
/// Filter3D (paper eq 5): x y z vx vy vz yaw yaw_rate alpha alpha_rate phi c0 c1.
/// Filter2D (paper eq 6): x y vx vy yaw yaw_rate phi.
/// Positions [m] and velocities [m/s] are in the map frame (ENU); yaw [rad] from the map x axis;
/// alpha [rad] is the climb angle, positive nose up (ROS pitch = -alpha); phi [rad] the front wheel angle;
/// c0 [1/m] and c1 [1/m^2] the vertical clothoid parameters (eq 2-4).
struct StateIndex {
  int size = 0;
  int x = -1, y = -1, z = -1;
  int vx = -1, vy = -1, vz = -1;
  int yaw = -1, yaw_rate = -1;
  int alpha = -1, alpha_rate = -1;
  int phi = -1;
  int c0 = -1, c1 = -1;

  static StateIndex filter3d();
  static StateIndex filter2d();
  static bool has(int i) { return i >= 0; }
};

inline StateIndex StateIndex::filter3d() {
  StateIndex s;
  s.size = 13;
  s.x = 0, s.y = 1, s.z = 2, s.vx = 3, s.vy = 4, s.vz = 5, s.yaw = 6, s.yaw_rate = 7, s.alpha = 8,
  s.alpha_rate = 9, s.phi = 10, s.c0 = 11, s.c1 = 12;
  return s;
}

inline StateIndex StateIndex::filter2d() {
  StateIndex s;
  s.size = 7;
  s.x = 0, s.y = 1, s.vx = 2, s.vy = 3, s.yaw = 4, s.yaw_rate = 5, s.phi = 6;
  return s;
}

/// Wraps an angle to (-pi, pi].
double wrapAngle(double angle_rad);

/// Whether the values v[0, size) are all finite: v - v is 0 for a finite v and NaN otherwise, so one sum
/// tests them all without a branch per value. Size > 0 makes the size a compile-time constant (the loop
/// unrolls; size_rt is then ignored).
template <int Size = 0>
bool allFiniteValues(const double* v, Eigen::Index size_rt) {
  const Eigen::Index size = Size > 0 ? Size : size_rt;
  double s[4] = {0.0, 0.0, 0.0, 0.0};  // four independent sums: no chain of dependent additions
  Eigen::Index i = 0;
  for (; i + 4 <= size; i += 4) {
    for (int j = 0; j < 4; ++j) s[j] += v[i + j] - v[i + j];
  }
  for (; i < size; ++i) s[0] += v[i] - v[i];
  return s[0] + s[1] + s[2] + s[3] == 0.0;
}

/// Whether every coefficient of A is finite (allFiniteValues; Eigen's allFinite() exits early per
/// coefficient and does not vectorize, and the filter tests several 13 x 13 matrices per epoch).
template <typename Derived>
bool allFiniteCoeffs(const Eigen::DenseBase<Derived>& A) {
  const typename Derived::PlainObject& plain = A.derived();
  return allFiniteValues(plain.data(), plain.size());
}

}  // namespace core
}  // namespace dkff_localization
