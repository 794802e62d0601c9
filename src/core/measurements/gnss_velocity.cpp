#include "dkff_localization/core/measurements/gnss_velocity.h"

#include <cmath>

#include "dkff_localization/core/measurements/vehicle_pose.h"

namespace dkff_localization {
namespace core {

GnssVelocity::GnssVelocity(const Vector3& antenna_in_base_m, bool use_vertical)
    : antenna_in_base_m_(antenna_in_base_m), use_vertical_(use_vertical), valid_(antenna_in_base_m.allFinite()) {}

bool GnssVelocity::supports(const StateIndex& idx) const {
  return !use_vertical_ || (StateIndex::has(idx.vz) && StateIndex::has(idx.alpha));
}

bool GnssVelocity::evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const {
  if (!valid_ || !supports(idx) || !isUsableState(x, idx)) return false;
  const VehiclePose pose = VehiclePose::fromState(x, idx);
  const double yaw = x(idx.yaw), cy = std::cos(yaw), sy = std::sin(yaw);
  const bool has_pitch_rate = StateIndex::has(idx.alpha_rate);
  const double alpha_rate = has_pitch_rate ? x(idx.alpha_rate) : 0.0;
  const Vector3 e_z = Vector3::UnitZ(), e_y_yawed(-sy, cy, 0.0);
  // Angular velocity of R = Rz(yaw) Ry(-alpha) in the map frame.
  const Vector3 omega = x(idx.yaw_rate) * e_z - alpha_rate * e_y_yawed;
  const Vector3 arm = pose.R * antenna_in_base_m_;
  const Vector3 v(x(idx.vx), x(idx.vy), StateIndex::has(idx.vz) ? x(idx.vz) : 0.0);
  const Vector3 v_antenna = v + omega.cross(arm);

  PointJacobian J = PointJacobian::Zero(3, idx.size);
  J.col(idx.vx) = Vector3::UnitX();
  J.col(idx.vy) = Vector3::UnitY();
  if (StateIndex::has(idx.vz)) J.col(idx.vz) = Vector3::UnitZ();
  J.col(idx.yaw_rate) = e_z.cross(arm);
  if (has_pitch_rate) J.col(idx.alpha_rate) = -e_y_yawed.cross(arm);
  // yaw turns both the arm and the axis of the pitch rate.
  const Vector3 de_y_dyaw(-cy, -sy, 0.0);
  J.col(idx.yaw) = omega.cross(pose.dR_dyaw * antenna_in_base_m_) - alpha_rate * de_y_dyaw.cross(arm);
  if (StateIndex::has(idx.alpha)) J.col(idx.alpha) = omega.cross(pose.dR_dalpha * antenna_in_base_m_);

  const int n = dimension();
  h = v_antenna.head(n);
  H = J.topRows(n);
  return true;
}

}  // namespace core
}  // namespace dkff_localization
