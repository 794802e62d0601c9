// Whether a detected stripe is as wide as paint, from the camera's height and pitch above a flat road (the
// detector's step 3b, docs/DETECTOR.md). Lit asphalt between two shadows has paint's dark-bright-dark profile but
// not its width.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "dkff_localization/detector/lane_marking_detector.h"

namespace dkff_localization {
namespace detector {

/// A point of the rectified image on the flat road, in the camera's level frame (x right, z forward) [m]; false
/// at or above the horizon, where the ground distance is unknown.
bool pointOnRoad(const cv::Point2d& rect_px, const CameraGeometry& cam, const DetectorParams& p, cv::Point2d& ground);

/// The width [m] across the marking of a paint run of `run_px` input-image pixels centred on `raw_center`, along
/// the image rows (or the columns: `along_columns`), for a marking through `rect_center` (its rectified
/// counterpart) with the rectified image direction `direction`; `metres_per_px` the same per rectified pixel of
/// the run. NaN when undecidable (near the horizon, degenerate).
double paintWidthOnRoad(const cv::Point2d& raw_center, double run_px, bool along_columns, const cv::Point2d& rect_center,
                        const cv::Point2d& direction, const CameraGeometry& cam, const DetectorParams& p,
                        double* metres_per_px = nullptr);

/// The width within [min_paint_width_m / paint_width_factor, max_paint_width_m x paint_width_factor], widened by
/// paint_width_blur_px (in metres at that point) on both sides. True when undecidable or the test is off
/// (camera_height_m 0).
bool paintWidthPlausible(const cv::Point2d& raw_center, double run_px, bool along_columns,
                         const cv::Point2d& rect_center, const cv::Point2d& direction, const CameraGeometry& cam,
                         const DetectorParams& p);

/// How much the paint's width on the road changes along a straight piece (run centres raw[begin, end), their
/// rectified counterparts rect and run lengths widths): |w_first - w_last| / max of the two, where w_first and w_last
/// are the mean runs of its first and last third projected at their middles, less paint_width_blur_px of slack.
/// Paint keeps its width along its length (0); a wedge of lit asphalt between two edges that converge, or the
/// tip of a dash's end cap, narrows to nothing (near 1). 0 when undecidable or the width test is off.
double paintWidthChange(const std::vector<cv::Point2d>& raw, const std::vector<cv::Point2d>& rect,
                        const std::vector<float>& widths, int begin, int end, bool along_columns,
                        const cv::Point2d& direction, const CameraGeometry& cam, const DetectorParams& p);

/// The camera's height above the road and pitch (optical axis below the horizontal, down > 0) from the pose of
/// its optical frame (z forward, x right, y down) in a base frame that lies on the road plane (x forward, z up):
/// rotation `R_base_optical` (columns: the optical axes in the base frame) and translation `t` [m]. Also the roll
/// (the optical x axis above the horizontal), which the flat-road model ignores. False when the optical axis is
/// not below the horizon by less than 1.5 rad or the camera is not above the road.
bool cameraMountFromPose(const cv::Matx33d& R_base_optical, const cv::Vec3d& t, double& height_m, double& pitch_rad,
                         double& roll_rad);

}  // namespace detector
}  // namespace dkff_localization
