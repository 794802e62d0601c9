// GPS antenna position in the map frame (paper eq 9, generalized with the antenna lever arm).
#pragma once

#include "dkff_localization/core/measurement_model.h"

namespace dkff_localization {
namespace core {

/// z = p + R_map_base * antenna_in_base_m: (x, y, z) [m] in the map frame, or (x, y) when use_altitude is
/// false (required for Filter2D, which has no z state; evaluate() returns false otherwise).
class GpsPosition : public MeasurementModel {
 public:
  GpsPosition(const Vector3& antenna_in_base_m, bool use_altitude);

  int dimension() const override { return use_altitude_ ? 3 : 2; }
  const char* name() const override { return "gps_position"; }
  bool evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const override;

  /// False when the layout cannot predict this measurement (altitude without a z state).
  bool supports(const StateIndex& idx) const;
  /// False when the lever arm is not finite (evaluate() then always returns false).
  bool valid() const { return valid_; }

 private:
  Vector3 antenna_in_base_m_;
  bool use_altitude_;
  bool valid_;
};

}  // namespace core
}  // namespace dkff_localization
