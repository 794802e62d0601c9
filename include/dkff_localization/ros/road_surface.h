// The road surface under the vehicle from the HD map's ground-level polylines (lane markings, curbs): the
// vehicle stands on the road, so its height and climb angle at initialization come from the map instead of
// GPS altitude (1 m noise; the camera is only ~1.4 m above the road, so lane lines linearized at a height
// that is 1 m off pull the first update into a wrong minimum).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "dkff_localization/ros/map_cache.h"

namespace dkff_localization {

struct RoadSurface {
  double z_m = 0.0;                  ///< road height at the query point [m]
  double z_variance_m2 = 0.0;        ///< spread of the polylines' heights + a floor [m^2]
  bool has_alpha = false;            ///< a polyline ran along the heading
  double alpha_rad = 0.0;            ///< climb angle of the road along the heading (nose up positive)
  double alpha_variance_rad2 = 0.0;  ///< spread of the grades + a floor [rad^2]
  int polylines = 0;                 ///< how many polylines contributed
};

struct RoadSurfaceQuery {
  core::Vector3 position_m = core::Vector3::Zero();  ///< x, y of base_link; z: the prior's height
  double z_tolerance_m = 5.0;      ///< only polylines within this height of the prior (other levels)
  double yaw_rad = 0.0;            ///< heading: the grade is taken along it
  double radius_m = 8.0;           ///< horizontal search radius [m]
  std::vector<std::string> types;  ///< ground-level polyline types; empty = all
  double min_z_stddev_m = 0.1;     ///< the map's height error: floor of z_variance_m2's stddev [m]
};

/// The road under q.position_m: per polyline within the radius, the height of its horizontally closest point;
/// their inverse-distance-weighted mean. The grade along the heading from the segments that run within 25 deg
/// of it. nullopt without a polyline nearby.
std::optional<RoadSurface> roadSurfaceAt(const MapSnapshot& map, const RoadSurfaceQuery& q);

}  // namespace dkff_localization
