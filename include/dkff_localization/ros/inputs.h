// Message -> core::Measurement converters, one source file per input type (src/ros/*_input.cpp). Each
// validates its message (NaN/Inf, covariance, NO_FIX, frame ids, intrinsics) and builds measurements whose
// candidate models are either the one map element named by map_id or, for map_id 0, the map elements in
// sensor range, left to the core's gated nearest-neighbour association. No ROS I/O happens here.
#pragma once

#include <dkff_localization/ImageLineArray.h>
#include <dkff_localization/ImagePointArray.h>
#include <dkff_localization/PointDetectionArray.h>
#include <dkff_localization/RoadHeight.h>
#include <dkff_localization/SteeringAngle.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <image_geometry/pinhole_camera_model.h>
#include <tf2/buffer_core.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dkff_localization/core/measurement_model.h"
#include "dkff_localization/core/measurements/camera_projection.h"
#include "dkff_localization/ros/geodetic.h"
#include "dkff_localization/ros/map_cache.h"
#include "dkff_localization/ros/parameters.h"

namespace dkff_localization {

class StaticTransformCache;  // transform_cache.h

/// Everything a converter needs besides the message.
struct InputContext {
  const InputParams* params = nullptr;
  const tf2::BufferCore* tf = nullptr;
  /// The owner's cache of static extrinsics (transform_cache.h); nullptr: every lookup goes to `tf`.
  StaticTransformCache* transforms = nullptr;
  std::string base_frame = "base_link";
  std::string map_frame = "map";
  core::StateIndex idx;
  /// The current fused estimate (candidate search, polyline segment choice); nullptr before initialization.
  const core::Vector* state = nullptr;
  /// Its covariance (camera lines wait for a precise enough heading); nullptr before initialization.
  const core::Matrix* covariance = nullptr;
  MapSnapshotConstPtr map;
  const GeodeticConverter* geodetic = nullptr;
  /// Camera inputs: rectified intrinsics from the CameraInfo topic; empty until it arrives.
  std::optional<core::PinholeIntrinsics> intrinsics;
  /// Camera inputs with `rectified: false`: the model that rectifies their detections; null until CameraInfo.
  std::shared_ptr<const image_geometry::PinholeCameraModel> raw_camera;
};

struct Conversion {
  enum class Status {
    kOk,                ///< measurements built (possibly none, e.g. an empty detection array)
    kInvalid,           ///< the message is unusable: counted as invalid, warned
    kWaitForTransform,  ///< a sensor transform is not available yet: retry later
    kNotReady,          ///< the localizer lacks something (map, camera_info, estimate, GPS origin)
  };
  Status status = Status::kOk;
  std::vector<core::Measurement> measurements;
  std::string problem;     ///< why (kInvalid, kWaitForTransform, kNotReady) or what was skipped (kOk)
  int rejected_items = 0;  ///< invalid detections dropped from an otherwise usable array
  int no_candidate_items = 0;  ///< valid detections (map_id 0) with no map element in range to match: not fused
  double stamp_s = 0.0;

