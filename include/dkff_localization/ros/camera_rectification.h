// Detections made in the raw (distorted) image of a camera input with `rectified: false`: their pixels and
// lines are mapped into the rectified image with the CameraInfo's model (image_geometry, OpenCV
// undistortPoints), with the covariances propagated through the Jacobian of that map, before fusion.
#pragma once

#include <dkff_localization/ImageLine.h>
#include <image_geometry/pinhole_camera_model.h>

#include <memory>
#include <optional>
#include <string>

#include "dkff_localization/core/types.h"

namespace dkff_localization {

/// The camera model of a raw-image input; nullptr with `problem` when the CameraInfo cannot rectify (no K, no
/// P, an unsupported distortion model).
std::shared_ptr<const image_geometry::PinholeCameraModel> rawCameraModel(const sensor_msgs::CameraInfo& msg,
                                                                         std::string* problem);

/// Raw pixel `uv` with covariance `R` [px^2] -> rectified pixel and covariance (R' = J R J^T). False when the
/// pixel is not finite or the map is singular there.
bool rectifyImagePoint(const image_geometry::PinholeCameraModel& model, core::Vector2& uv, Eigen::Matrix2d& R);

/// A raw-image line -> the rectified image. In: rho, gamma about the raw principal point (K's), endpoints in
/// raw pixels (all 0: the line's chord across the image is used). Out: the line through the rectified
/// endpoints, rho, gamma about P's principal point, covariance J R J^T with J = d(rho', gamma') / d(rho, gamma)
/// (the endpoints slide with the line: they are projected onto it first). False with `problem` when unusable.
bool rectifyImageLine(const image_geometry::PinholeCameraModel& model, ImageLine& line, std::string* problem);

}  // namespace dkff_localization
