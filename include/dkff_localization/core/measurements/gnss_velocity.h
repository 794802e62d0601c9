// Velocity of a GNSS antenna in the map frame (a receiver's Doppler velocity, ENU rotated into the map grid).
#pragma once

#include "dkff_localization/core/measurement_model.h"

namespace dkff_localization {
namespace core {

/// z = (vx, vy) [m/s], or (vx, vy, vz) with use_vertical, of the antenna in the map frame:
///   v_antenna = v + omega x (R l)
/// with v the state's map-frame velocity, l the antenna in base_link, R = Rz(yaw) Ry(-alpha) and omega the
/// map-frame angular velocity of that R: yaw_rate about the map z axis plus -alpha_rate about the yawed y
/// axis (-sin(yaw), cos(yaw), 0). The lever-arm term matters for an antenna far from base_link in a turn.
/// use_vertical needs the Filter3D states (supports() is false in Filter2D).
class GnssVelocity : public MeasurementModel {
 public:
  GnssVelocity(const Vector3& antenna_in_base_m, bool use_vertical);

  int dimension() const override { return use_vertical_ ? 3 : 2; }
  const char* name() const override { return "gnss_velocity"; }
  bool evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const override;

  /// False when the layout lacks the vertical velocity that use_vertical needs.
  bool supports(const StateIndex& idx) const;
  /// False when the lever arm is not finite.
  bool valid() const { return valid_; }

 private:
  Vector3 antenna_in_base_m_;
  bool use_vertical_;
  bool valid_;
};

}  // namespace core
}  // namespace dkff_localization
