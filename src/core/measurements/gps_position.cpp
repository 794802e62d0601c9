#include "dkff_localization/core/measurements/gps_position.h"

#include "dkff_localization/core/measurements/vehicle_pose.h"

namespace dkff_localization {
namespace core {

GpsPosition::GpsPosition(const Vector3& antenna_in_base_m, bool use_altitude)
    : antenna_in_base_m_(antenna_in_base_m),
      use_altitude_(use_altitude),
      valid_(antenna_in_base_m.allFinite()) {}

bool GpsPosition::supports(const StateIndex& idx) const { return !use_altitude_ || StateIndex::has(idx.z); }

bool GpsPosition::evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const {
  if (!valid_ || !supports(idx) || !isUsableState(x, idx)) return false;
  // Eq 9 with the lever arm: the antenna sits at R * lever from base_link, so yaw and alpha enter h.
  const VehiclePose pose = VehiclePose::fromState(x, idx);
  const Vector3 antenna_map_m = pose.toMap(antenna_in_base_m_);
  PointJacobian J = PointJacobian::Zero(3, idx.size);
  pose.toMapJacobian(antenna_in_base_m_, J);
  const int n = dimension();
  h = antenna_map_m.head(n);
  H = J.topRows(n);
  return true;
}

}  // namespace core
}  // namespace dkff_localization
