#include "dkff_localization/ros/parameters.h"

#include <set>

namespace dkff_localization {

const char* inputTypeName(InputType type) {
  switch (type) {
    case InputType::kGps:
      return "gps";
    case InputType::kOdometry:
      return "odometry";
    case InputType::kImu:
      return "imu";
    case InputType::kSteering:
      return "steering";
    case InputType::kRoadHeight:
      return "road_height";
    case InputType::kPoints3d:
      return "points3d";
    case InputType::kCameraPoints:
      return "camera_points";
    case InputType::kCameraLines:
      return "camera_lines";
    case InputType::kPose:
      return "pose";
    case InputType::kTwist:
      return "twist";
    case InputType::kGnssHeading:
      return "gnss_heading";
    case InputType::kGpsVelocity:
      return "gps_velocity";
  }
  return "unknown";
}

namespace {

constexpr int kCameraLinesDefaultIterations = 3;

// In the order of InputType; gps_velocity is not configured by itself (a gps input's velocity_topic).
const std::vector<std::string> kTypeNames = {"gps",          "odometry", "imu",           "steering",
                                             "road_height",  "points3d", "camera_points", "camera_lines",
                                             "pose",         "twist",    "gnss_heading"};

InputType parseType(const ParamReader& r) {
  const std::string t = r.getOneOf("type", "", kTypeNames);
  for (int i = 0; i < static_cast<int>(kTypeNames.size()); ++i) {
    if (kTypeNames[i] == t) return static_cast<InputType>(i);
  }
  r.fail("type", "unknown input type");
}

/// Probability of a chi-square quantile: [0, 1), 0 disables the test.
double probability(const ParamReader& r, const std::string& key, double def) {
  const double p = r.getDouble(key, def);
  if (!(p >= 0.0 && p < 1.0)) r.fail(key, "must be in [0, 1) (0 disables the test), got " + std::to_string(p));
  return p;
}

void loadFilterConfig(const ParamReader& r, core::LocalFilterConfig& f) {
  f.gate_probability = probability(r, "gate_probability", f.gate_probability);
  f.max_iterations = r.getInt("max_iterations", f.max_iterations);
  if (f.max_iterations < 1 || f.max_iterations > 20) r.fail("max_iterations", "must be in [1, 20]");
  f.fault_exclusion = r.getBool("fault_exclusion", f.fault_exclusion);
  f.consistency_probability = probability(r, "consistency_probability", f.consistency_probability);
  f.exclusion_time_s = r.getNonNegative("exclusion_time", f.exclusion_time_s);
  f.readmission_time_s = r.getNonNegative("readmission_time", f.readmission_time_s);
  f.nis_window_s = r.getPositive("nis_window", f.nis_window_s);
}

void loadInitialization(const ParamReader& r, InitializationParams& p) {
  p.mode = r.getOneOf("mode", p.mode, {"gps", "pose"});
  p.pose = r.getDoubles("pose", p.pose);
  if (p.pose.size() != 4) r.fail("pose", "must be [x, y, z, yaw] (4 numbers)");
  p.heading_from_imu = r.getString("heading_from_imu", p.heading_from_imu);
  p.heading_distance_m = r.getPositive("heading_distance", p.heading_distance_m);
  p.max_heading_time_s = r.getPositive("max_heading_time", p.max_heading_time_s);
  p.position_stddev_m = r.getPositive("position_stddev", p.position_stddev_m);
  p.yaw_stddev_rad = r.getPositive("yaw_stddev", p.yaw_stddev_rad);
  p.velocity_stddev_mps = r.getPositive("velocity_stddev", p.velocity_stddev_mps);
  p.vertical_velocity_stddev_mps = r.getPositive("vertical_velocity_stddev", p.vertical_velocity_stddev_mps);
  p.yaw_rate_stddev_radps = r.getPositive("yaw_rate_stddev", p.yaw_rate_stddev_radps);
  p.alpha_stddev_rad = r.getPositive("alpha_stddev", p.alpha_stddev_rad);
  p.alpha_rate_stddev_radps = r.getPositive("alpha_rate_stddev", p.alpha_rate_stddev_radps);
  p.phi_stddev_rad = r.getPositive("phi_stddev", p.phi_stddev_rad);
  p.c0_stddev_per_m = r.getPositive("c0_stddev", p.c0_stddev_per_m);
  p.c1_stddev_per_m2 = r.getPositive("c1_stddev", p.c1_stddev_per_m2);
  p.road_from_map = r.getBool("road_from_map", p.road_from_map);
  p.road_radius_m = r.getPositive("road_radius", p.road_radius_m);
  p.road_polyline_types = r.getStrings("road_polyline_types", p.road_polyline_types);
}

void loadMap(const ParamReader& r, MapParams& p) {
  p.source = r.getOneOf("source", p.source, {"topic", "service", "none"});
  p.region_radius_m = r.getPositive("region_radius", p.region_radius_m);
  p.refresh_distance_m = r.getPositive("refresh_distance", p.refresh_distance_m);
  if (p.refresh_distance_m >= p.region_radius_m) {
    r.fail("refresh_distance", "must be smaller than region_radius, or the vehicle leaves the region first");
  }
  p.request_period_s = r.getPositive("request_period", p.request_period_s);
}

void loadGpsOrigin(const ParamReader& r, GeodeticOrigin& o) {
  if (!r.has("projection") && !r.has("latitude") && !r.has("longitude")) return;  // not set: map's origin
  o.projection = r.getOneOf("projection", "utm", {"utm", "local_cartesian"});
  o.latitude_deg = r.getInRange("latitude", 0.0, -90.0, 90.0);
  o.longitude_deg = r.getInRange("longitude", 0.0, -180.0, 180.0);
  o.altitude_m = r.getDouble("altitude", 0.0);
  if (!r.has("latitude")) r.fail("latitude", "required when gps_origin is given");
  if (!r.has("longitude")) r.fail("longitude", "required when gps_origin is given");
  GeodeticConverter check;
  std::string error;
  if (!check.configure(o, &error)) r.fail("latitude", error);
}

}  // namespace

InputParams loadInputParams(const ParamReader& r, bool model_3d) {
  InputParams p;
  p.name = r.requireString("name");
  p.type = parseType(r);
  p.topic = r.requireString("topic");
  p.queue_size = r.getInt("queue_size", p.queue_size);
  if (p.queue_size < 1) r.fail("queue_size", "must be >= 1");
  p.filter.name = p.name;
  // The line model is strongly non-linear (paper eq 16-18): iterate its linearization unless told otherwise.
  if (p.type == InputType::kCameraLines) p.filter.max_iterations = kCameraLinesDefaultIterations;
  loadFilterConfig(r, p.filter);
  loadTimeOffsetParams(r, p);

  switch (p.type) {
    case InputType::kGps:
      p.use_altitude = r.getBool("use_altitude", model_3d);
      if (p.use_altitude && !model_3d) r.fail("use_altitude", "the 2d model has no altitude state");
      p.position_variance_m2 = r.getPositive("position_variance", p.position_variance_m2);
      loadCalibrationParams(r, p);
      loadGpsVelocityParams(r, p);
      break;
    case InputType::kOdometry:
      loadTwistInputParams(r, p);
      loadCalibrationParams(r, p);
      break;
    case InputType::kTwist:
      loadTwistInputParams(r, p);
      break;
    case InputType::kImu:
      p.use_yaw_rate = r.getBool("use_yaw_rate", p.use_yaw_rate);
      p.use_pitch_rate = r.getBool("use_pitch_rate", model_3d);
      p.use_longitudinal_accel = r.getBool("use_longitudinal_accel", p.use_longitudinal_accel);
      loadImuOrientationParams(r, model_3d, p);
      if (!model_3d && p.use_pitch_rate) r.fail("use_pitch_rate", "the 2d model has no climb angle");
      if (!model_3d && p.use_longitudinal_accel) {
        r.fail("use_longitudinal_accel", "the 2d model has no climb angle");
      }
      if (!p.use_yaw_rate && !p.use_pitch_rate && !p.use_longitudinal_accel && !p.use_orientation_yaw &&
          !p.use_orientation_pitch) {
        r.fail("use_yaw_rate", "an IMU input must use at least one of yaw rate, pitch rate, longitudinal accel, "
                               "orientation yaw, orientation pitch");
      }
      p.gravity_mps2 = r.getInRange("gravity", p.gravity_mps2, 9.7, 9.9);
      p.yaw_rate_variance = r.getPositive("yaw_rate_variance", p.yaw_rate_variance);
      p.pitch_rate_variance = r.getPositive("pitch_rate_variance", p.pitch_rate_variance);
      p.accel_variance = r.getPositive("accel_variance", p.accel_variance);
      p.unmodelled_accel_variance = r.getNonNegative("unmodelled_accel_variance", p.unmodelled_accel_variance);
      loadCalibrationParams(r, p);
      break;
    case InputType::kPose:
      loadPoseInputParams(r, model_3d, p);
      break;
    case InputType::kGnssHeading:
      loadGnssHeadingParams(r, p);
      break;
    case InputType::kGpsVelocity:  // not a configurable type (parseType never returns it)
    case InputType::kSteering:
      break;
    case InputType::kRoadHeight:
      if (!model_3d) r.fail("type", "road_height needs the 3d model (vertical clothoid states)");
      break;
    case InputType::kCameraPoints:
    case InputType::kCameraLines:
      p.camera_info_topic = r.requireString("camera_info_topic");
      p.min_depth_m = r.getPositive("min_depth", p.min_depth_m);
      p.rectified = r.getBool("rectified", p.rectified);
      [[fallthrough]];
    case InputType::kPoints3d:
      p.max_range_m = r.getPositive("max_range", p.max_range_m);
      p.max_candidates = r.getInt("max_candidates", p.max_candidates);
      if (p.max_candidates < 1) r.fail("max_candidates", "must be >= 1");
      if (p.type == InputType::kCameraLines) {
        p.polyline_types = r.getStrings("polyline_types", {});
        p.max_yaw_stddev_rad = r.getNonNegative("max_yaw_stddev", p.max_yaw_stddev_rad);
      }
      break;
  }
  return p;
}

bool LocalizerParams::carProfile() const {
  if (vehicle_profile == "car") return true;
  if (vehicle_profile == "skid") return false;
  for (const auto& in : inputs) {
    if (in.type == InputType::kSteering) return true;
  }
  return false;
}

LocalizerParams loadLocalizerParams(const XmlRpc::XmlRpcValue& tree, std::vector<std::string>* unused_keys) {
  ParamReader r(tree, "~");
  LocalizerParams p;
  p.model = r.getOneOf("model", p.model, {"2d", "3d"});
  p.vehicle_profile = r.getOneOf("vehicle_profile", p.vehicle_profile, {"auto", "car", "skid"});
  p.frequency_hz = r.getInRange("frequency", p.frequency_hz, 0.1, 1000.0);
  p.local_filters_frequency_hz =
      r.getInRange("local_filters_frequency", p.local_filters_frequency_hz, 0.01, 1000.0);
  p.wait_for_inputs = r.getOneOf("wait_for_inputs", p.wait_for_inputs, {"auto", "always", "never"});
  p.map_frame = r.getString("map_frame", p.map_frame);
  if (p.map_frame.empty()) r.fail("map_frame", "must not be empty");
  p.odom_frame = r.getString("odom_frame", p.odom_frame);
  p.base_frame = r.getString("base_frame", p.base_frame);
  if (p.base_frame.empty()) r.fail("base_frame", "must not be empty");
  if (p.base_frame == p.map_frame || p.odom_frame == p.map_frame || p.odom_frame == p.base_frame) {
    r.fail("odom_frame", "map_frame, odom_frame and base_frame must be different");
  }
  p.publish_tf = r.getBool("publish_tf", p.publish_tf);
  p.transform_timeout_s = r.getNonNegative("transform_timeout", p.transform_timeout_s);
  p.time_jump_threshold_s = r.getPositive("time_jump_threshold", p.time_jump_threshold_s);
  p.diagnostics_window_s = r.getPositive("diagnostics_window", p.diagnostics_window_s);
  p.unmodelled_variance = r.getPositive("unmodelled_variance", p.unmodelled_variance);
  p.centralized = r.getBool("centralized", p.centralized);
  p.master_watchdog = r.getBool("master_watchdog", p.master_watchdog);
  p.master_watchdog_timeout_s = r.getInRange("master_watchdog_timeout", p.master_watchdog_timeout_s, 1e-3, 60.0);
  p.dkff.out_of_order_window_s = r.getNonNegative("out_of_order_window", p.dkff.out_of_order_window_s);
  if (p.transform_timeout_s > p.dkff.out_of_order_window_s) {
    r.fail("transform_timeout", "must not exceed out_of_order_window (a delayed message would be too old)");
  }

  std::vector<std::string> unused;
  auto collect = [&unused](const ParamReader& child) {
    const auto u = child.unusedKeys();
    unused.insert(unused.end(), u.begin(), u.end());
  };

  const ParamReader motion = r.child("motion");
  p.motion = loadMotionParams(motion);
  collect(motion);
  const ParamReader init = r.child("initialization");
  loadInitialization(init, p.initialization);
  collect(init);
  const ParamReader map = r.child("map");
  loadMap(map, p.map);
  collect(map);
  const ParamReader origin = r.child("gps_origin");
  loadGpsOrigin(origin, p.gps_origin);
  collect(origin);
  const ParamReader robustness = r.child("robustness");
  p.robustness = loadRobustnessParams(robustness);
  collect(robustness);

  if (!r.has("inputs")) r.fail("inputs", "required list of inputs is missing (see config/default.yaml)");
  std::set<std::string> names;
  for (const auto& entry : r.childList("inputs")) {
    p.inputs.push_back(loadInputParams(entry, p.is3d()));
    if (!names.insert(p.inputs.back().name).second) {
      entry.fail("name", "duplicate input name '" + p.inputs.back().name + "'");
    }
    collect(entry);
  }
  if (p.inputs.empty()) r.fail("inputs", "must list at least one input");
  addGpsVelocityInputs(r, p.inputs, p.is3d());
  // A saved seeds file (issue 8, time_offset_params.cpp) replaces the inputs' time_offset.
  const ParamReader seeds = r.child("time_offset_seeds");
  applyTimeOffsetSeeds(seeds, p.inputs);
  collect(seeds);
  const ParamReader calibration_seeds = r.child("calibration_seeds");
  applyCalibrationSeeds(calibration_seeds, p.inputs);
  collect(calibration_seeds);
  p.time_offsets_file = r.getString("time_offsets_file", p.time_offsets_file);

  const std::string& imu_name = p.initialization.heading_from_imu;
  if (!imu_name.empty()) {
    bool found = false;
    for (const auto& in : p.inputs) found = found || (in.name == imu_name && in.type == InputType::kImu);
    if (!found) init.fail("heading_from_imu", "'" + imu_name + "' is not the name of an imu input");
  }
  if (p.initialization.mode == "gps") {
    bool gps = false;
    for (const auto& in : p.inputs) gps = gps || in.type == InputType::kGps;
    if (!gps) init.fail("mode", "'gps' needs a gps input; use 'pose' for GPS-free operation");
  }
  p.motion.profile = p.carProfile() ? core::VehicleProfile::kCar : core::VehicleProfile::kSkid;

  collect(r);
  if (unused_keys) *unused_keys = unused;
  return p;
}

}  // namespace dkff_localization
