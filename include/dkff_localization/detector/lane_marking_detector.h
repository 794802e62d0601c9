// Lane-marking detector on a camera image, without ROS (plain OpenCV): finds the straight segments of painted
// lane markings and stop lines below the horizon and reports each as an image line in Hesse normal form about
// the principal point with a covariance from its fit residuals (the ImageLine contract, docs/DETECTOR.md).
//
// Method (docs/DETECTOR.md explains the choice):
//  1. white top-hat (image minus its grey opening) with a horizontal 1 x K and a vertical K x 1 element: keeps
//     bright structures narrower than K (paint) and removes the slowly varying asphalt, shadows and glare;
//  2. a pixel is paint when its top-hat exceeds both an absolute and a relative contrast (to the opened
//     background), so that brightness changes and shadows scale the threshold;
//  3. the centres of the paint runs of each row (column for the vertical element) are linked row to row into
//     chains; a marking seen along the image columns gives one centre per row; a run must also be brighter
//     than the asphalt on both of its sides (a shadow's edge is a step; above a horizontal stripe, a thin dark
//     line under a vehicle is not asphalt when the level beyond it is bright); runs at a chain's ends narrower than
//     its fitted width are cut by an end cap and only extend the segment (their centres are biased);
//     a segment whose run width, projected onto the flat road with the camera's height and pitch, is not that
//     of paint, or changes along it (a wedge, a cap tip), is dropped (lit asphalt between two shadows);
//  4. each chain is split recursively into straight pieces (largest deviation > split tolerance), each piece
//     fitted by total least squares; collinear pieces separated by small gaps are merged and refitted;
//  5. the covariance of (rho, gamma) is propagated from the lateral uncertainty of the two endpoints, which
//     comes from the fit residuals (sigma^2 (1/n + t0 t1 / S), correlated through the common fit).
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace dkff_localization {
namespace detector {

/// Thrown for an image the detector cannot use (empty, wrong type): never a crash.
class DetectorInputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct DetectorParams {
  double roi_top_fraction = 0.48;     ///< rows above this fraction of the height (sky, horizon, > ~40 m) are ignored
  double roi_bottom_fraction = 1.0;   ///< rows below it (the vehicle's hood) are ignored
  int max_marking_width_px = 61;      ///< [px] top-hat element length: paint runs wider than this are lost
  int max_marking_height_px = 31;     ///< [px] the same along the columns (stop lines; short: shadow edges)
  double min_contrast = 18.0;         ///< [grey levels] absolute top-hat threshold
  double min_relative_contrast = 0.7;  ///< top-hat / opened background threshold (paint is ~2x asphalt)
  int min_run_px = 2;                 ///< [px] shorter paint runs are noise
  int max_gap_rows = 2;               ///< [rows] a chain survives this many rows without a run
  double split_tolerance_px = 1.5;    ///< [px] largest deviation from a straight piece before it is split
  double min_length_px = 25.0;        ///< [px] shorter segments are dropped
  int min_points = 8;                 ///< fewest run centres per segment
  double merge_angle_rad = 0.035;     ///< collinear when the directions differ less
  double merge_distance_px = 2.0;     ///< [px] and each endpoint is this close to the other line
  double merge_gap_px = 30.0;         ///< [px] and the gap between them is at most this long
  double min_pixel_stddev_px = 0.5;   ///< [px] floor of the residual stddev (quantization, paint edges)
  double residual_scale = 1.0;        ///< inflates the residual stddev (systematic errors of the centres)
  /// [px] independent lateral stddev added at each endpoint: residuals along a line are correlated and a
  /// straight piece may deviate from the marking by up to split_tolerance_px, which n points do not average out
  double min_endpoint_stddev_px = 1.0;
  int max_lines = 64;                 ///< strongest (longest) segments kept
  // Paint width on a flat road (step 3b): the camera's mounting gives each image point its ground distance, so
  // a segment's run width in metres; lit asphalt between shadows has paint's profile but not its width.
  double camera_height_m = 1.4;       ///< [m] optical centre above the road; 0 disables the width test
  double camera_pitch_rad = 0.05;     ///< [rad] optical axis below the horizontal (positive: looking down)
  double min_paint_width_m = 0.10;    ///< [m] narrowest painted marking
  double max_paint_width_m = 0.30;    ///< [m] widest painted marking (stop lines)
  double paint_width_factor = 2.0;    ///< accepted band [min / factor, max x factor] (slope, pitch error)
  double paint_width_blur_px = 2.0;   ///< [px] added to both ends of the band (blur, thresholding, pixel steps)
  /// largest relative change of the width on the road between a piece's first and last third (paintWidthChange):
  /// paint keeps its width; wedges of lit asphalt and the tips of end caps narrow to nothing
  double max_width_change = 0.4;

  /// Throws std::invalid_argument naming the field when a value makes no sense.
  void validate() const;
};

/// Pinhole camera of the image: K and distortion (raw image), P of the rectified image. When `rectify` is
/// false the image is rectified already and only the principal point of P is used.
struct CameraGeometry {
  bool rectify = false;   ///< the image is raw: undistort the run centres with K, D and project with P
  cv::Matx33d K = cv::Matx33d::eye();
  cv::Mat D;              ///< distortion coefficients (plumb_bob: k1 k2 p1 p2 k3); empty = none
  cv::Matx33d R = cv::Matx33d::eye();  ///< rectification rotation
  cv::Matx34d P = cv::Matx34d::eye();  ///< projection of the rectified image (principal point: P(0,2), P(1,2))
};

struct DetectedLine {
  double rho_px = 0.0;      ///< (u - cx) cos(gamma) + (v - cy) sin(gamma) = rho, rho >= 0
  double gamma_rad = 0.0;   ///< (-pi, pi]
  cv::Matx22d covariance;   ///< over (rho [px], gamma [rad])
  cv::Vec4d endpoints_px;   ///< u0 v0 u1 v1 in the rectified image
  cv::Vec4d raw_endpoints_px;  ///< the same in the input image (for drawing)
  double residual_stddev_px = 0.0;  ///< of the fit (before the floor and scale)
  int points = 0;           ///< run centres in the fit
};

/// What one detect() call dropped, for the node's diagnostics.
struct DetectorStats {
  int rejected_width = 0;  ///< segments of at least min_length_px whose paint width is outside the band
  int rejected_width_change = 0;  ///< ... whose width on the road changes along them (max_width_change)
};

class LaneMarkingDetector {
 public:
  explicit LaneMarkingDetector(const DetectorParams& params = DetectorParams());

  /// Detects the segments in a CV_8UC1 (grey), CV_8UC3 (BGR) or CV_8UC4 (BGRA) image. Throws
  /// DetectorInputError for an empty image or another type. `stats` (optional) counts what was dropped.
  std::vector<DetectedLine> detect(const cv::Mat& image, const CameraGeometry& camera,
                                   DetectorStats* stats = nullptr) const;

  /// The detections drawn on the image (BGR): the region of interest and each segment.
  static cv::Mat drawDetections(const cv::Mat& image, const std::vector<DetectedLine>& lines, int roi_top_row,
                                int roi_bottom_row);
  /// Rows [top, bottom) searched for an image of `rows` rows.
  void roiRows(int rows, int& top, int& bottom) const;

  const DetectorParams& params() const { return params_; }

 private:
  DetectorParams params_;
};

}  // namespace detector
}  // namespace dkff_localization
