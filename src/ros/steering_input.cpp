// dkff_localization/SteeringAngle -> SteeringAngle model: z = phi [rad] (front wheel angle, left positive).
#include <cmath>

#include "dkff_localization/core/measurements/steering_angle.h"
#include "dkff_localization/ros/inputs.h"

namespace dkff_localization {

Conversion convertSteering(const SteeringAngle& msg, const InputContext& ctx) {
  Conversion c;
  c.stamp_s = msg.header.stamp.toSec();
  if (!std::isfinite(msg.angle) || std::abs(msg.angle) >= M_PI_2) {
    return Conversion::invalid("angle not finite or not in (-pi/2, pi/2)");
  }
  if (!std::isfinite(msg.variance) || !(msg.variance > 0.0)) {
    return Conversion::invalid("variance must be finite and > 0");
  }
  if (!core::StateIndex::has(ctx.idx.phi)) return Conversion::invalid("the motion model has no steering state");
  core::Measurement m;
  m.candidates.push_back(std::make_shared<core::SteeringAngle>());
  m.z = core::Vector::Constant(1, msg.angle);
  m.R = core::Matrix::Constant(1, 1, msg.variance);
  c.measurements.push_back(std::move(m));
  return c;
}

}  // namespace dkff_localization
