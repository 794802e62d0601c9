// dkff_localization/ImagePointArray -> CameraPoint per point: pixel (u, v) of a map landmark (paper eq 14).
#include <algorithm>
#include <cmath>
#include <utility>

#include "dkff_localization/core/measurements/camera_point.h"
#include "dkff_localization/ros/camera_common.h"
#include "dkff_localization/ros/camera_rectification.h"
#include "dkff_localization/ros/message_checks.h"

namespace dkff_localization {

Conversion convertCameraPoints(const ImagePointArray& msg, const InputContext& ctx) {
  const InputParams& p = *ctx.params;
  Conversion c;
  c.stamp_s = msg.header.stamp.toSec();
  if (msg.points.empty()) return c;
  if (!ctx.map) return Conversion::notReady("no map yet");
  if (!ctx.state) return Conversion::notReady("not initialized");
  std::shared_ptr<const core::CameraProjection> cam;
  Conversion made = makeCameraProjection(msg.header.frame_id, msg.header.stamp, ctx, cam);
  if (made.status != Conversion::Status::kOk) return made;
  const core::ProjectionMatrix pm = cam->projection(*ctx.state, ctx.idx);

  for (const auto& pt : msg.points) {
    core::Vector2 z(pt.u, pt.v);
    Eigen::Matrix2d R = Eigen::Map<const Eigen::Matrix<double, 2, 2, Eigen::RowMajor>>(pt.covariance.data());
    if (!z.allFinite() || !isSymmetricPositiveDefinite(R) ||
        (!p.rectified && (!ctx.raw_camera || !rectifyImagePoint(*ctx.raw_camera, z, R)))) {
      ++c.rejected_items;
      c.problem = "image point with non-finite pixel or covariance not SPD, or not rectifiable";
      continue;
    }
    core::Measurement m;
    m.z = z;
    m.R = 0.5 * (R + R.transpose());
    if (pt.map_id != 0) {
      const MapLandmarkElement* l = ctx.map->landmark(pt.map_id);
      if (!l) {
        ++c.rejected_items;
        c.problem = "map_id " + std::to_string(pt.map_id) + " is not a landmark of the map";
        continue;
      }
      core::Vector2 uv;
      if (!cam->projectPoint(pm, l->position_m, uv)) {  // behind the camera at the estimate: h undefined
        ++c.rejected_items;
        c.problem = "map_id " + std::to_string(pt.map_id) + " is not in front of the camera";
        continue;
      }
      m.candidates.push_back(std::make_shared<core::CameraPoint>(cam, l->position_m));
    } else {
      // Candidates: landmarks in range and in front of the camera, nearest in the image first.
      std::vector<std::pair<double, const MapLandmarkElement*>> near;
      for (const auto* l : ctx.map->landmarksNear(pm.camera_center_map_m, p.max_range_m)) {
        core::Vector2 uv;
        if (cam->projectPoint(pm, l->position_m, uv)) near.emplace_back((uv - z).squaredNorm(), l);
      }
      std::sort(near.begin(), near.end(),
                [](const auto& a, const auto& b) { return a.first < b.first; });
      if (static_cast<int>(near.size()) > p.max_candidates) near.resize(p.max_candidates);
      for (const auto& n : near) m.candidates.push_back(std::make_shared<core::CameraPoint>(cam, n.second->position_m));
      if (m.candidates.empty()) {
        ++c.no_candidate_items;
        continue;
      }
    }
    c.measurements.push_back(std::move(m));
  }
  return c;
}

}  // namespace dkff_localization
