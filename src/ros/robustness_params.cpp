// The `robustness` parameter struct (robustness_params.h).
#include "dkff_localization/ros/robustness_params.h"

#include <cmath>

namespace dkff_localization {

RobustnessParams loadRobustnessParams(const ParamReader& r) {
  RobustnessParams p;
  p.max_array_size = r.getInt("max_array_size", p.max_array_size);
  if (p.max_array_size < 1) r.fail("max_array_size", "must be >= 1");
  p.association_sigmas = r.getInRange("association_sigmas", p.association_sigmas, 0.0, 100.0);
  p.max_distance_from_map_origin_m =
      r.getPositive("max_distance_from_map_origin", p.max_distance_from_map_origin_m);
  p.max_pose_position_stddev_m = r.getPositive("max_pose_position_stddev", p.max_pose_position_stddev_m);
  p.reinitialize_after_s = r.getNonNegative("reinitialize_after", p.reinitialize_after_s);
  p.max_heading_stddev_rad = r.getInRange("max_heading_stddev", p.max_heading_stddev_rad, 0.0, M_PI);
  return p;
}

}  // namespace dkff_localization
