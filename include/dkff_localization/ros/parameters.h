// Parameters of the localizer, as structs with their defaults on the fields, loaded and validated in one place
// (loadLocalizerParams) through the schema tables (param_tables.h, input_registry.h), which hold each key's unit,
// range and meaning. A missing required key or a nonsensical value throws ParameterError naming the key.
// docs/NODE.md's tables are generated from the schema; test_param_schema.py checks config/default.yaml.
#pragma once

#include <xmlrpcpp/XmlRpcValue.h>

#include <string>
#include <vector>

#include "dkff_localization/core/dkff.h"
#include "dkff_localization/core/motion_params.h"
#include "dkff_localization/core/time_offset.h"
#include "dkff_localization/ros/geodetic.h"
#include "dkff_localization/ros/param_reader.h"
#include "dkff_localization/ros/robustness_params.h"

namespace dkff_localization {

/// kGpsVelocity and kMapRoadHeight are not configured by themselves: a gps input's velocity_topic and an
/// odometry input's road_height_from_map add them (parameters.cpp).
enum class InputType {
  kGps, kOdometry, kImu, kSteering, kRoadHeight, kPoints3d, kCameraPoints, kCameraLines,
  kPose, kTwist, kGnssHeading, kGpsVelocity, kMapRoadHeight
};

/// The `type` string of an input ("gps", "odometry", ...), as in LocalFilterStatus.type.
const char* inputTypeName(InputType type);

/// One entry of the `inputs` list: one subscription, one local filter.
struct InputParams {
  std::string name;
  InputType type = InputType::kGps;
  std::string topic;
  int queue_size = 10000;
  core::LocalFilterConfig filter;  ///< gate_probability, max_iterations, fault exclusion (name = `name`)

