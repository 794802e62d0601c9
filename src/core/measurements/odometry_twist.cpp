#include "dkff_localization/core/measurements/odometry_twist.h"

#include <cmath>

#include "dkff_localization/core/measurements/vehicle_pose.h"

namespace dkff_localization {
namespace core {

OdometryTwist::OdometryTwist(bool use_speed, bool use_yaw_rate, bool use_lateral_velocity,
                             bool use_vertical_velocity)
    : use_speed_(use_speed),
      use_yaw_rate_(use_yaw_rate),
      use_lateral_velocity_(use_lateral_velocity),
      use_vertical_velocity_(use_vertical_velocity),
      dimension_(int(use_speed) + int(use_yaw_rate) + int(use_lateral_velocity) + int(use_vertical_velocity)) {}

bool OdometryTwist::supports(const StateIndex& idx) const {
  return !use_vertical_velocity_ || (StateIndex::has(idx.alpha) && StateIndex::has(idx.vz));
}

bool OdometryTwist::evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const {
  if (!valid() || !supports(idx) || !isUsableState(x, idx)) return false;
  const bool has_3d = StateIndex::has(idx.alpha) && StateIndex::has(idx.vz);
  const double yaw = x(idx.yaw), alpha = has_3d ? x(idx.alpha) : 0.0;
  const double vx = x(idx.vx), vy = x(idx.vy), vz = has_3d ? x(idx.vz) : 0.0;
  const double cy = std::cos(yaw), sy = std::sin(yaw), ca = std::cos(alpha), sa = std::sin(alpha);
  h.resize(dimension_);
  H.setZero(dimension_, idx.size);
  int row = 0;
  if (use_speed_) {
    // Body x axis in the map frame is R e_x = (cos(yaw) cos(alpha), sin(yaw) cos(alpha), sin(alpha)).
    const double horizontal = vx * cy + vy * sy;
    h(row) = ca * horizontal + sa * vz;
    H(row, idx.vx) = ca * cy;
    H(row, idx.vy) = ca * sy;
    H(row, idx.yaw) = ca * (-vx * sy + vy * cy);
    if (has_3d) {
      H(row, idx.vz) = sa;
      H(row, idx.alpha) = -sa * horizontal + ca * vz;
    }
    ++row;
  }
  if (use_yaw_rate_) {
    // Angular velocity about base z of R = Rz(yaw) Ry(-alpha) is yaw_rate cos(alpha).
    h(row) = x(idx.yaw_rate) * ca;
    H(row, idx.yaw_rate) = ca;
    if (has_3d) H(row, idx.alpha) = -x(idx.yaw_rate) * sa;
    ++row;
  }
  if (use_lateral_velocity_) {
    // Body y axis in the map frame is R e_y = (-sin(yaw), cos(yaw), 0) for any alpha.
    h(row) = -vx * sy + vy * cy;
    H(row, idx.vx) = -sy;
    H(row, idx.vy) = cy;
    H(row, idx.yaw) = -vx * cy - vy * sy;
    ++row;
  }
  if (use_vertical_velocity_) {
    // Body z axis in the map frame is R e_z = (-cos(yaw) sin(alpha), -sin(yaw) sin(alpha), cos(alpha)).
    h(row) = -sa * (vx * cy + vy * sy) + ca * vz;
    H(row, idx.vx) = -sa * cy;
    H(row, idx.vy) = -sa * sy;
    H(row, idx.vz) = ca;
    H(row, idx.yaw) = -sa * (-vx * sy + vy * cy);
    H(row, idx.alpha) = -ca * (vx * cy + vy * sy) - sa * vz;
  }
  return true;
}

}  // namespace core
}  // namespace dkff_localization
