#include "dkff_localization/core/measurements/camera_point.h"

#include <utility>

#include "dkff_localization/core/measurements/vehicle_pose.h"

namespace dkff_localization {
namespace core {

CameraPoint::CameraPoint(std::shared_ptr<const CameraProjection> cam, const Vector3& landmark_map_m)
    : cam_(std::move(cam)), landmark_map_m_(landmark_map_m) {}

bool CameraPoint::evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const {
  if (!cam_ || !cam_->valid() || !landmark_map_m_.allFinite()) return false;
  const ProjectionMatrix* pm = cam_->cachedProjectionIfUsable(x, idx);
  if (pm == nullptr) return false;
  Vector2 uv_px;
  if (!cam_->projectPoint(*pm, landmark_map_m_, uv_px, &H)) return false;
  h = uv_px;
  return true;  // projectPoint checked uv and every column it wrote into H (the rest is zero)
}

}  // namespace core
}  // namespace dkff_localization
