// dkff_localization/PointDetectionArray -> Point3dSensor per detection (paper eq 12-13): the landmark in the
// sensor frame, extrinsics from TF.
#include <algorithm>
#include <cmath>

#include "dkff_localization/core/measurements/point3d_sensor.h"
#include "dkff_localization/core/measurements/vehicle_pose.h"
#include "dkff_localization/ros/inputs.h"
#include "dkff_localization/ros/message_checks.h"

namespace dkff_localization {

Conversion convertPointDetections(const PointDetectionArray& msg, const InputContext& ctx) {
  const InputParams& p = *ctx.params;
  Conversion c;
  c.stamp_s = msg.header.stamp.toSec();
  const std::string frame = normalizeFrame(msg.header.frame_id);
  if (frame.empty()) return Conversion::invalid("empty header.frame_id (the sensor frame)");
  if (msg.detections.empty()) return c;
  if (!ctx.map) return Conversion::notReady("no map yet");
  if (!ctx.state) return Conversion::notReady("not initialized");

  core::Isometry3 base_T_sensor;
  std::string error;
  if (!lookupTransform(ctx, ctx.base_frame, frame, msg.header.stamp, base_T_sensor, &error)) {
    return Conversion::waitForTransform(error);
  }
  const core::Isometry3 map_T_sensor =
      core::VehiclePose::fromState(*ctx.state, ctx.idx).mapTBase() * base_T_sensor;

  for (const auto& d : msg.detections) {
    const core::Vector3 z(d.position.x, d.position.y, d.position.z);
    const core::Matrix3 R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d.covariance.data());
    if (!z.allFinite() || !isSymmetricPositiveDefinite(R)) {
      ++c.rejected_items;
      c.problem = "detection with non-finite position or covariance not SPD";
      continue;
    }
    core::Measurement m;
    m.z = z;
    m.R = 0.5 * (R + R.transpose());
    if (d.map_id != 0) {
      const MapLandmarkElement* l = ctx.map->landmark(d.map_id);
      if (!l) {
        ++c.rejected_items;
        c.problem = "map_id " + std::to_string(d.map_id) + " is not a landmark of the map";
        continue;
      }
      m.candidates.push_back(std::make_shared<core::Point3dSensor>(base_T_sensor, l->position_m));
    } else {
      // Candidates: landmarks in range, nearest to where the estimate puts the detection first.
      const core::Vector3 predicted_map = map_T_sensor * z;
      auto near = ctx.map->landmarksNear(map_T_sensor.translation(), p.max_range_m);
      std::sort(near.begin(), near.end(), [&](const MapLandmarkElement* a, const MapLandmarkElement* b) {
        return (a->position_m - predicted_map).squaredNorm() < (b->position_m - predicted_map).squaredNorm();
      });
      if (static_cast<int>(near.size()) > p.max_candidates) near.resize(p.max_candidates);
      for (const auto* l : near) {
        m.candidates.push_back(std::make_shared<core::Point3dSensor>(base_T_sensor, l->position_m));
      }
      if (m.candidates.empty()) {  // nothing of the map in range: no measurement, not an error, but counted
        ++c.no_candidate_items;
        continue;
      }
    }
    c.measurements.push_back(std::move(m));
  }
  return c;
}

}  // namespace dkff_localization
