#include "dkff_localization/core/measurements/vehicle_pose.h"

#include <cmath>

namespace dkff_localization {
namespace core {

VehiclePose VehiclePose::fromState(const Vector& x, const StateIndex& idx) {
  VehiclePose pose;
  pose.col_x = idx.x, pose.col_y = idx.y, pose.col_z = idx.z, pose.col_yaw = idx.yaw,
  pose.col_alpha = idx.alpha;
  pose.p = Vector3(x(idx.x), x(idx.y), StateIndex::has(idx.z) ? x(idx.z) : 0.0);
  const double yaw = x(idx.yaw);
  const double alpha = StateIndex::has(idx.alpha) ? x(idx.alpha) : 0.0;
  const double c = std::cos(yaw), s = std::sin(yaw), ca = std::cos(alpha), sa = std::sin(alpha);
  // R = Rz(yaw) Ry(-alpha) written out (the climb angle is a rotation about base y with the opposite sign
  // of ROS pitch), with its two partial derivatives.
  pose.R << c * ca, -s, -c * sa, s * ca, c, -s * sa, sa, 0.0, ca;
  pose.dR_dyaw << -s * ca, -c, s * sa, c * ca, -s, -c * sa, 0.0, 0.0, 0.0;
  if (StateIndex::has(idx.alpha))
    pose.dR_dalpha << -c * sa, 0.0, -c * ca, -s * sa, 0.0, -s * ca, ca, 0.0, -sa;
  return pose;
}

Isometry3 VehiclePose::mapTBase() const {
  Isometry3 T = Isometry3::Identity();
  T.linear() = R;
  T.translation() = p;
  return T;
}

void VehiclePose::toMapJacobian(const Vector3& q_base_m, Eigen::Ref<Matrix> J) const {
  J.col(col_x) = Vector3::UnitX();
  J.col(col_y) = Vector3::UnitY();
  if (col_z >= 0) J.col(col_z) = Vector3::UnitZ();
  J.col(col_yaw) = dR_dyaw * q_base_m;
  if (col_alpha >= 0) J.col(col_alpha) = dR_dalpha * q_base_m;
}

void VehiclePose::toBaseJacobian(const Vector3& X_map_m, Eigen::Ref<Matrix> J) const {
  const Vector3 d = X_map_m - p;
  const Matrix3 Rt = R.transpose();
  J.col(col_x) = -Rt.col(0);
  J.col(col_y) = -Rt.col(1);
  if (col_z >= 0) J.col(col_z) = -Rt.col(2);
  J.col(col_yaw) = dR_dyaw.transpose() * d;
  if (col_alpha >= 0) J.col(col_alpha) = dR_dalpha.transpose() * d;
}

bool isUsableState(const Vector& x, const StateIndex& idx) {
  // Every layout the models accept has a horizontal pose; z and alpha are optional (0 when absent).
  const bool has_pose = StateIndex::has(idx.x) && StateIndex::has(idx.y) && StateIndex::has(idx.yaw);
  return has_pose && x.size() == idx.size && x.allFinite();
}

}  // namespace core
}  // namespace dkff_localization
