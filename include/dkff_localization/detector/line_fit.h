// Straight-line geometry of the lane-marking detector (no ROS): total least squares fits of run centres,
// recursive splitting of a chain into straight pieces, merging of collinear pieces, and the Hesse normal form
// with its covariance propagated from the fit residuals.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace dkff_localization {
namespace detector {

/// A total least squares line through points: centroid, unit direction, and the extent along it.
struct LineFit {
  cv::Point2d centroid;
  cv::Point2d direction;       ///< unit
  double t_min = 0.0;          ///< [px] extent of the points along `direction` from the centroid
  double t_max = 0.0;
  double sum_t2 = 0.0;         ///< [px^2] sum of squared positions along the line (about the centroid)
  double residual_var = 0.0;   ///< [px^2] sum of squared perpendicular residuals / (n - 2)
  double max_residual = 0.0;   ///< [px] largest perpendicular residual
  int max_residual_index = -1;
  int n = 0;

  cv::Point2d at(double t) const { return centroid + t * direction; }
  double length() const { return t_max - t_min; }
  /// Signed perpendicular distance of p from the line.
  double distance(const cv::Point2d& p) const;
};

/// Fits points[begin, end). Needs >= 2 distinct points (else n = 0).
LineFit fitLine(const std::vector<cv::Point2d>& points, int begin, int end);

/// Splits points[begin, end) (ordered along a chain) into straight pieces whose residuals stay within
/// `tolerance_px`; pieces with fewer than `min_points` are dropped. Appends [begin, end) index pairs.
void splitStraight(const std::vector<cv::Point2d>& points, int begin, int end, double tolerance_px, int min_points,
                   std::vector<std::pair<int, int>>& pieces);

/// Hesse normal form (rho >= 0, gamma in (-pi, pi]) of the line through a and b, relative to the principal
/// point (cx, cy). When `reference_normal` is nonzero, the normal's sign follows it instead (rho may then be
/// negative): this keeps numerical derivatives continuous near rho = 0.
void hesseFromPoints(const cv::Point2d& a, const cv::Point2d& b, const cv::Point2d& principal_point,
                     double& rho_px, double& gamma_rad, const cv::Point2d& reference_normal = cv::Point2d(0, 0));

/// Covariance of (rho, gamma) of the fitted segment [at(t0), at(t1)]: the lateral offsets d0, d1 of the two
/// endpoints have covariance sigma^2 [[1/n + t0^2/S, 1/n + t0 t1/S], [., 1/n + t1^2/S]] (S = sum_t2), and
/// (rho, gamma) follow from them by the Jacobian of hesseFromPoints (central differences).
/// `floor_px` adds an independent lateral stddev to each endpoint: what the residuals cannot show (a straight
/// fit to a slightly curved marking, up to the split tolerance; residuals that are correlated along the line).
cv::Matx22d hesseCovariance(const LineFit& fit, double t0, double t1, double sigma_px,
                            const cv::Point2d& principal_point, double floor_px = 0.0);

}  // namespace detector
}  // namespace dkff_localization
