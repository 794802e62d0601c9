// Front wheel steering angle: z = phi [rad], positive to the left.
#pragma once

#include "dkff_localization/core/measurement_model.h"

namespace dkff_localization {
namespace core {

class SteeringAngle : public MeasurementModel {
 public:
  SteeringAngle() = default;

  int dimension() const override { return 1; }
  const char* name() const override { return "steering_angle"; }
  bool evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const override;
};

}  // namespace core
}  // namespace dkff_localization
