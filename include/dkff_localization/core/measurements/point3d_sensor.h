// A map landmark measured as a 3D point by a 3D sensor (lidar, radar, stereo): paper eq 12-13 generalized
// with the sensor extrinsics.
#pragma once

#include "dkff_localization/core/measurement_model.h"

namespace dkff_localization {
namespace core {

/// z = R_ms^T (X_map - t_ms) [m], the landmark in the sensor frame, with map_T_sensor = map_T_base(x) *
/// base_T_sensor.
class Point3dSensor : public MeasurementModel {
 public:
  Point3dSensor(const Isometry3& base_T_sensor, const Vector3& landmark_map_m);

  int dimension() const override { return 3; }
  const char* name() const override { return "point3d_sensor"; }
  bool evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const override;

  bool valid() const { return valid_; }
  const Vector3& landmark_map_m() const { return landmark_map_m_; }

 private:
  Matrix3 R_sensor_base_;  ///< R_bs^T
  Vector3 t_base_sensor_m_;
  Vector3 landmark_map_m_;
  bool valid_;
};

}  // namespace core
}  // namespace dkff_localization
