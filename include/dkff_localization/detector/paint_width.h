// Whether a detected stripe is as wide as paint, from the camera's height and pitch above a flat road (the
// detector's step 3b, docs/DETECTOR.md). Lit asphalt between two shadows has paint's dark-bright-dark profile but
// not its width.
#pragma once

#include <opencv2/core.hpp>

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

}  // namespace detector
}  // namespace dkff_localization
