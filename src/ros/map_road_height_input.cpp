// map_road_height: the wheels are on the road, so base_link's height is the map's road height under it. Fed
// continuously, it holds the height that a single lane line cannot separate from the lateral offset (a line
// on the road observes their ratio, eq 16-18), which GPS altitude (~1 m noise) does not hold either.
#include <cmath>

#include "dkff_localization/core/measurements/absolute_pose.h"
#include "dkff_localization/ros/inputs.h"
#include "dkff_localization/ros/road_surface.h"

namespace dkff_localization {

Conversion convertMapRoadHeight(const nav_msgs::Odometry& msg, const InputContext& ctx, MapRoadHeightTrack* track) {
  Conversion c;
  c.stamp_s = msg.header.stamp.toSec();
  const InputParams& p = *ctx.params;
  if (!ctx.state || !ctx.covariance) return Conversion::notReady("no estimate yet");
  if (!ctx.map) return Conversion::notReady("no map yet");
  const core::Vector& x = *ctx.state;
  const core::Matrix& P = *ctx.covariance;
  const core::StateIndex& idx = ctx.idx;
  const Eigen::Vector2d xy(x(idx.x), x(idx.y));
  if (track && track->last_xy_m && (xy - *track->last_xy_m).norm() < p.road_height_spacing_m) return c;
  RoadSurfaceQuery q;
  q.position_m = core::Vector3(xy.x(), xy.y(), x(idx.z));
  q.z_tolerance_m = 3.0 * std::sqrt(std::max(P(idx.z, idx.z), 0.0)) + 1.0;  // not a bridge above or below
  q.yaw_rad = x(idx.yaw);
  q.radius_m = p.max_range_m;
  q.types = p.polyline_types;
  q.min_z_stddev_m = p.road_height_stddev_m;
  const auto road = roadSurfaceAt(*ctx.map, q);
  if (!road) return Conversion::notReady("no ground-level map polyline within road_radius of the estimate");
  // The surface is taken at the estimated position: its grade turns the horizontal uncertainty along the
  // heading into height uncertainty.
  double variance = road->z_variance_m2;
  if (road->has_alpha) {
    const Eigen::Vector2d u(std::cos(q.yaw_rad), std::sin(q.yaw_rad));
    const double along = u.x() * u.x() * P(idx.x, idx.x) + 2.0 * u.x() * u.y() * P(idx.x, idx.y) +
                         u.y() * u.y() * P(idx.y, idx.y);
    const double g = std::tan(road->alpha_rad);
    variance += g * g * std::max(along, 0.0);
  }
  if (!std::isfinite(road->z_m) || !(variance > 0.0) || !std::isfinite(variance)) {
    return Conversion::invalid("road surface not finite");
  }
  core::PoseAxes axes;
  axes.z = true;
  auto model = std::make_shared<core::AbsolutePose>(axes);
  if (!model->supports(idx)) return Conversion::invalid("map_road_height needs the 3d model");
  core::Measurement m;
  m.candidates.push_back(model);
  m.z = core::Vector::Constant(1, road->z_m);
  m.R = core::Matrix::Constant(1, 1, variance);
  c.measurements.push_back(std::move(m));
  if (track) track->last_xy_m = xy;
  return c;
}

}  // namespace dkff_localization
