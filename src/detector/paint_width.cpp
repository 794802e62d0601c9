// The detector's paint-width test on a flat road: image run -> road metres with the camera's height and pitch.
#include "dkff_localization/detector/paint_width.h"

#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace dkff_localization {
namespace detector {

bool pointOnRoad(const cv::Point2d& rect_px, const CameraGeometry& cam, const DetectorParams& p, cv::Point2d& ground) {
  const double x = (rect_px.x - cam.P(0, 2)) / cam.P(0, 0), y = (rect_px.y - cam.P(1, 2)) / cam.P(1, 1);
  const double c = std::cos(p.camera_pitch_rad), s = std::sin(p.camera_pitch_rad);
  const double down = y * c + s, forward = c - y * s;  // the ray (x, y, 1) rotated by the pitch
  if (down < 1e-3) return false;                        // beyond ~1000 camera heights
  const double k = p.camera_height_m / down;
  ground = cv::Point2d(k * x, k * forward);
  return true;
}

double paintWidthOnRoad(const cv::Point2d& raw_center, double run_px, bool along_columns, const cv::Point2d& rect_center,
                        const cv::Point2d& direction, const CameraGeometry& cam, const DetectorParams& p,
                        double* metres_per_px) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const cv::Point2d axis = along_columns ? cv::Point2d(0.0, 1.0) : cv::Point2d(1.0, 0.0);
  std::vector<cv::Point2d> ends = {raw_center - 0.5 * run_px * axis, raw_center + 0.5 * run_px * axis};
  if (cam.rectify) {  // the run is in the raw image: its ends in the rectified one
    cv::Mat P(cam.P), K(cam.K), R(cam.R);
    const std::vector<cv::Point2d> raw = ends;
    cv::undistortPoints(raw, ends, K, cam.D, R, P);
  }
  // The marking's direction on the road from two points along its image line, 5 px either side.
  cv::Point2d a, b, g0, g1;
  if (!pointOnRoad(ends[0], cam, p, a) || !pointOnRoad(ends[1], cam, p, b) ||
      !pointOnRoad(rect_center - 5.0 * direction, cam, p, g0) || !pointOnRoad(rect_center + 5.0 * direction, cam, p, g1)) {
    return kNaN;
  }
  const double along = cv::norm(g1 - g0), rect_run_px = cv::norm(ends[1] - ends[0]);
  if (!(along > 1e-9) || !(rect_run_px > 1e-9)) return kNaN;
  // The run crosses the stripe obliquely on the road: its length across the stripe's direction is the width.
  const double width_m = std::abs((b - a).cross(g1 - g0)) / along;
  if (metres_per_px) *metres_per_px = width_m / rect_run_px;
  return width_m;
}

bool paintWidthPlausible(const cv::Point2d& raw_center, double run_px, bool along_columns,
                         const cv::Point2d& rect_center, const cv::Point2d& direction, const CameraGeometry& cam,
                         const DetectorParams& p) {
  if (p.camera_height_m <= 0.0) return true;
  double per_px = 0.0;
  const double w = paintWidthOnRoad(raw_center, run_px, along_columns, rect_center, direction, cam, p, &per_px);
  if (!std::isfinite(w)) return true;
  // In pixels the band is f w / distance at that row (f w height / distance^2 for a run along the columns:
  // foreshortened). The blur term keeps a far marking thinner than a pixel, whose run is as wide as the blur and
  // the threshold make it; the factor covers the road's slope and an error in the pitch.
  const double blur_m = p.paint_width_blur_px * per_px;
  return w >= p.min_paint_width_m / p.paint_width_factor - blur_m &&
         w <= p.max_paint_width_m * p.paint_width_factor + blur_m;
}

double paintWidthChange(const std::vector<cv::Point2d>& raw, const std::vector<cv::Point2d>& rect,
                        const std::vector<float>& widths, int begin, int end, bool along_columns,
                        const cv::Point2d& direction, const CameraGeometry& cam, const DetectorParams& p) {
  const int third = (end - begin) / 3;
  if (p.camera_height_m <= 0.0 || third < 2) return 0.0;
  double w[2], per_px[2];
  for (int k = 0; k < 2; ++k) {
    const int b = k == 0 ? begin : end - third;
    double run = 0.0;
    for (int i = b; i < b + third; ++i) run += widths[i] / third;
    const int mid = b + third / 2;
    w[k] = paintWidthOnRoad(raw[mid], run, along_columns, rect[mid], direction, cam, p, &per_px[k]);
    if (!std::isfinite(w[k])) return 0.0;
  }
  // Blur and the threshold widen a run by about paint_width_blur_px whatever the stripe's width: that much of a
  // difference is no change of the width on the road.
  const double slack = p.paint_width_blur_px * std::max(per_px[0], per_px[1]);
  const double wide = std::max(w[0], w[1]);
  return wide > 0.0 ? std::max(0.0, std::abs(w[0] - w[1]) - slack) / wide : 0.0;
}

bool cameraMountFromPose(const cv::Matx33d& R_base_optical, const cv::Vec3d& t, double& height_m, double& pitch_rad,
                         double& roll_rad) {
  const cv::Vec3d forward(R_base_optical(0, 2), R_base_optical(1, 2), R_base_optical(2, 2));
  const cv::Vec3d right(R_base_optical(0, 0), R_base_optical(1, 0), R_base_optical(2, 0));
  height_m = t[2];
  pitch_rad = std::atan2(-forward[2], std::hypot(forward[0], forward[1]));
  roll_rad = std::asin(std::clamp(right[2] / std::max(std::cos(pitch_rad), 1e-9), -1.0, 1.0));
  return std::isfinite(height_m) && height_m > 0.0 && std::isfinite(pitch_rad) && std::abs(pitch_rad) < 1.5;
}

}  // namespace detector
}  // namespace dkff_localization