  // gps
  bool use_altitude = true;               ///< fuse the altitude (3d model only)
  double position_variance_m2 = 25.0;     ///< [m^2] used when the fix's covariance_type is UNKNOWN
  // odometry
  bool use_speed = true;
  bool use_yaw_rate = true;
  bool use_lateral_velocity = false;      ///< fuse twist.linear.y (0 for a vehicle without side slip)
  double speed_variance = 0.01;           ///< [(m/s)^2] when the twist covariance is all zero
  double yaw_rate_variance = 1e-3;        ///< [(rad/s)^2] when the covariance is all zero (odometry and IMU)
  double lateral_velocity_variance = 0.01;  ///< [(m/s)^2]
  // odometry: the wheels are on the road. With road_height_from_map, an input of type map_road_height named
  // "<name>_road_height" (the loader adds it) fuses the map's road height under the estimate as the height of
  // base_link, at the odometry's stamps, once per road_height_spacing of travel (the map's error is correlated
  // along the road: fused every message it would read as white noise and the height would look far too sure).
  bool road_height_from_map = false;
  double road_height_stddev_m = 0.1;      ///< [m] the map's height error (and floor of the polylines' spread)
  double road_height_spacing_m = 5.0;     ///< [m] horizontal travel between two fused road heights
  // imu (use_yaw_rate above also applies)
  bool use_pitch_rate = false;            ///< 3d model only
  bool use_longitudinal_accel = false;    ///< specific force along x: observes the climb angle (3d only)
  double gravity_mps2 = 9.80665;
  double pitch_rate_variance = 1e-3;      ///< [(rad/s)^2] when the covariance is all zero
  double accel_variance = 0.05;           ///< [(m/s^2)^2] sensor noise, when the covariance is all zero
  double unmodelled_accel_variance = 0.5;  ///< [(m/s^2)^2] the vehicle's own acceleration (no state holds it)
  // imu, gnss_heading: absolute orientation
  bool use_orientation_yaw = false;       ///< imu: fuse the orientation's yaw (gnss_heading: always)
  bool use_orientation_pitch = false;     ///< imu: fuse the orientation's pitch (3d only)
  double yaw_offset_rad = 0.0;            ///< [rad] added to the measured yaw (declination, antenna baseline)
  double orientation_variance_rad2 = 0.01;  ///< [rad^2] where the message's orientation variance is zero
  // pose (use_* select the pose components; differential: the change between messages as a body twist)
  bool use_x = true, use_y = true, use_z = true, use_yaw = true, use_pitch = true;
  bool differential = false;
  // gps: a receiver's ENU velocity on its own topic, fused by an input of type gps_velocity named
  // "<name>_velocity" that the loader adds
  std::string velocity_topic;
  double velocity_variance = 0.01;        ///< [(m/s)^2] where the velocity message's variance is zero
  bool use_vertical_velocity = false;     ///< gps_velocity: fuse linear.z (set in the 3d model)
  // steering, road_height: variance from the message
  // points3d, camera_points, camera_lines
  std::string camera_info_topic;          ///< camera inputs: required
  double max_range_m = 60.0;              ///< [m] map elements this close to the sensor are candidates
  std::vector<std::string> polyline_types;  ///< camera_lines: polyline types to match; empty = all
  /// camera_lines: [rad] lines wait while the estimate's heading stddev is larger: a few degrees shift the
  /// predicted lines by ~100 px, the detection is matched to the wrong segment of a curved polyline, and the
  /// update converges to a wrong pose with a tight covariance. 0 = no wait (for a start at a known pose).
  double max_yaw_stddev_rad = 0.0;
  /// camera_lines: [m] stddev of the map's marking positions (horizontal, vertical), an error common to all
  /// lines of a frame: added to each line's R, times the number of lines in the message (docs/MODEL.md)
  double map_horizontal_stddev_m = 0.0;
  double map_vertical_stddev_m = 0.0;
  double min_depth_m = 0.5;               ///< [m] camera: points closer in front of the camera are not used
  /// camera: the detections are in the rectified image; false: in the raw image, rectified with the
  /// CameraInfo's K, D, R, P before fusion (camera_rectification.h)
  bool rectified = true;
  int max_candidates = 30;                ///< association candidates per detection (nearest first)
  // every input (docs/NODE.md)
  double time_offset_s = 0.0;             ///< [s] fixed offset: measurement time = stamp + time_offset
  bool estimate_time_offset = false;      ///< estimate a further offset d online (time_offset_estimation)
  core::TimeOffsetConfig time_offset_estimation;  ///< prior, bound, process noise of d
  // online calibration states (calibration.h, calibration_params.cpp)
  bool estimate_scale = false;            ///< odometry: estimate the speed scale error s, v_meas = (1 + s) v
  core::CalibrationConfig scale_estimation{core::CalibrationKind::kSpeedScale, 0.0, 0.02, 0.1, 1e-8};
  bool estimate_gyro_bias = false;        ///< imu: estimate the yaw-rate bias b [rad/s], r_meas = r + b
  core::CalibrationConfig gyro_bias_estimation{core::CalibrationKind::kBias, 0.0, 0.01, 0.1, 1e-9};
  /// gps: estimate the slowly varying position error (east, north and, with use_altitude, up [m]) as
  /// Gauss-Markov states: stationary stddev, clamp, correlation time [s].
  bool estimate_bias = false;
  core::CalibrationConfig position_bias_estimation{core::CalibrationKind::kBias, 0.0, 0.5, 5.0, 0.0, 60.0};
};

/// How the filter starts (issue 3: first GPS fix with heading from motion, or a configured pose).
struct InitializationParams {
  std::string mode = "gps";               ///< "gps", or "pose" (initial_pose at the first measurement)
  /// "pose" mode: x y z [m] yaw [rad] of base_link in the map frame.
  std::vector<double> pose = {0.0, 0.0, 0.0, 0.0};
  /// "pose" mode: name of an IMU input whose first orientation gives yaw (and the climb angle), e.g. an
  /// IMU with a magnetometer; empty = use pose[3].
  std::string heading_from_imu;
  /// [m] "gps" mode: GPS track length used to derive the heading (a line fit through its fixes: with 0.5 m
  /// fixes at 10 Hz and 10 m/s, 15 m give about 0.03 rad)
  double heading_distance_m = 15.0;
  double max_heading_time_s = 30.0;       ///< [s] "gps" mode: restart the track when it takes longer
  /// Standard deviations of the initial state (sqrt of the diagonal of the initial covariance).
  double position_stddev_m = 1.0;         ///< [m] used when the source gives none (pose mode, set_pose)
  double yaw_stddev_rad = 0.1;            ///< [rad] pose mode / set_pose without covariance
  /// [m/s] horizontal velocity: large, the start speed is unknown (a smaller one gates the first odometry
  /// of a moving vehicle).
  double velocity_stddev_mps = 10.0;
  double vertical_velocity_stddev_mps = 0.5;  ///< [m/s] 3d: vertical velocity (v sin(alpha))
  double yaw_rate_stddev_radps = 0.2;     ///< [rad/s]
  double alpha_stddev_rad = 0.05;         ///< [rad] climb angle
  double alpha_rate_stddev_radps = 0.02;  ///< [rad/s]
  double phi_stddev_rad = 0.1;            ///< [rad] steering angle
  double c0_stddev_per_m = 1e-3;          ///< [1/m]
  double c1_stddev_per_m2 = 1e-4;         ///< [1/m^2]
  /// "gps" mode, 3d: height and climb angle from the map's ground-level polylines around the start (the
  /// vehicle stands on the road; GPS altitude is ~1 m noisy) when a map is there (road_surface.h).
  bool road_from_map = true;
  double road_radius_m = 8.0;             ///< [m] horizontal search radius of those polylines
  std::vector<std::string> road_polyline_types = {"line_thin", "line_thick", "stop_line", "curbstone",
                                                  "road_border", "virtual"};
};

/// Where the HD map comes from.
struct MapParams {
  std::string source = "topic";           ///< "topic" (latched `map`), "service" (`get_map_region`), "none"
  double region_radius_m = 300.0;         ///< [m] service: radius of each requested region
  double refresh_distance_m = 100.0;      ///< [m] service: request a new region after moving this far
  double request_period_s = 1.0;          ///< [s] service: how often the need for a new region is checked
};

struct LocalizerParams {
  std::string model = "3d";               ///< "2d" (Filter2D, 7 states) or "3d" (Filter3D, 13 states)
  std::string vehicle_profile = "auto";   ///< "car", "skid", or "auto" (car when a steering input exists)
  double frequency_hz = 30.0;             ///< [Hz] output rate of odometry/filtered and TF
  double local_filters_frequency_hz = 2.0;  ///< [Hz] rate of ~local_filters (at most frequency_hz)
  /// "always": fuse only as far as every delivering input has reached (input_watermark.h), "never": up to the
  /// clock, "auto": always with use_sim_time (the node; dkff_replay reads in order and treats it as never).
  std::string wait_for_inputs = "auto";
  std::string map_frame = "map";
  std::string odom_frame = "odom";        ///< empty: always publish map -> base_link
  std::string base_frame = "base_link";
  bool publish_tf = true;
  double transform_timeout_s = 0.2;       ///< [s] a message whose sensor TF is missing waits this long
  double time_jump_threshold_s = 1.0;     ///< [s] the clock going back more than this resets (bag loop)
  double diagnostics_window_s = 5.0;      ///< [s] rate estimates of /diagnostics
  double unmodelled_variance = 1e-2;      ///< odometry covariance of pose components the model lacks (roll)
  /// Every input in one local filter: the Dkff is then exactly a centralized EKF (the first input's
  /// filter options apply to all). For comparisons; the default is one local filter per input (the DKFF).
  bool centralized = false;
  /// ~save_time_offsets and shutdown write the time offsets here as `time_offset_seeds` ("" = not on
  /// shutdown; the service then only returns them). docs/NODE.md.
  std::string time_offsets_file;
  /// Standalone node only (master_watchdog.h): exit with code 2 when the ROS master is lost for
  /// master_watchdog_timeout_s or comes back as a new master (roscpp never re-registers by itself).
  bool master_watchdog = true;
  double master_watchdog_timeout_s = 3.0;  ///< [s] in (0, 60]
  core::DkffConfig dkff;                  ///< out_of_order_window_s
  core::MotionParams motion;              ///< profile (from vehicle_profile), wheelbase, process noise
  InitializationParams initialization;
  MapParams map;
  GeodeticOrigin gps_origin;              ///< used when the map gives none; projection empty = not set
  RobustnessParams robustness;            ///< input bounds, association wait, re-initialization
  std::vector<InputParams> inputs;

