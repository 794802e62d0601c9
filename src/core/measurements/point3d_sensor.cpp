#include "dkff_localization/core/measurements/point3d_sensor.h"

#include "dkff_localization/core/measurements/vehicle_pose.h"

namespace dkff_localization {
namespace core {

Point3dSensor::Point3dSensor(const Isometry3& base_T_sensor, const Vector3& landmark_map_m)
    : R_sensor_base_(base_T_sensor.linear().transpose()),
      t_base_sensor_m_(base_T_sensor.translation()),
      landmark_map_m_(landmark_map_m),
      valid_(base_T_sensor.matrix().allFinite() && landmark_map_m.allFinite()) {}

bool Point3dSensor::evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const {
  if (!valid_ || !isUsableState(x, idx)) return false;
  // Eq 12 inverted and generalized: z = R_bs^T (R^T (X - p) - t_bs) = sensor_T_base * base_T_map * X.
  const VehiclePose pose = VehiclePose::fromState(x, idx);
  const Vector3 q_base_m = pose.toBase(landmark_map_m_);
  h = R_sensor_base_ * (q_base_m - t_base_sensor_m_);
  PointJacobian J = PointJacobian::Zero(3, idx.size);
  pose.toBaseJacobian(landmark_map_m_, J);  // eq 13 is this Jacobian for an identity extrinsic
  H = R_sensor_base_ * J;
  return true;
}

}  // namespace core
}  // namespace dkff_localization
