// When and where the filter starts (issue 3): from the first GPS fixes with the heading from the direction of
// motion, or at a configured pose (GPS-free vehicles), optionally with the heading of an IMU orientation; and
// from a pose message (~set_pose, initialpose) with its covariance.
#pragma once

#include <geometry_msgs/PoseWithCovariance.h>

#include <deque>
#include <optional>
#include <string>

#include "dkff_localization/core/types.h"
#include "dkff_localization/ros/inputs.h"
#include "dkff_localization/ros/parameters.h"

namespace dkff_localization {

struct InitialState {
  double stamp_s = 0.0;
  core::Vector x;
  core::Matrix P;
};

class Initializer {
 public:
  Initializer(const InitializationParams& params, const core::StateIndex& idx);

  /// Forgets the collected fixes and IMU attitude.
  void reset();

  /// "gps" mode: the first fixes define the start. Returns the initial state once the antenna has moved
  /// heading_distance [m], or at once when an IMU attitude is known. The velocity is a least-squares line fit
  /// through the track's fixes; its direction is the heading at the track's middle, which the yaw rates of
  /// addYawRate() carry to its end (a curve would otherwise bias the start heading).
  std::optional<InitialState> addGpsFix(double stamp_s, const GpsFixInMap& fix);

  /// Also accept a track shorter than heading_distance once its line fit gives the heading to this stddev
  /// [rad] (0 = never): the re-initialization after a lost heading, where every metre driven is waited for.
  void acceptShorterTrack(double heading_stddev_rad) { shorter_track_heading_stddev_rad_ = heading_stddev_rad; }

  /// A yaw rate [rad/s] measured at stamp_s before initialization (odometry, IMU).
  void addYawRate(double stamp_s, double yaw_rate_radps);

  /// Attitude of an IMU orientation (for heading_from_imu). Kept until reset().
  void setImuAttitude(double yaw_rad, double alpha_rad);
  bool needsImuAttitude() const { return !params_.heading_from_imu.empty() && !imu_attitude_; }

  /// "pose" mode: the start at the first measurement stamp; nullopt while still waiting for an IMU attitude.
  std::optional<InitialState> atConfiguredPose(double stamp_s) const;

  /// A pose message in the map frame: position, yaw and (3d) climb angle with the message covariance of
  /// x, y, z, pitch, yaw (all zero -> the configured standard deviations). Velocities start at zero.
  std::optional<InitialState> fromPose(double stamp_s, const geometry_msgs::PoseWithCovariance& pose,
                                       std::string* problem) const;

  const core::StateIndex& stateIndex() const { return idx_; }

  /// The configured initial covariance (diagonal).
  core::Matrix defaultCovariance() const;

 private:
  struct Fix {
    double stamp_s;
    GpsFixInMap fix;
  };
  InitialState makeState(double stamp_s, const core::Vector3& position_m, double yaw_rad, double alpha_rad,
                         double speed_mps) const;

  InitializationParams params_;
  core::StateIndex idx_;
  std::deque<Fix> fixes_;
  std::deque<std::pair<double, double>> yaw_rates_;  ///< (stamp [s], yaw rate [rad/s])
  std::optional<std::pair<double, double>> imu_attitude_;  ///< yaw, alpha [rad]
  double shorter_track_heading_stddev_rad_ = 0.0;
};

}  // namespace dkff_localization