  static Conversion invalid(const std::string& why);
  static Conversion waitForTransform(const std::string& why);
  static Conversion notReady(const std::string& why);
};

/// target_T_source at `stamp` (message_checks.h's lookupTransform), through ctx.transforms when it is set.
bool lookupTransform(const InputContext& ctx, const std::string& target, const std::string& source,
                     const ros::Time& stamp, core::Isometry3& target_T_source, std::string* error);

/// A GPS fix expressed in the map frame (also used by the initializer).
struct GpsFixInMap {
  core::Vector3 antenna_map_m = core::Vector3::Zero();
  core::Matrix3 covariance_m2 = core::Matrix3::Identity();  ///< in the map frame
  core::Vector3 lever_arm_m = core::Vector3::Zero();        ///< antenna in base_link (TF base -> fix frame)
};

/// Validates the fix and converts it; status kOk or the reason it is unusable.
Conversion gpsFixToMap(const sensor_msgs::NavSatFix& msg, const InputContext& ctx, GpsFixInMap& out);

Conversion convertGps(const sensor_msgs::NavSatFix& msg, const InputContext& ctx);
Conversion convertOdometry(const nav_msgs::Odometry& msg, const InputContext& ctx);
Conversion convertImu(const sensor_msgs::Imu& msg, const InputContext& ctx);
/// The whole imu input: the rates of convertImu and, with use_orientation_yaw/pitch, the orientation
/// (imu_orientation_input.cpp).
Conversion convertImuInput(const sensor_msgs::Imu& msg, const InputContext& ctx);
/// gnss_heading: a dual-antenna receiver's heading as an Imu orientation; yaw only.
Conversion convertGnssHeading(const sensor_msgs::Imu& msg, const InputContext& ctx);
/// The twist of header.frame_id (its TF to base_link gives the lever arm), as odometry's.
Conversion convertTwist(const geometry_msgs::TwistWithCovarianceStamped& msg, const InputContext& ctx);
/// A twist of `frame` (empty = base_link) expressed in it -> OdometryTwist (odometry and twist inputs).
Conversion convertBodyTwist(const ros::Time& stamp, const std::string& frame,
                            const geometry_msgs::TwistWithCovariance& twist, const InputContext& ctx);
/// gps_velocity: a receiver's ENU velocity (linear.x east, .y north, .z up [m/s]) of the antenna
/// header.frame_id -> GnssVelocity in the map frame.
Conversion convertGpsVelocity(const geometry_msgs::TwistWithCovarianceStamped& msg, const InputContext& ctx);

/// What a map_road_height input keeps between messages: where it last fused a road height.
struct MapRoadHeightTrack {
  std::optional<Eigen::Vector2d> last_xy_m;
};
/// map_road_height: at an odometry message's stamp, the map's road surface under the estimate (road_surface.h)
/// as base_link's height (AbsolutePose z), once per road_height_spacing of travel (then an empty kOk).
/// kNotReady without an estimate, a map or a ground-level polyline within the radius.
Conversion convertMapRoadHeight(const nav_msgs::Odometry& msg, const InputContext& ctx, MapRoadHeightTrack* track);

/// What a differential pose input keeps between messages: the previous pose in the map frame.
struct PoseDifferencer {
  struct Pose {
    double stamp_s = 0.0;
    core::Isometry3 map_T_base = core::Isometry3::Identity();
    Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();  ///< x y z, rotation
  };
  std::optional<Pose> previous;
};
/// pose: base_link's pose in header.frame_id (robot_localization's convention), brought into the map frame
/// by TF -> AbsolutePose; with `differential` the change since the previous message, through `previous`
/// (pose_input.cpp).
Conversion convertPose(const geometry_msgs::PoseWithCovarianceStamped& msg, const InputContext& ctx,
                       PoseDifferencer* previous);
Conversion convertSteering(const SteeringAngle& msg, const InputContext& ctx);
Conversion convertRoadHeight(const RoadHeight& msg, const InputContext& ctx);
Conversion convertPointDetections(const PointDetectionArray& msg, const InputContext& ctx);
Conversion convertCameraPoints(const ImagePointArray& msg, const InputContext& ctx);
Conversion convertCameraLines(const ImageLineArray& msg, const InputContext& ctx);

/// Attitude of base_link from an IMU orientation (for initialization): yaw and climb angle alpha [rad].
/// False when the orientation is absent (covariance[0] == -1), not a unit quaternion, or TF is missing.
bool imuAttitude(const sensor_msgs::Imu& msg, const InputContext& ctx, double& yaw_rad, double& alpha_rad,
                 std::string* problem);

/// Rectified pinhole intrinsics of a CameraInfo (image_geometry); nullopt with `problem` when unusable
/// (zero or non-finite focal length, non-finite principal point).
std::optional<core::PinholeIntrinsics> intrinsicsFromCameraInfo(const sensor_msgs::CameraInfo& msg,
                                                                std::string* problem);

}  // namespace dkff_localization
