// A map landmark seen by a mono camera: z = (u, v) [px], the pinhole projection (paper eq 14).
#pragma once

#include <memory>

#include "dkff_localization/core/measurement_model.h"
#include "dkff_localization/core/measurements/camera_projection.h"

namespace dkff_localization {
namespace core {

/// evaluate() returns false when the landmark is not in front of the camera (depth <= the camera's min
/// depth).
class CameraPoint : public MeasurementModel {
 public:
  CameraPoint(std::shared_ptr<const CameraProjection> cam, const Vector3& landmark_map_m);

  int dimension() const override { return 2; }
  const char* name() const override { return "camera_point"; }
  bool evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const override;
  bool hasSparseJacobian() const override { return true; }
  bool evaluateSparse(const Vector& x, const StateIndex& idx, const ConstVectorRef& z, double* r,
                      SparseJacobian& J) const override;

  const Vector3& landmark_map_m() const { return landmark_map_m_; }

 private:
  /// h and H by its columns, the one implementation behind evaluate() and evaluateSparse().
  bool project(const Vector& x, const StateIndex& idx, Vector2& uv_px, SparseJacobian& J) const;

  std::shared_ptr<const CameraProjection> cam_;
  Vector3 landmark_map_m_;
  bool usable_;  // a valid camera and a finite landmark
};

}  // namespace core
}  // namespace dkff_localization
