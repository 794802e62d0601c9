// Road height change ahead of the vehicle from the vertical clothoid (paper eq 10); Filter3D only.
#pragma once

#include "dkff_localization/core/measurement_model.h"

namespace dkff_localization {
namespace core {

/// z = h [m] at distance d ahead of base_link: h = c0 d^2/2 + c1 d^3/6 (eq 10), positive when the road ahead
/// is higher than the vehicle's current grade line. evaluate() returns false without c0/c1 states (Filter2D).
class RoadHeight : public MeasurementModel {
 public:
  explicit RoadHeight(double distance_m);

  int dimension() const override { return 1; }
  const char* name() const override { return "road_height"; }
  bool evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const override;

  bool supports(const StateIndex& idx) const;
  /// False when the distance is not finite and positive (evaluate() then always returns false).
  bool valid() const { return valid_; }
  double distance_m() const { return distance_m_; }

 private:
  double distance_m_;
  bool valid_;
};

}  // namespace core
}  // namespace dkff_localization
