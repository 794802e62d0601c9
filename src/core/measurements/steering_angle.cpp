#include "dkff_localization/core/measurements/steering_angle.h"

#include "dkff_localization/core/measurements/vehicle_pose.h"

namespace dkff_localization {
namespace core {

bool SteeringAngle::evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const {
  if (!StateIndex::has(idx.phi) || !isUsableState(x, idx)) return false;
  h.resize(1);
  h(0) = x(idx.phi);
  H.setZero(1, idx.size);
  H(0, idx.phi) = 1.0;
  return true;
}

}  // namespace core
}  // namespace dkff_localization
