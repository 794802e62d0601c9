// Pieces shared by the camera point and camera line converters: the camera projection of an input from its
// CameraInfo intrinsics and the base_link -> camera optical frame transform.
#pragma once

#include <memory>
#include <string>

#include "dkff_localization/core/measurements/camera_projection.h"
#include "dkff_localization/ros/inputs.h"

namespace dkff_localization {

/// Builds the CameraProjection of a camera input for a message in `frame_id` at `stamp`. kOk with `camera`
/// set, or the reason it cannot be built (no CameraInfo yet, missing TF, unusable intrinsics).
Conversion makeCameraProjection(const std::string& frame_id, const ros::Time& stamp, const InputContext& ctx,
                                std::shared_ptr<const core::CameraProjection>& camera);

}  // namespace dkff_localization
