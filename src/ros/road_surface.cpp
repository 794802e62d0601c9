#include "dkff_localization/ros/road_surface.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dkff_localization {

namespace {

constexpr double kMinAlphaStddevRad = 0.01;
const double kAlongCos = std::cos(25.0 * M_PI / 180.0);  ///< a segment "runs along the heading" within this

struct WeightedMean {
  double sum_w = 0.0, sum_wx = 0.0, sum_wxx = 0.0;
  void add(double x, double w) { sum_w += w, sum_wx += w * x, sum_wxx += w * x * x; }
  double mean() const { return sum_wx / sum_w; }
  double spread2() const { return std::max(0.0, sum_wxx / sum_w - mean() * mean()); }
};

}  // namespace

std::optional<RoadSurface> roadSurfaceAt(const MapSnapshot& map, const RoadSurfaceQuery& q) {
  if (!q.position_m.allFinite() || !std::isfinite(q.yaw_rad) || !(q.radius_m > 0.0)) return std::nullopt;
  const Eigen::Vector2d p = q.position_m.head<2>();
  const Eigen::Vector2d heading(std::cos(q.yaw_rad), std::sin(q.yaw_rad));
  WeightedMean z, grade;
  int count = 0;
  for (const auto* pl : map.polylinesNear(q.position_m, q.radius_m + q.z_tolerance_m, q.types)) {
    double best_d = std::numeric_limits<double>::infinity(), best_z = 0.0, best_grade = 0.0;
    bool best_along = false;
    for (std::size_t i = 0; i + 1 < pl->points_m.size(); ++i) {
      const core::Vector3 &a = pl->points_m[i], &b = pl->points_m[i + 1];
      const Eigen::Vector2d ab = (b - a).head<2>();
      const double len = ab.norm();
      if (!(len > 1e-6)) continue;
      const double t = std::clamp((p - a.head<2>()).dot(ab) / (len * len), 0.0, 1.0);
      const double d = (a.head<2>() + t * ab - p).norm();
      const double zi = a.z() + t * (b.z() - a.z());
      if (d > q.radius_m || std::abs(zi - q.position_m.z()) > q.z_tolerance_m || d >= best_d) continue;
      best_d = d, best_z = zi;
      const double c = ab.dot(heading) / len;
      best_along = std::abs(c) >= kAlongCos;
      // Grade along the heading: rise over the horizontal run, signed by the segment's direction.
      best_grade = (b.z() - a.z()) / len * (c >= 0.0 ? 1.0 : -1.0);
    }
    if (!std::isfinite(best_d)) continue;
    const double w = 1.0 / (best_d + 0.5);
    z.add(best_z, w);
    if (best_along) grade.add(best_grade, w);
    ++count;
  }
  if (count == 0) return std::nullopt;
  RoadSurface s;
  s.polylines = count;
  s.z_m = z.mean();
  // Markings are painted on the road, but the map is not exact.
  s.z_variance_m2 = z.spread2() + q.min_z_stddev_m * q.min_z_stddev_m;
  if (grade.sum_w > 0.0) {
    s.has_alpha = true;
    s.alpha_rad = std::atan(grade.mean());
    s.alpha_variance_rad2 = grade.spread2() + kMinAlphaStddevRad * kMinAlphaStddevRad;
  }
  return s;
}

}  // namespace dkff_localization
