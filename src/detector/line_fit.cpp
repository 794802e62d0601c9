#include "dkff_localization/detector/line_fit.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace dkff_localization {
namespace detector {

double LineFit::distance(const cv::Point2d& p) const {
  const cv::Point2d d = p - centroid;
  return d.x * -direction.y + d.y * direction.x;
}

LineFit fitLine(const std::vector<cv::Point2d>& points, int begin, int end) {
  LineFit f;
  const int n = end - begin;
  if (n < 2) return f;
  cv::Point2d c(0, 0);
  for (int i = begin; i < end; ++i) c += points[i];
  c *= 1.0 / n;
  double sxx = 0, sxy = 0, syy = 0;
  for (int i = begin; i < end; ++i) {
    const cv::Point2d d = points[i] - c;
    sxx += d.x * d.x;
    sxy += d.x * d.y;
    syy += d.y * d.y;
  }
  if (sxx + syy <= 0.0) return f;
  // Principal axis of the 2x2 scatter matrix: the direction minimizing the perpendicular residuals.
  const double theta = 0.5 * std::atan2(2.0 * sxy, sxx - syy);
  f.centroid = c;
  f.direction = cv::Point2d(std::cos(theta), std::sin(theta));
  f.n = n;
  f.t_min = 1e300;
  f.t_max = -1e300;
  double ss = 0.0;
  for (int i = begin; i < end; ++i) {
    const cv::Point2d d = points[i] - c;
    const double t = d.dot(f.direction);
    const double r = f.distance(points[i]);
    f.t_min = std::min(f.t_min, t);
    f.t_max = std::max(f.t_max, t);
    f.sum_t2 += t * t;
    ss += r * r;
    if (std::abs(r) > f.max_residual) {
      f.max_residual = std::abs(r);
      f.max_residual_index = i;
    }
  }
  f.residual_var = n > 2 ? ss / (n - 2) : 0.0;
  return f;
}

void splitStraight(const std::vector<cv::Point2d>& points, int begin, int end, double tolerance_px, int min_points,
                   std::vector<std::pair<int, int>>& pieces) {
  // Iterative (explicit stack): a long curved chain must not recurse deeply.
  std::vector<std::pair<int, int>> stack{{begin, end}};
  while (!stack.empty()) {
    const auto [b, e] = stack.back();
    stack.pop_back();
    if (e - b < min_points) continue;
    // Split at the point farthest from the chord (Douglas-Peucker): for a chain bent once, that is the bend.
    const cv::Point2d a = points[b], z = points[e - 1];
    cv::Point2d dir = z - a;
    const double len = std::hypot(dir.x, dir.y);
    if (len <= 0.0) continue;
    dir *= 1.0 / len;
    double worst = 0.0;
    int worst_i = -1;
    for (int i = b + 1; i < e - 1; ++i) {
      const cv::Point2d d = points[i] - a;
      const double r = std::abs(d.x * -dir.y + d.y * dir.x);
      if (r > worst) {
        worst = r;
        worst_i = i;
      }
    }
    if (worst <= tolerance_px || worst_i < 0) {
      const LineFit f = fitLine(points, b, e);
      if (f.n > 0 && f.max_residual <= tolerance_px) {
        pieces.emplace_back(b, e);
        continue;
      }
      if (f.n == 0) continue;
      worst_i = std::clamp(f.max_residual_index, b + 1, e - 2);
    }
    // Second half pushed first: pieces come out in chain order.
    stack.emplace_back(worst_i, e);
    stack.emplace_back(b, worst_i);
  }
}

void hesseFromPoints(const cv::Point2d& a, const cv::Point2d& b, const cv::Point2d& principal_point,
                     double& rho_px, double& gamma_rad, const cv::Point2d& reference_normal) {
  cv::Point2d d = b - a;
  const double len = std::hypot(d.x, d.y);
  d *= 1.0 / len;
  cv::Point2d normal(-d.y, d.x);
  const cv::Point2d p = a - principal_point;
  double rho = normal.dot(p);
  const bool use_reference = reference_normal.x != 0.0 || reference_normal.y != 0.0;
  if ((use_reference && normal.dot(reference_normal) < 0.0) || (!use_reference && rho < 0.0)) {
    normal = -normal;
    rho = -rho;
  }
  rho_px = rho;
  gamma_rad = std::atan2(normal.y, normal.x);
}

cv::Matx22d hesseCovariance(const LineFit& fit, double t0, double t1, double sigma_px,
                            const cv::Point2d& principal_point, double floor_px) {
  const double s2 = sigma_px * sigma_px;
  const double S = std::max(fit.sum_t2, 1e-9);
  const double inv_n = 1.0 / std::max(fit.n, 1);
  // Covariance of the lateral offsets of the fitted line at t0 and t1 (offset and slope errors of the fit are
  // independent about the centroid: var(offset) = sigma^2 / n, var(slope) = sigma^2 / S).
  const double f2 = floor_px * floor_px;
  const cv::Matx22d C_d(s2 * (inv_n + t0 * t0 / S) + f2, s2 * (inv_n + t0 * t1 / S),
                        s2 * (inv_n + t0 * t1 / S), s2 * (inv_n + t1 * t1 / S) + f2);
  const cv::Point2d normal(-fit.direction.y, fit.direction.x);
  const cv::Point2d p0 = fit.at(t0), p1 = fit.at(t1);
  double rho_ref, gamma_ref;
  hesseFromPoints(p0, p1, principal_point, rho_ref, gamma_ref);
  const cv::Point2d ref_normal(std::cos(gamma_ref), std::sin(gamma_ref));
  // Jacobian d(rho, gamma) / d(d0, d1) by central differences; gamma differences are small (no wrap).
  const double h = 0.01;  // [px]
  cv::Matx22d J;
  for (int k = 0; k < 2; ++k) {
    const cv::Point2d dp0 = k == 0 ? h * normal : cv::Point2d(0, 0);
    const cv::Point2d dp1 = k == 1 ? h * normal : cv::Point2d(0, 0);
    double rp, gp, rm, gm;
    hesseFromPoints(p0 + dp0, p1 + dp1, principal_point, rp, gp, ref_normal);
    hesseFromPoints(p0 - dp0, p1 - dp1, principal_point, rm, gm, ref_normal);
    double dg = gp - gm;
    if (dg > M_PI) dg -= 2 * M_PI;
    if (dg < -M_PI) dg += 2 * M_PI;
    J(0, k) = (rp - rm) / (2 * h);
    J(1, k) = dg / (2 * h);
  }
  const cv::Matx22d R = J * C_d * J.t();
  return 0.5 * (R + R.t());
}

}  // namespace detector
}  // namespace dkff_localization