  bool carProfile() const;                ///< bicycle constraint on (vehicle_profile car, or auto + steering)
  bool is3d() const { return model == "3d"; }
};

/// Loads and validates the whole parameter tree (the node's private namespace as a struct). Throws
/// ParameterError naming the offending key. Misspelled (unread) keys are returned in `unused_keys`.
LocalizerParams loadLocalizerParams(const XmlRpc::XmlRpcValue& tree, std::vector<std::string>* unused_keys);

/// One `inputs` entry (used by loadLocalizerParams; exposed for tests).
InputParams loadInputParams(const ParamReader& r, bool model_3d);

/// The `motion` struct: wheelbase and process-noise spectral densities (src/ros/motion_parameters.cpp).
core::MotionParams loadMotionParams(const ParamReader& r);

/// The top-level `calibration_seeds` struct {input name: value}, written by ~save_time_offsets beside the
/// time offsets: an odometry input's speed scale factor (1 + s), an imu input's gyro bias [rad/s]; each seed
/// replaces its input's calibration prior.
void applyCalibrationSeeds(const ParamReader& seeds, std::vector<InputParams>& inputs);

/// The top-level `time_offset_seeds` struct {input name: offset [s]} (a file written by ~save_time_offsets,
/// time_offset_seeds.h): each seed replaces its input's time_offset. Seeds of names that are no input stay
/// unread (reported as unknown parameters); a bad value throws ParameterError.
void applyTimeOffsetSeeds(const ParamReader& seeds, std::vector<InputParams>& inputs);

}  // namespace dkff_localization
