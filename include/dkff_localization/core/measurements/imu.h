// IMU angular rates and longitudinal specific force in base_link (paper eq 11).
#pragma once

#include "dkff_localization/core/measurement_model.h"

namespace dkff_localization {
namespace core {

/// z = the enabled subset, in this order, of (values already rotated into base_link by the ROS layer)
///   yaw rate [rad/s]    = angular velocity about base_link z = yaw_rate cos(alpha)
///   pitch rate [rad/s]  = angular velocity about base_link y = -alpha_rate (ROS sign, positive nose down)
///   longitudinal specific force [m/s^2] along base_link x = g sin(alpha) (REP-145: gravity included)
/// These are the body rates of R = Rz(yaw) Ry(-alpha): omega_base = (yaw_rate sin(alpha), -alpha_rate,
/// yaw_rate cos(alpha)). The states hold no acceleration, so the specific force models only the gravity
/// component (which makes the climb angle observable); the caller must add the variance of the unmodelled
/// vehicle acceleration to R. Pitch rate and specific force need alpha: in Filter2D supports() is false and
/// evaluate() returns false when either is enabled.
class Imu : public MeasurementModel {
 public:
  Imu(bool use_yaw_rate, bool use_pitch_rate, bool use_longitudinal_accel, double gravity_mps2 = 9.80665);

  int dimension() const override { return dimension_; }
  const char* name() const override { return "imu"; }
  bool evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const override;

  /// False when the layout lacks a state an enabled component needs (alpha, alpha_rate in Filter2D).
  bool supports(const StateIndex& idx) const;
  /// False when no component is enabled or gravity is not finite and positive.
  bool valid() const { return valid_; }

 private:
  bool use_yaw_rate_, use_pitch_rate_, use_longitudinal_accel_;
  double gravity_mps2_;
  int dimension_;
  bool valid_;
};

}  // namespace core
}  // namespace dkff_localization
