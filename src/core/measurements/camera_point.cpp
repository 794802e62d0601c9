#include "dkff_localization/core/measurements/camera_point.h"

#include <utility>

#include "dkff_localization/core/measurements/vehicle_pose.h"

namespace dkff_localization {
namespace core {

CameraPoint::CameraPoint(std::shared_ptr<const CameraProjection> cam, const Vector3& landmark_map_m)
    : cam_(std::move(cam)),
      landmark_map_m_(landmark_map_m),
      usable_(cam_ && cam_->valid() && landmark_map_m.allFinite()) {}

bool CameraPoint::project(const Vector& x, const StateIndex& idx, Vector2& uv_px, SparseJacobian& J) const {
  if (!usable_) return false;
  const ProjectionMatrix* pm = cam_->cachedProjectionIfUsable(x, idx);
  // projectPoint checks uv and every column it writes.
  return pm != nullptr && cam_->projectPoint(*pm, landmark_map_m_, uv_px, J);
}

bool CameraPoint::evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const {
  Vector2 uv_px;
  SparseJacobian J;
  if (!project(x, idx, uv_px, J)) return false;
  h = uv_px;
  J.toDense(2, idx.size, H);
  return true;
}

bool CameraPoint::evaluateSparse(const Vector& x, const StateIndex& idx, const ConstVectorRef& z, double* r,
                                 SparseJacobian& J) const {
  Vector2 uv_px;
  if (!project(x, idx, uv_px, J)) return false;
  r[0] = z(0) - uv_px(0), r[1] = z(1) - uv_px(1);
  return true;
}

}  // namespace core
}  // namespace dkff_localization
