#include "dkff_localization/core/measurements/imu.h"

#include <cmath>

#include "dkff_localization/core/measurements/vehicle_pose.h"

namespace dkff_localization {
namespace core {

Imu::Imu(bool use_yaw_rate, bool use_pitch_rate, bool use_longitudinal_accel, double gravity_mps2)
    : use_yaw_rate_(use_yaw_rate),
      use_pitch_rate_(use_pitch_rate),
      use_longitudinal_accel_(use_longitudinal_accel),
      gravity_mps2_(gravity_mps2),
      dimension_(int(use_yaw_rate) + int(use_pitch_rate) + int(use_longitudinal_accel)),
      valid_(dimension_ > 0 && std::isfinite(gravity_mps2) && gravity_mps2 > 0.0) {}

bool Imu::supports(const StateIndex& idx) const {
  if (use_pitch_rate_ && !StateIndex::has(idx.alpha_rate)) return false;
  if (use_longitudinal_accel_ && !StateIndex::has(idx.alpha)) return false;
  return true;
}

bool Imu::evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const {
  if (!valid_ || !supports(idx) || !isUsableState(x, idx)) return false;
  const bool has_alpha = StateIndex::has(idx.alpha);
  const double alpha = has_alpha ? x(idx.alpha) : 0.0;
  const double ca = std::cos(alpha), sa = std::sin(alpha);
  h.resize(dimension_);
  H.setZero(dimension_, idx.size);
  int row = 0;
  // Body rates of R = Rz(yaw) Ry(-alpha): omega_base = (yaw_rate sin(alpha), -alpha_rate, yaw_rate
  // cos(alpha)).
  if (use_yaw_rate_) {
    h(row) = x(idx.yaw_rate) * ca;
    H(row, idx.yaw_rate) = ca;
    if (has_alpha) H(row, idx.alpha) = -x(idx.yaw_rate) * sa;
    ++row;
  }
  if (use_pitch_rate_) {
    h(row) = -x(idx.alpha_rate);
    H(row, idx.alpha_rate) = -1.0;
    ++row;
  }
  if (use_longitudinal_accel_) {
    // Specific force = a - g_vec; its body-x gravity part is g sin(alpha). Vehicle acceleration is in R.
    h(row) = gravity_mps2_ * sa;
    H(row, idx.alpha) = gravity_mps2_ * ca;
  }
  return true;
}

}  // namespace core
}  // namespace dkff_localization
