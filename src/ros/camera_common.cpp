#include "dkff_localization/ros/camera_common.h"

#include <image_geometry/pinhole_camera_model.h>

#include <cmath>
#include <exception>

#include "dkff_localization/ros/message_checks.h"

namespace dkff_localization {

std::optional<core::PinholeIntrinsics> intrinsicsFromCameraInfo(const sensor_msgs::CameraInfo& msg,
                                                                std::string* problem) {
  image_geometry::PinholeCameraModel model;
  try {
    if (!model.fromCameraInfo(msg)) {
      if (problem) *problem = "image_geometry rejected the CameraInfo";
      return std::nullopt;
    }
  } catch (const std::exception& e) {
    if (problem) *problem = std::string("image_geometry rejected the CameraInfo: ") + e.what();
    return std::nullopt;
  }
  // The detections are in the rectified image: its intrinsics are the projection matrix P's.
  core::PinholeIntrinsics k;
  k.fx = model.fx();
  k.fy = model.fy();
  k.cx = model.cx();
  k.cy = model.cy();
  const auto size = model.reducedResolution();
  k.width = size.width;
  k.height = size.height;
  if (!std::isfinite(k.fx) || !std::isfinite(k.fy) || !(k.fx > 0.0) || !(k.fy > 0.0)) {
    if (problem) *problem = "focal length (P[0], P[5]) must be finite and > 0";
    return std::nullopt;
  }
  if (!std::isfinite(k.cx) || !std::isfinite(k.cy)) {
    if (problem) *problem = "principal point not finite";
    return std::nullopt;
  }
  return k;
}

Conversion makeCameraProjection(const std::string& frame_id, const ros::Time& stamp, const InputContext& ctx,
                                std::shared_ptr<const core::CameraProjection>& camera) {
  if (!ctx.intrinsics) return Conversion::notReady("no CameraInfo yet on " + ctx.params->camera_info_topic);
  const std::string frame = normalizeFrame(frame_id);
  if (frame.empty()) return Conversion::invalid("empty header.frame_id (the camera optical frame)");
  core::Isometry3 base_T_camera;
  std::string error;
  if (!lookupTransform(ctx, ctx.base_frame, frame, stamp, base_T_camera, &error)) {
    return Conversion::waitForTransform(error);
  }
  auto cam = std::make_shared<core::CameraProjection>(*ctx.intrinsics, base_T_camera, ctx.params->min_depth_m);
  if (!cam->valid()) return Conversion::invalid("camera intrinsics or extrinsics unusable");
  camera = cam;
  return Conversion();
}

}  // namespace dkff_localization
