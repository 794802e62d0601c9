// The `robustness` parameter struct: bounds on what the localizer accepts (array sizes, poses, covariances),
// when map-relative inputs may associate, and when the estimate is re-initialized from GPS
// (docs/ROBUSTNESS.md). Loaded by loadLocalizerParams (src/ros/robustness_params.cpp).
#pragma once

#include "dkff_localization/ros/param_reader.h"

namespace dkff_localization {

struct RobustnessParams {
  /// Detections, image points or image lines per message; a larger array is dropped whole and counted.
  int max_array_size = 2000;
  /// Map-relative measurements wait while this many standard deviations of their predicted value (the
  /// estimate's uncertainty projected into measurement space, with R) reach half the distance between the
  /// nearest candidates (nearest-neighbour association could pick the wrong one), or while the horizontal
  /// position stddev times this reaches the input's max_range (the right element may not be a candidate).
  double association_sigmas = 3.0;
  /// [m] set_pose / initialpose positions farther than this from the map origin are refused.
  double max_distance_from_map_origin_m = 1e6;
  /// [m] set_pose / initialpose: a position standard deviation above this is refused (the yaw's is refused
  /// above pi rad).
  double max_pose_position_stddev_m = 100.0;
  /// [s] a GPS input that has been excluded or gated this long while its own fixes agree with each other
  /// re-initializes the filter from its track (docs/ROBUSTNESS.md); 0 = never.
  double reinitialize_after_s = 8.0;
  /// [rad] beyond this yaw stddev (e.g. after seconds without any input) the heading is lost: a linearized
  /// update would turn a position offset into a wrong heading with a tight covariance, so the inputs whose
  /// model depends on the heading wait until the filter is re-initialized from a new GPS track; 0 = never.
  double max_heading_stddev_rad = 0.5;
};

/// The `robustness` struct of the node's private namespace; throws ParameterError naming a bad key.
RobustnessParams loadRobustnessParams(const ParamReader& r);

}  // namespace dkff_localization
