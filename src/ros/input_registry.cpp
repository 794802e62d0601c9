// The input-type registry (input_registry.h): per type its keys with unit, range and meaning, the defaults
// that differ by type, the rules between keys, its channel and its traits (yaw rate, calibrations, inputs
// it adds). A new type is one entry of inputTypes() below.
#include "dkff_localization/ros/input_registry.h"

#include <cmath>
#include <stdexcept>

#include "dkff_localization/ros/input_channel.h"
#include "localizer_core_submit.h"

namespace dkff_localization {

namespace {

using P = ParamSpec;
using S = InputParams;
using Keys = ParamTable<InputParams>;
using Twist = geometry_msgs::TwistWithCovarianceStamped;

// Keys that several types share (one spec each, so that the documentation lists them once).
const ParamField<S> kUseSpeed = field<S>(P("use_speed", "", "fuse the forward speed (twist.linear.x)"),
                                         [](auto& p) -> auto& { return p.use_speed; });
const ParamField<S> kUseYawRate = field<S>(P("use_yaw_rate", "", "fuse the yaw rate (angular.z)"),
                                           [](auto& p) -> auto& { return p.use_yaw_rate; });
const ParamField<S> kYawRateVariance = field<S>(
    P("yaw_rate_variance", "(rad/s)^2", "where the message's yaw-rate variance is zero (unknown)").positive(),
    [](auto& p) -> auto& { return p.yaw_rate_variance; });
const ParamField<S> kYawOffset = field<S>(
    P("yaw_offset", "rad", "added to the measured yaw (magnetic declination, antenna baseline angle); a larger "
                           "value is a unit mistake (degrees)")
        .in(-2.0 * M_PI, 2.0 * M_PI)
        .rangeShownAs("[-2 pi, 2 pi]"),
    [](auto& p) -> auto& { return p.yaw_offset_rad; });
const ParamField<S> kOrientationVariance = field<S>(
    P("orientation_variance", "rad^2", "where the message's orientation variance is zero").positive(),
    [](auto& p) -> auto& { return p.orientation_variance_rad2; });
const ParamField<S> kMaxRange = field<S>(
    P("max_range", "m", "map elements this close to the sensor are association candidates (map_id 0)").positive(),
    [](auto& p) -> auto& { return p.max_range_m; });
const ParamField<S> kMaxCandidates = field<S>(
    P("max_candidates", "", "association candidates per detection (nearest first)").atLeast(1),
    [](auto& p) -> auto& { return p.max_candidates; });
const ParamField<S> kCameraInfoTopic = field<S>(
    P("camera_info_topic", "", "sensor_msgs/CameraInfo of the camera: measurements wait until it arrives")
        .requiredKey(),
    [](auto& p) -> auto& { return p.camera_info_topic; });
const ParamField<S> kMinDepth = field<S>(
    P("min_depth", "m", "points closer in front of the camera are not in view").positive(),
    [](auto& p) -> auto& { return p.min_depth_m; });
const ParamField<S> kRectified = field<S>(
    P("rectified", "", "false: the detections are in the raw image and are rectified with the CameraInfo's K, D, "
                       "R, P (plumb_bob, rational_polynomial) before fusion, covariances propagated"),
    [](auto& p) -> auto& { return p.rectified; });

Keys twistKeys() {
  return {kUseSpeed, kUseYawRate,
          field<S>(P("use_lateral_velocity", "", "fuse the lateral velocity (linear.y; 0 without side slip)"),
                   [](auto& p) -> auto& { return p.use_lateral_velocity; }),
          field<S>(P("speed_variance", "(m/s)^2", "where the message's speed variance is zero (unknown)").positive(),
                   [](auto& p) -> auto& { return p.speed_variance; }),
          kYawRateVariance,
          field<S>(P("lateral_velocity_variance", "(m/s)^2", "where the message's lateral variance is zero")
                       .positive(),
                   [](auto& p) -> auto& { return p.lateral_velocity_variance; })};
}

void checkTwist(const ParamReader& r, const LoadContext&, S& p) {
  if (!p.use_speed && !p.use_yaw_rate && !p.use_lateral_velocity) {
    r.fail("use_speed", std::string(p.type == InputType::kTwist ? "a twist" : "an odometry") +
                            " input must use at least one of speed, yaw rate, lateral velocity");
  }
}

Keys gpsKeys() {
  return {
      field<S>(P("use_altitude", "", "fuse the altitude; must be false in 2d").defaultIs3d(),
               [](auto& p) -> auto& { return p.use_altitude; }),
      field<S>(P("position_variance", "m^2", "when the fix's covariance_type is UNKNOWN").positive(),
               [](auto& p) -> auto& { return p.position_variance_m2; }),
      field<S>(P("estimate_bias", "", "estimate the receiver's slowly varying position error (east, north, and up "
                                      "with `use_altitude`) as first-order Gauss-Markov states: without it a 0.5 m "
                                      "error correlated over a minute makes the estimate overconfident"),
               [](auto& p) -> auto& { return p.estimate_bias; }),
      field<S>(P("bias_stddev", "m", "stationary stddev of that error").positive(),
               [](auto& p) -> auto& { return p.position_bias_estimation.prior_stddev; }),
      field<S>(P("bias_time_constant", "s", "its correlation time").positive(),
               [](auto& p) -> auto& { return p.position_bias_estimation.time_constant_s; }),
      field<S>(P("bias_bound", "m", "its clamp; >= bias_stddev").positive(),
               [](auto& p) -> auto& { return p.position_bias_estimation.bound; }),
      field<S>(P("velocity_topic", "", "the receiver's ENU velocity (TwistWithCovarianceStamped, linear.x east, .y "
                                       "north, .z up, frame = the antenna), fused by a local filter of its own named "
                                       "`<name>_velocity`; `\"\"` = off"),
               [](auto& p) -> auto& { return p.velocity_topic; }),
      field<S>(P("velocity_variance", "(m/s)^2", "where the velocity message's variance is zero").positive(),
               [](auto& p) -> auto& { return p.velocity_variance; }),
  };
}

void checkGps(const ParamReader& r, const LoadContext& ctx, S& p) {
  if (p.use_altitude && !ctx.model_3d) r.fail("use_altitude", "the 2d model has no altitude state");
  const core::CalibrationConfig& c = p.position_bias_estimation;
  if (c.bound < c.prior_stddev) r.fail("bias_bound", "must be >= bias_stddev");
}

Keys odometryKeys() {
  Keys k = twistKeys();
  k.push_back(field<S>(P("estimate_scale", "", "estimate the speed scale error s online as a filter state: speed "
                                               "and lateral velocity read (1 + s) times the true ones; "
                                               "`~local_filters` `speed_scale` = 1 + s"),
                       [](auto& p) -> auto& { return p.estimate_scale; }));
  k.push_back(field<S>(P("scale_stddev", "", "prior stddev of s").positive(),
                       [](auto& p) -> auto& { return p.scale_estimation.prior_stddev; }));
  k.push_back(field<S>(P("scale_bound", "", "clamp of \\|s - prior\\|; >= scale_stddev").in(1e-6, 0.45),
                       [](auto& p) -> auto& { return p.scale_estimation.bound; }));
  k.push_back(field<S>(P("scale_process_noise", "1/s", "random-walk density of s").nonNegative(),
                       [](auto& p) -> auto& { return p.scale_estimation.process_noise; }));
  k.push_back(field<S>(P("road_height_from_map", "", "3d: the wheels are on the road: fuse the map's road height "
                                                     "under the estimate (initialization's `road_radius`, "
                                                     "`road_polyline_types`) as base_link's height, by a local "
                                                     "filter of its own named `<name>_road_height`"),
                       [](auto& p) -> auto& { return p.road_height_from_map; }));
  k.push_back(field<S>(P("road_height_stddev", "m", "the map's height error (floor of the polylines' spread)")
                           .positive(),
                       [](auto& p) -> auto& { return p.road_height_stddev_m; }));
  k.push_back(field<S>(P("road_height_spacing", "m", "horizontal travel between two fused road heights (the map's "
                                                     "error is correlated along the road, not white)")
                           .positive(),
                       [](auto& p) -> auto& { return p.road_height_spacing_m; }));
  return k;
}

void checkOdometry(const ParamReader& r, const LoadContext& ctx, S& p) {
  checkTwist(r, ctx, p);
  if (p.scale_estimation.bound < p.scale_estimation.prior_stddev) r.fail("scale_bound", "must be >= scale_stddev");
  if (p.estimate_scale && !p.use_speed && !p.use_lateral_velocity) {
    r.fail("estimate_scale", "needs use_speed or use_lateral_velocity (the scale applies to velocities)");
  }
  if (p.road_height_from_map && !ctx.model_3d) r.fail("road_height_from_map", "the 2d model has no height");
}

Keys imuKeys() {
  return {
      kUseYawRate,
      field<S>(P("use_pitch_rate", "", "fuse the pitch rate; must be false in 2d").defaultIs3d(),
               [](auto& p) -> auto& { return p.use_pitch_rate; }),
      field<S>(P("use_longitudinal_accel", "",
                 "specific force along x (with gravity: observes the climb angle; 3d). It is g sin(alpha) + dv/dt "
                 "and no state holds dv/dt: on a vehicle that speeds up and brakes each acceleration reads as a "
                 "climb, so keep it false there"),
               [](auto& p) -> auto& { return p.use_longitudinal_accel; }),
      field<S>(P("use_orientation_yaw", "", "fuse the absolute yaw of the orientation (ENU, REP-103/145)"),
               [](auto& p) -> auto& { return p.use_orientation_yaw; }),
      field<S>(P("use_orientation_pitch", "", "fuse the absolute pitch of the orientation (3d only)"),
               [](auto& p) -> auto& { return p.use_orientation_pitch; }),
      kYawOffset,
      kOrientationVariance,
      field<S>(P("gravity", "m/s^2", "local gravity").in(9.7, 9.9), [](auto& p) -> auto& { return p.gravity_mps2; }),
      kYawRateVariance,
      field<S>(P("pitch_rate_variance", "(rad/s)^2", "where the message's pitch-rate variance is zero").positive(),
               [](auto& p) -> auto& { return p.pitch_rate_variance; }),
      field<S>(P("accel_variance", "(m/s^2)^2", "where the message's acceleration variance is zero").positive(),
               [](auto& p) -> auto& { return p.accel_variance; }),
      field<S>(P("unmodelled_accel_variance", "(m/s^2)^2", "the vehicle's own acceleration (no state holds it), "
                                                           "added to the specific force's variance").nonNegative(),
               [](auto& p) -> auto& { return p.unmodelled_accel_variance; }),
      field<S>(P("estimate_gyro_bias", "", "estimate the yaw-rate bias b online as a filter state: the yaw rate "
                                           "reads r + b; `~local_filters` `gyro_bias`"),
               [](auto& p) -> auto& { return p.estimate_gyro_bias; }),
      field<S>(P("gyro_bias_stddev", "rad/s", "prior stddev of b").positive(),
               [](auto& p) -> auto& { return p.gyro_bias_estimation.prior_stddev; }),
      field<S>(P("gyro_bias_bound", "rad/s", "clamp of \\|b - prior\\|; >= gyro_bias_stddev").positive(),
               [](auto& p) -> auto& { return p.gyro_bias_estimation.bound; }),
      field<S>(P("gyro_bias_process_noise", "(rad/s)^2/s", "random-walk density of b").nonNegative(),
               [](auto& p) -> auto& { return p.gyro_bias_estimation.process_noise; }),
  };
}

void checkImu(const ParamReader& r, const LoadContext& ctx, S& p) {
  if (!ctx.model_3d && p.use_orientation_pitch) r.fail("use_orientation_pitch", "the 2d model has no climb angle");
  if (!ctx.model_3d && p.use_pitch_rate) r.fail("use_pitch_rate", "the 2d model has no climb angle");
  if (!ctx.model_3d && p.use_longitudinal_accel) r.fail("use_longitudinal_accel", "the 2d model has no climb angle");
  if (!p.use_yaw_rate && !p.use_pitch_rate && !p.use_longitudinal_accel && !p.use_orientation_yaw &&
      !p.use_orientation_pitch) {
    r.fail("use_yaw_rate", "an IMU input must use at least one of yaw rate, pitch rate, longitudinal accel, "
                           "orientation yaw, orientation pitch");
  }
  const core::CalibrationConfig& c = p.gyro_bias_estimation;
  if (c.bound < c.prior_stddev) r.fail("gyro_bias_bound", "must be >= gyro_bias_stddev");
  if (p.estimate_gyro_bias && !p.use_yaw_rate) r.fail("estimate_gyro_bias", "needs use_yaw_rate");
}

Keys poseKeys() {
  return {
      field<S>(P("use_x", "", "fuse x (differential: forward speed)"), [](auto& p) -> auto& { return p.use_x; }),
      field<S>(P("use_y", "", "fuse y (differential: lateral speed)"), [](auto& p) -> auto& { return p.use_y; }),
      field<S>(P("use_z", "", "fuse z; must be false in 2d (differential: vertical body speed)").defaultIs3d(),
               [](auto& p) -> auto& { return p.use_z; }),
      field<S>(P("use_yaw", "", "fuse the yaw (differential: yaw rate)"), [](auto& p) -> auto& { return p.use_yaw; }),
      field<S>(P("use_pitch", "", "fuse the pitch; must be false in 2d (differential: pitch rate)").defaultIs3d(),
               [](auto& p) -> auto& { return p.use_pitch; }),
      field<S>(P("differential", "", "fuse the change between consecutive messages as a body twist"),
               [](auto& p) -> auto& { return p.differential; }),
      field<S>(P("position_variance", "m^2", "where the message's position variance is zero").positive(),
               [](auto& p) -> auto& { return p.position_variance_m2; }),
      kOrientationVariance,
  };
}

void checkPose(const ParamReader& r, const LoadContext& ctx, S& p) {
  if (!ctx.model_3d && p.use_z) r.fail("use_z", "the 2d model has no height");
  if (!ctx.model_3d && p.use_pitch) r.fail("use_pitch", "the 2d model has no climb angle");
  if (!p.use_x && !p.use_y && !p.use_z && !p.use_yaw && !p.use_pitch) {
    r.fail("use_x", "a pose input must use at least one of x, y, z, yaw, pitch");
  }
}

Keys cameraKeys(bool lines) {
  Keys k = {kCameraInfoTopic, kMinDepth, kRectified, kMaxRange, kMaxCandidates};
  if (!lines) return k;
  k.push_back(field<S>(P("polyline_types", "", "polyline types to match; [] = all"),
                       [](auto& p) -> auto& { return p.polyline_types; }));
  k.push_back(field<S>(P("max_yaw_stddev", "rad", "lines wait (counted as not ready) while the heading stddev is "
                                                  "larger: a few degrees match a detection to the wrong segment of a "
                                                  "curved polyline; 0 = never wait").nonNegative(),
                       [](auto& p) -> auto& { return p.max_yaw_stddev_rad; }));
  k.push_back(field<S>(P("map_horizontal_stddev", "m", "stddev of the map's marking positions, horizontal: "
                                                       "common to a frame's lines, added to their R").nonNegative(),
                       [](auto& p) -> auto& { return p.map_horizontal_stddev_m; }));
  k.push_back(field<S>(P("map_vertical_stddev", "m", "the same, vertical (the map's heights)").nonNegative(),
                       [](auto& p) -> auto& { return p.map_vertical_stddev_m; }));
  return k;
}

void noCheck(const ParamReader&, const LoadContext&, S&) {}

// Traits (input_registry.h, InputTraits). Rows in the z layouts of the converters: OdometryTwist (speed, yaw
// rate, lateral speed), Imu (yaw rate, pitch rate, accel; the rates first when an orientation is fused too),
// GpsPosition (east, north[, up]).
InputTraits notSensorFrame() {
  InputTraits t;
  t.sensor_frame = false;
  return t;
}

InputTraits mapRelative() {
  InputTraits t;
  t.map_relative = true;
  return t;
}

InputTraits twistTraits() {
  InputTraits t;
  t.yaw_rate_row = [](const S& p) { return p.use_yaw_rate ? (p.use_speed ? 1 : 0) : -1; };
  return t;
}

/// The speed scale s applies to both velocities: v_meas = (1 + s) v (calibration.h).
InputTraits odometryTraits() {
  InputTraits t = twistTraits();
  t.sensor_frame = false;  // the header is the odom frame; the sensor frame is child_frame_id
  t.calibrations = [](const S& p) {
    return p.estimate_scale ? std::vector<core::CalibrationConfig>{p.scale_estimation}
                            : std::vector<core::CalibrationConfig>{};
  };
  t.wrap_calibration = [](const S& p, int first, int, core::Measurement& m) {
    std::uint32_t rows = 0;
    if (p.use_speed) rows |= 1u;
    if (p.use_lateral_velocity) rows |= 1u << ((p.use_speed ? 1 : 0) + (p.use_yaw_rate ? 1 : 0));
    if (rows != 0 && static_cast<int>(rows >> m.z.size()) == 0) {
      core::wrapForCalibration(m, core::CalibrationKind::kSpeedScale, first, rows);
    }
  };
  t.seed = [](const ParamReader& seeds, S& p) {  // the factor 1 + s, as ~save_time_offsets writes it
    p.scale_estimation.prior = seeds.getInRange(p.name, 1.0 + p.scale_estimation.prior, 0.55, 1.45) - 1.0;
  };
  t.derived = [](const S& odom, const LocalizerParams& lp) -> std::optional<S> {
    if (!odom.road_height_from_map) return std::nullopt;
    // Its own local filter (a map, not a sensor: its NIS and faults are its own), clocked by the odometry's
    // messages; the polylines are those of the initialization's road surface.
    S h = inputDefaults(InputType::kMapRoadHeight);
    h.name = odom.name + "_road_height";
    h.filter.name = h.name;
    h.topic = odom.topic, h.queue_size = odom.queue_size, h.time_offset_s = odom.time_offset_s;
    h.road_height_stddev_m = odom.road_height_stddev_m, h.road_height_spacing_m = odom.road_height_spacing_m;
    h.max_range_m = lp.initialization.road_radius_m, h.polyline_types = lp.initialization.road_polyline_types;
    return h;
  };
  return t;
}

/// The yaw-rate bias b: r_meas = r + b, on the rates' measurement only (the orientation is one of its own).
InputTraits imuTraits() {
  InputTraits t;
  t.heading_source = true;
  t.yaw_rate_row = [](const S& p) { return p.use_yaw_rate ? 0 : -1; };
  t.calibrations = [](const S& p) {
    return p.estimate_gyro_bias ? std::vector<core::CalibrationConfig>{p.gyro_bias_estimation}
                                : std::vector<core::CalibrationConfig>{};
  };
  t.wrap_calibration = [](const S& p, int first, int, core::Measurement& m) {
    const bool rates = !m.candidates.empty() && std::string(m.candidates.front()->name()) == "imu";
    if (p.use_yaw_rate && rates && m.z.size() >= 1) {
      core::wrapForCalibration(m, core::CalibrationKind::kBias, first, 1u);
    }
  };
  t.seed = [](const ParamReader& seeds, S& p) {
    p.gyro_bias_estimation.prior = seeds.getInRange(p.name, p.gyro_bias_estimation.prior, -1.0, 1.0);
  };
  return t;
}

/// The receiver's position error: one Gauss-Markov bias state per fused axis (east, north[, up]).
InputTraits gpsTraits() {
  InputTraits t;
  t.gps_track = true;
  t.position_bias = true;
  t.calibrations = [](const S& p) {
    return std::vector<core::CalibrationConfig>(p.estimate_bias ? (p.use_altitude ? 3 : 2) : 0,
                                                p.position_bias_estimation);
  };
  t.wrap_calibration = [](const S&, int first, int count, core::Measurement& m) {
    for (int j = 0; j < count && j < m.z.size(); ++j) {
      core::wrapForCalibration(m, core::CalibrationKind::kBias, first + j, 1u << j);
    }
  };
  t.derived = [](const S& gps, const LocalizerParams& lp) -> std::optional<S> {
    if (gps.velocity_topic.empty()) return std::nullopt;
    // A local filter of its own (the velocity has its own rate, stamps and faults), with the fix's filter
    // options and fixed time offset (the same receiver); an online offset is estimated for the fixes only.
    S v = gps;
    v.type = InputType::kGpsVelocity;
    v.name = gps.name + "_velocity";
    v.filter.name = v.name;
    v.topic = gps.velocity_topic;
    v.velocity_topic.clear();
    v.estimate_time_offset = false;
    v.use_vertical_velocity = lp.is3d();
    return v;
  };
  return t;
}

InputTraits steeringTraits() {
  InputTraits t = notSensorFrame();
  t.steering = true;
  return t;
}


std::vector<InputTypeInfo> makeTypes() {
  // The line model is strongly non-linear (paper eq 16-18): iterate its linearization unless told otherwise.
  auto iterate_lines = [](S& p) { p.filter.max_iterations = 3; };
  auto pose_variance = [](S& p) { p.position_variance_m2 = 1.0; };
  auto heading_only = [](S& p) { p.use_orientation_yaw = true, p.use_orientation_pitch = false; };
  auto nothing = [](S&) {};
  auto needs_3d = [](const ParamReader& r, const LoadContext& ctx, S&) {
    if (!ctx.model_3d) r.fail("type", "road_height needs the 3d model (vertical clothoid states)");
  };
  return {
      {InputType::kGps, "gps", "sensor_msgs/NavSatFix",
       "antenna position (lever arm `base_link -> header.frame_id` from TF); with `velocity_topic` also the "
       "receiver's velocity",
       gpsKeys(), nothing, checkGps, inputChannel(&LocalizerCore::addGps), gpsTraits()},
      {InputType::kOdometry, "odometry", "nav_msgs/Odometry",
       "its twist (of `child_frame_id`, TF to base_link): forward speed, yaw rate, lateral speed; the pose is not used",
       odometryKeys(), nothing, checkOdometry, inputChannel(&LocalizerCore::addOdometry), odometryTraits()},
      {InputType::kTwist, "twist", "geometry_msgs/TwistWithCovarianceStamped",
       "the same as `odometry`, for the twist of `header.frame_id` (wheel encoders, a radar's or a visual "
       "odometry's velocity)",
       twistKeys(), nothing, checkTwist, inputChannel(&LocalizerCore::addConverted<Twist, &convertTwist>),
       twistTraits()},
      {InputType::kImu, "imu", "sensor_msgs/Imu",
       "yaw rate, pitch rate, longitudinal specific force; with `use_orientation_yaw` / `use_orientation_pitch` the "
       "absolute yaw / pitch",
       imuKeys(), nothing, checkImu, inputChannel(&LocalizerCore::addImu), imuTraits()},
      {InputType::kGnssHeading, "gnss_heading", "sensor_msgs/Imu",
       "a dual-antenna receiver's heading in the orientation field (the common driver output), yaw only",
       {kYawOffset, kOrientationVariance}, heading_only, noCheck,
       inputChannel(&LocalizerCore::addConverted<sensor_msgs::Imu, &convertGnssHeading>), {}},
      {InputType::kPose, "pose", "geometry_msgs/PoseWithCovarianceStamped",
       "the pose of base_link (another localizer, a scan matcher, motion capture), absolute or `differential`",
       poseKeys(), pose_variance, checkPose, inputChannel(&LocalizerCore::addPose), notSensorFrame()},
      {InputType::kSteering, "steering", "dkff_localization/SteeringAngle", "front wheel angle", {}, nothing,
       noCheck, inputChannel(&LocalizerCore::addSteering), steeringTraits()},
      {InputType::kRoadHeight, "road_height", "dkff_localization/RoadHeight",
       "road height change at a distance ahead (paper eq 10); needs the 3d model", {}, nothing, needs_3d,
       inputChannel(&LocalizerCore::addRoadHeight), notSensorFrame()},
      {InputType::kPoints3d, "points3d", "dkff_localization/PointDetectionArray",
       "map landmarks as 3D points (lidar, radar, stereo)", {kMaxRange, kMaxCandidates}, nothing, noCheck,
       inputChannel(&LocalizerCore::addPointDetections), mapRelative()},
      {InputType::kCameraPoints, "camera_points", "dkff_localization/ImagePointArray (+ sensor_msgs/CameraInfo)",
       "map landmarks as rectified pixels", cameraKeys(false), nothing, noCheck,
       inputChannel(&LocalizerCore::addCameraPoints), mapRelative()},
      {InputType::kCameraLines, "camera_lines", "dkff_localization/ImageLineArray (+ sensor_msgs/CameraInfo)",
       "map polylines as image lines in Hesse form", cameraKeys(true), iterate_lines, noCheck,
       inputChannel(&LocalizerCore::addCameraLines), mapRelative()},
      {InputType::kGpsVelocity, "gps_velocity", "geometry_msgs/TwistWithCovarianceStamped",
       "a gps input's `velocity_topic`", {}, nothing, noCheck,
       inputChannel(&LocalizerCore::addConverted<Twist, &convertGpsVelocity>), {}, false},
      {InputType::kMapRoadHeight, "map_road_height", "nav_msgs/Odometry",
       "an odometry input's `road_height_from_map`: the map's road height under the estimate at its stamps", {},
       nothing, noCheck, inputChannel(&LocalizerCore::addMapRoadHeight), notSensorFrame(), false},
  };
}

}  // namespace

const std::vector<InputTypeInfo>& inputTypes() {
  static const std::vector<InputTypeInfo> types = makeTypes();
  return types;
}

const InputTypeInfo& inputType(InputType type) {
  for (const auto& t : inputTypes()) {
    if (t.type == type) return t;
  }
  throw std::logic_error("input type without a registry entry");
}

std::vector<std::string> configurableInputTypeNames() {
  std::vector<std::string> names;
  for (const auto& t : inputTypes()) {
    if (t.configurable) names.push_back(t.name);
  }
  return names;
}

InputParams inputDefaults(InputType type) {
  InputParams p;
  p.type = type;
  inputType(type).preset(p);
  return p;
}

const char* inputTypeName(InputType type) { return inputType(type).name.c_str(); }

bool deliverMessage(LocalizerCore& core, std::size_t input, const void* msg, const std::type_info& type,
                    double now_s) {
  return inputType(core.params().inputs.at(input).type).channel->deliver(core, input, msg, type, now_s);
}

}  // namespace dkff_localization
