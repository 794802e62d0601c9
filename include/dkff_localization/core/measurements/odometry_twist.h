// Wheel-odometry twist in base_link (paper eq 11, made consistent with a map-frame velocity state).
#pragma once

#include "dkff_localization/core/measurement_model.h"

namespace dkff_localization {
namespace core {

/// z = the enabled subset, in this order, of
///   forward speed [m/s]    = body-x component of the map velocity = (vx, vy, vz) . R e_x
///   yaw rate [rad/s]       = angular velocity about base_link z = yaw_rate cos(alpha)
///   lateral speed [m/s]    = body-y component of the map velocity (z = 0 is the non-holonomic constraint)
///   vertical speed [m/s]   = body-z component of the map velocity (Filter3D only; a differential pose)
/// The body projection replaces the paper's vx/v, vy/v rows: it has no singularity at standstill.
class OdometryTwist : public MeasurementModel {
 public:
  OdometryTwist(bool use_speed, bool use_yaw_rate, bool use_lateral_velocity = false,
                bool use_vertical_velocity = false);

  int dimension() const override { return dimension_; }
  const char* name() const override { return "odometry_twist"; }
  bool evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const override;

  /// False when no component is enabled (evaluate() then always returns false).
  bool valid() const { return dimension_ > 0; }
  /// False when the vertical speed is enabled and the layout has no climb angle or vertical velocity.
  bool supports(const StateIndex& idx) const;

 private:
  bool use_speed_, use_yaw_rate_, use_lateral_velocity_, use_vertical_velocity_;
  int dimension_;
};

}  // namespace core
}  // namespace dkff_localization
