// The schema tables (param_tables.h): every key of the node's private namespace outside the input types'
// own keys, with unit, allowed range and meaning. The defaults are the structs' initializers
// (parameters.h, robustness_params.h, core/motion_params.h, core/local_filter_config.h, core/time_offset.h).
#include "dkff_localization/ros/param_tables.h"

namespace dkff_localization {

namespace {
using P = ParamSpec;
}  // namespace

const ParamTable<LocalizerParams>& topLevelParams() {
  using S = LocalizerParams;
  static const ParamTable<S> t = {
      field<S>(P("model", "", "`3d` Filter3D (13 states, climb angle, vertical clothoid, paper eq 1-5) or `2d` "
                              "Filter2D (7 states, flat road, eq 6-8)").oneOf({"2d", "3d"}),
               [](auto& p) -> auto& { return p.model; }),
      field<S>(P("vehicle_profile", "", "`car`: bicycle constraint yaw_rate = v tan(phi) / L (eq 1); `skid`: yaw "
                                        "rate free; `auto`: car when a steering input exists")
                   .oneOf({"auto", "car", "skid"}),
               [](auto& p) -> auto& { return p.vehicle_profile; }),
      field<S>(P("frequency", "Hz", "output rate of odometry/filtered and TF; with `use_sim_time` on the grid of "
                                    "multiples of its period of `/clock`").in(0.1, 1000.0),
               [](auto& p) -> auto& { return p.frequency_hz; }),
      field<S>(P("local_filters_frequency", "Hz", "rate of `~local_filters`; at most `frequency` (it goes out with "
                                                  "an output tick)").in(0.01, 1000.0),
               [](auto& p) -> auto& { return p.local_filters_frequency_hz; }),
      field<S>(P("wait_for_inputs", "", "`always`: fuse only as far as every input still delivering (a message "
                                        "within 0.5 s of wall time) has reached, so the estimate does not depend "
                                        "on replay speed or load; `never`: fuse up to the clock, re-filter late "
                                        "data (lowest output latency); `auto`: `always` with `use_sim_time`")
                   .oneOf({"auto", "always", "never"}),
               [](auto& p) -> auto& { return p.wait_for_inputs; }),
      field<S>(P("map_frame", "", "frame of the estimate and of the HD map; not empty"),
               [](auto& p) -> auto& { return p.map_frame; }),
      field<S>(P("odom_frame", "", "TF map -> odom when base_link's parent is this frame, else map -> base_link; "
                                   "`\"\"` = always map -> base_link"),
               [](auto& p) -> auto& { return p.odom_frame; }),
      field<S>(P("base_frame", "", "the vehicle frame; not empty; the three frames all different"),
               [](auto& p) -> auto& { return p.base_frame; }),
      field<S>(P("publish_tf", "", "publish the TF"), [](auto& p) -> auto& { return p.publish_tf; }),
      field<S>(P("transform_timeout", "s", "how long a message waits for a missing TF; <= `out_of_order_window`")
                   .nonNegative(),
               [](auto& p) -> auto& { return p.transform_timeout_s; }),
      field<S>(P("time_jump_threshold", "s", "a clock jump back by more than this resets (bag loop); also how far "
                                             "ahead of the clock a stamp (message, set_pose) may be").positive(),
               [](auto& p) -> auto& { return p.time_jump_threshold_s; }),
      field<S>(P("diagnostics_window", "s", "window of the per-input message rate in /diagnostics").positive(),
               [](auto& p) -> auto& { return p.diagnostics_window_s; }),
      field<S>(P("unmodelled_variance", "m^2, rad^2", "variance in odometry/filtered of components the model lacks "
                                                      "(roll; z and pitch in 2d; their rates)").positive(),
               [](auto& p) -> auto& { return p.unmodelled_variance; }),
      field<S>(P("centralized", "", "every input in one local filter: the DKFF is then exactly a centralized EKF "
                                    "(the first input's filter options apply to all); for comparisons"),
               [](auto& p) -> auto& { return p.centralized; }),
      field<S>(P("master_watchdog", "", "standalone node: exit with code 2 when the master is lost or restarted "
                                        "(see Behaviour)"),
               [](auto& p) -> auto& { return p.master_watchdog; }),
      field<S>(P("master_watchdog_timeout", "s", "how long the master may not answer").in(1e-3, 60.0),
               [](auto& p) -> auto& { return p.master_watchdog_timeout_s; }),
      field<S>(P("out_of_order_window", "s", "measurements up to this much older than the filter time are fused "
                                             "exactly (re-filtering from a saved state); older ones are dropped "
                                             "and counted").nonNegative(),
               [](auto& p) -> auto& { return p.dkff.out_of_order_window_s; }),
      field<S>(P("time_offsets_file", "", "where `~save_time_offsets` and the shutdown write the offsets as "
                                          "`time_offset_seeds`; `\"\"` = not written on shutdown"),
               [](auto& p) -> auto& { return p.time_offsets_file; }),
  };
  return t;
}

const ParamTable<core::MotionParams>& motionParams() {
  using S = core::MotionParams;
  static const ParamTable<S> t = {
      field<S>(P("wheelbase", "m", "L of the bicycle model (car profile)").positive(),
               [](auto& m) -> auto& { return m.wheelbase_m; }),
      field<S>(P("accel_psd", "m^2/s^3", "forward acceleration noise").positive(),
               [](auto& m) -> auto& { return m.accel_psd_m2_s3; }),
      field<S>(P("side_slip_psd", "m^2/s^3", "body-lateral and body-vertical acceleration noise").positive(),
               [](auto& m) -> auto& { return m.side_slip_psd_m2_s3; }),
      field<S>(P("side_slip_time_constant", "s", "the lateral/vertical body velocity relaxes to 0 with this")
                   .positive(),
               [](auto& m) -> auto& { return m.side_slip_time_constant_s; }),
      field<S>(P("yaw_accel_psd", "rad^2/s^3", "skid: yaw acceleration (yaw-rate random walk)").positive(),
               [](auto& m) -> auto& { return m.yaw_accel_psd_rad2_s3; }),
      field<S>(P("yaw_slip_psd", "rad^2/s^3", "car: deviation of the yaw rate from the bicycle rate (stationary "
                                              "stddev sqrt(psd tau / 2))").positive(),
               [](auto& m) -> auto& { return m.yaw_slip_psd_rad2_s3; }),
      field<S>(P("yaw_slip_time_constant", "s", "car: that deviation relaxes to 0 with this").positive(),
               [](auto& m) -> auto& { return m.yaw_slip_time_constant_s; }),
      field<S>(P("steering_rate_psd", "rad^2/s", "steering rate dphi/dt (steering-angle random walk)").positive(),
               [](auto& m) -> auto& { return m.steering_rate_psd_rad2_s; }),
      field<S>(P("pitch_accel_psd", "rad^2/s^3", "3d: deviation of the pitch rate from c0 v (eq 4)").positive(),
               [](auto& m) -> auto& { return m.pitch_accel_psd_rad2_s3; }),
      field<S>(P("pitch_time_constant", "s", "3d: that deviation relaxes to 0 with this").positive(),
               [](auto& m) -> auto& { return m.pitch_time_constant_s; }),
      field<S>(P("c1_psd", "1/(m^4 s)", "3d: dc1/dt of the vertical clothoid (eq 3)").positive(),
               [](auto& m) -> auto& { return m.c1_psd_1_m4_s; }),
      field<S>(P("max_step", "s", "longer predictions are integrated in sub-steps of this").in(1e-4, 1.0),
               [](auto& m) -> auto& { return m.max_step_s; }),
      field<S>(P("max_climb_angle", "rad", "clamp of the climb angle alpha").in(0.01, 1.5),
               [](auto& m) -> auto& { return m.max_climb_angle_rad; }),
      field<S>(P("max_steering_angle", "rad", "clamp of the steering angle phi").in(0.01, 1.5),
               [](auto& m) -> auto& { return m.max_steering_angle_rad; }),
  };
  return t;
}

const ParamTable<InitializationParams>& initializationParams() {
  using S = InitializationParams;
  static const ParamTable<S> t = {
      field<S>(P("mode", "", "`gps` (needs a gps input): start at the first GPS fixes, heading from the direction "
                             "of motion; `pose`: start at `pose` with the first measurement").oneOf({"gps", "pose"}),
               [](auto& p) -> auto& { return p.mode; }),
      field<S>(P("pose", "m, m, m, rad", "pose mode: x y z yaw of base_link in map_frame (4 numbers)"),
               [](auto& p) -> auto& { return p.pose; }),
      field<S>(P("heading_from_imu", "", "name of an imu input whose first orientation gives the initial yaw (and "
                                         "climb angle); `\"\"` = yaw from pose / the GPS track"),
               [](auto& p) -> auto& { return p.heading_from_imu; }),
      field<S>(P("heading_distance", "m", "gps mode: track length for the heading (a line fit through the fixes)")
                   .positive(),
               [](auto& p) -> auto& { return p.heading_distance_m; }),
      field<S>(P("max_heading_time", "s", "gps mode: older fixes are forgotten (vehicle standing)").positive(),
               [](auto& p) -> auto& { return p.max_heading_time_s; }),
      field<S>(P("position_stddev", "m", "initial position stddev where the source gives none").positive(),
               [](auto& p) -> auto& { return p.position_stddev_m; }),
      field<S>(P("yaw_stddev", "rad", "initial yaw stddev (pose mode, set_pose without covariance); after a lost "
                                      "heading, a GPS track shorter than heading_distance whose heading is this "
                                      "accurate re-initializes").positive(),
               [](auto& p) -> auto& { return p.yaw_stddev_rad; }),
      field<S>(P("velocity_stddev", "m/s", "horizontal velocity (start speed unknown; small values gate a moving "
                                           "vehicle's first odometry)").positive(),
               [](auto& p) -> auto& { return p.velocity_stddev_mps; }),
      field<S>(P("vertical_velocity_stddev", "m/s", "3d: vertical velocity").positive(),
               [](auto& p) -> auto& { return p.vertical_velocity_stddev_mps; }),
      field<S>(P("yaw_rate_stddev", "rad/s", "yaw rate").positive(),
               [](auto& p) -> auto& { return p.yaw_rate_stddev_radps; }),
      field<S>(P("alpha_stddev", "rad", "climb angle").positive(), [](auto& p) -> auto& { return p.alpha_stddev_rad; }),
      field<S>(P("alpha_rate_stddev", "rad/s", "climb-angle rate").positive(),
               [](auto& p) -> auto& { return p.alpha_rate_stddev_radps; }),
      field<S>(P("phi_stddev", "rad", "steering angle").positive(), [](auto& p) -> auto& { return p.phi_stddev_rad; }),
      field<S>(P("c0_stddev", "1/m", "vertical curvature").positive(),
               [](auto& p) -> auto& { return p.c0_stddev_per_m; }),
      field<S>(P("c1_stddev", "1/m^2", "its rate of change").positive(),
               [](auto& p) -> auto& { return p.c1_stddev_per_m2; }),
      field<S>(P("road_from_map", "", "gps mode, 3d: start height and climb angle from the map's ground-level "
                                      "polylines within `road_radius` (GPS altitude is ~1 m noisy)"),
               [](auto& p) -> auto& { return p.road_from_map; }),
      field<S>(P("road_radius", "m", "horizontal search radius of those polylines").positive(),
               [](auto& p) -> auto& { return p.road_radius_m; }),
      field<S>(P("road_polyline_types", "", "ground-level polyline types (not sign or light faces)"),
               [](auto& p) -> auto& { return p.road_polyline_types; }),
  };
  return t;
}

const ParamTable<MapParams>& mapParams() {
  using S = MapParams;
  static const ParamTable<S> t = {
      field<S>(P("source", "", "`topic`: the latched `map`; `service`: regions from `get_map_region` around the "
                               "estimate; `none`: no map").oneOf({"topic", "service", "none"}),
               [](auto& p) -> auto& { return p.source; }),
      field<S>(P("region_radius", "m", "service: radius of each requested region").positive(),
               [](auto& p) -> auto& { return p.region_radius_m; }),
      field<S>(P("refresh_distance", "m", "service: request a new region after moving this far (< region_radius)")
                   .positive(),
               [](auto& p) -> auto& { return p.refresh_distance_m; }),
      field<S>(P("request_period", "s", "service: how often the need for a new region is checked").positive(),
               [](auto& p) -> auto& { return p.request_period_s; }),
  };
  return t;
}

const ParamTable<RobustnessParams>& robustnessParams() {
  using S = RobustnessParams;
  static const ParamTable<S> t = {
      field<S>(P("max_array_size", "", "elements per detection / image point / image line array; larger arrays are "
                                       "dropped whole and counted").atLeast(1),
               [](auto& p) -> auto& { return p.max_array_size; }),
      field<S>(P("association_sigmas", "", "map-relative measurements wait while the estimate is too uncertain to "
                                           "associate them (docs/ROBUSTNESS.md); 0 = never").in(0.0, 100.0),
               [](auto& p) -> auto& { return p.association_sigmas; }),
      field<S>(P("max_distance_from_map_origin", "m", "set_pose / initialpose farther away are refused").positive(),
               [](auto& p) -> auto& { return p.max_distance_from_map_origin_m; }),
      field<S>(P("max_pose_position_stddev", "m", "set_pose / initialpose with a larger position stddev (or yaw "
                                                  "stddev > pi) are refused").positive(),
               [](auto& p) -> auto& { return p.max_pose_position_stddev_m; }),
      field<S>(P("reinitialize_after", "s", "GPS inconsistent this long with a self-consistent track and no map "
                                            "feature fused: re-initialize from GPS; 0 = never").nonNegative(),
               [](auto& p) -> auto& { return p.reinitialize_after_s; }),
      field<S>(P("max_heading_stddev", "rad", "beyond this yaw stddev after a silence of every input the heading is "
                                              "lost: every input but a pose or heading waits (`waiting`) until a "
                                              "re-initialization from the GPS track driven since "
                                              "(docs/ROBUSTNESS.md); 0 = never").in(0.0, 3.14159),
               [](auto& p) -> auto& { return p.max_heading_stddev_rad; }),
  };
  return t;
}

const ParamTable<GeodeticOrigin>& gpsOriginParams() {
  using S = GeodeticOrigin;
  static const ParamTable<S> t = {
      field<S>(P("projection", "", "the GPS projection when the map gives none; the block is optional (the map's "
                                   "origin wins)").oneOf({"utm", "local_cartesian"}).shownAs("unset (`utm` in the block)"),
               [](auto& o) -> auto& { return o.projection; }),
      field<S>(P("latitude", "deg", "origin latitude").in(-90.0, 90.0).requiredKey().shownAs("required with the block"),
               [](auto& o) -> auto& { return o.latitude_deg; }),
      field<S>(P("longitude", "deg", "origin longitude").in(-180.0, 180.0).requiredKey()
                   .shownAs("required with the block"),
               [](auto& o) -> auto& { return o.longitude_deg; }),
      field<S>(P("altitude", "m", "origin altitude"), [](auto& o) -> auto& { return o.altitude_m; }),
  };
  return t;
}

const ParamTable<InputParams>& commonInputParams() {
  using S = InputParams;
  static const ParamTable<S> t = {
      field<S>(P("topic", "", "the subscribed topic (relative, remappable)").requiredKey(),
               [](auto& p) -> auto& { return p.topic; }),
      field<S>(P("queue_size", "msgs", "subscriber queue (large: `rosbag play -r 100` delivers thousands of messages "
                                       "a second; an overflow shows in `dropped_queue`)").atLeast(1),
               [](auto& p) -> auto& { return p.queue_size; }),
      field<S>(P("gate_probability", "", "chi-square quantile of the Mahalanobis gate; 0 disables").probability(),
               [](auto& p) -> auto& { return p.filter.gate_probability; }),
      field<S>(P("max_iterations", "", "iterated linearization; lines need it: from a 0.6 m lateral error a single "
                                       "step can end with the lines gated").in(1, 20),
               [](auto& p) -> auto& { return p.filter.max_iterations; }),
      field<S>(P("fault_exclusion", "", "exclude the filter while inconsistent with the master"),
               [](auto& p) -> auto& { return p.filter.fault_exclusion; }),
      field<S>(P("consistency_probability", "", "chi-square quantile of the local-vs-master test").probability(),
               [](auto& p) -> auto& { return p.filter.consistency_probability; }),
      field<S>(P("exclusion_time", "s", "inconsistent this long: excluded").nonNegative(),
               [](auto& p) -> auto& { return p.filter.exclusion_time_s; }),
      field<S>(P("readmission_time", "s", "consistent again this long: re-admitted").nonNegative(),
               [](auto& p) -> auto& { return p.filter.readmission_time_s; }),
      field<S>(P("nis_window", "s", "window of the average NIS").positive(),
               [](auto& p) -> auto& { return p.filter.nis_window_s; }),
      field<S>(P("time_offset", "s", "fixed offset: measurement time = stamp + time_offset (data 0.15 s older than "
                                     "their stamp: -0.15; Sensor time offsets)").in(-10.0, 10.0),
               [](auto& p) -> auto& { return p.time_offset_s; }),
      field<S>(P("estimate_time_offset", "", "estimate a correction d of the offset online with the vehicle state"),
               [](auto& p) -> auto& { return p.estimate_time_offset; }),
      field<S>(P("time_offset_stddev", "s", "prior stddev of d (its mean is 0)").positive(),
               [](auto& p) -> auto& { return p.time_offset_estimation.prior_stddev_s; }),
      field<S>(P("time_offset_bound", "s", "\\|d\\| is clamped to it; >= time_offset_stddev").positive(),
               [](auto& p) -> auto& { return p.time_offset_estimation.bound_s; }),
      field<S>(P("time_offset_process_noise", "s^2/s", "random-walk density of d").nonNegative(),
               [](auto& p) -> auto& { return p.time_offset_estimation.process_noise_s2_per_s; }),
      field<S>(P("time_offset_observability", "", "a measurement informs d only where its rate of change is "
                                                  "significant at this chi-square probability; 0 = always")
                   .probability(),
               [](auto& p) -> auto& { return p.time_offset_estimation.observability_probability; }),
  };
  return t;
}

std::vector<ParamRow> structuralParamRows() {
  std::vector<ParamRow> rows;
  auto add = [&rows](ParamSpec spec, ParamType type, const std::string& shown) {
    spec.as(type).shownAs(shown);
    rows.push_back({spec, std::string()});
  };
  add(P("time_offset_seeds", "s", "`{<input>: offset}` from a file of `~save_time_offsets` (load it as a parameter "
                                  "file): replaces that input's `time_offset`"),
      ParamType::kMap, "`{}`");
  add(P("calibration_seeds", "-, rad/s", "`{<input>: value}` from the same file: an odometry input's speed scale "
                                         "factor or an imu input's gyro bias, the prior of its online estimate"),
      ParamType::kMap, "`{}`");
  add(P("inputs", "", "one map per input (below); at least one"), ParamType::kList, "required");
  return rows;
}

}  // namespace dkff_localization
