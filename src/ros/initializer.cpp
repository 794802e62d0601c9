#include "dkff_localization/ros/initializer.h"

#include <algorithm>
#include <cmath>

#include "dkff_localization/ros/message_checks.h"

namespace dkff_localization {

Initializer::Initializer(const InitializationParams& params, const core::StateIndex& idx)
    : params_(params), idx_(idx) {}

void Initializer::reset() {
  fixes_.clear();
  imu_attitude_.reset();
}

void Initializer::setImuAttitude(double yaw_rad, double alpha_rad) { imu_attitude_ = {yaw_rad, alpha_rad}; }

core::Matrix Initializer::defaultCovariance() const {
  core::Vector d = core::Vector::Zero(idx_.size);
  auto set = [&d](int i, double stddev) {
    if (i >= 0) d(i) = stddev * stddev;
  };
  set(idx_.x, params_.position_stddev_m);
  set(idx_.y, params_.position_stddev_m);
  set(idx_.z, params_.position_stddev_m);
  set(idx_.vx, params_.velocity_stddev_mps);
  set(idx_.vy, params_.velocity_stddev_mps);
  set(idx_.vz, params_.vertical_velocity_stddev_mps);
  set(idx_.yaw, params_.yaw_stddev_rad);
  set(idx_.yaw_rate, params_.yaw_rate_stddev_radps);
  set(idx_.alpha, params_.alpha_stddev_rad);
  set(idx_.alpha_rate, params_.alpha_rate_stddev_radps);
  set(idx_.phi, params_.phi_stddev_rad);
  set(idx_.c0, params_.c0_stddev_per_m);
  set(idx_.c1, params_.c1_stddev_per_m2);
  return d.asDiagonal();
}

InitialState Initializer::makeState(double stamp_s, const core::Vector3& position_m, double yaw_rad,
                                    double alpha_rad, double speed_mps) const {
  InitialState s;
  s.stamp_s = stamp_s;
  s.x = core::Vector::Zero(idx_.size);
  s.x(idx_.x) = position_m.x();
  s.x(idx_.y) = position_m.y();
  if (idx_.z >= 0) s.x(idx_.z) = position_m.z();
  s.x(idx_.yaw) = core::wrapAngle(yaw_rad);
  if (idx_.alpha >= 0) s.x(idx_.alpha) = alpha_rad;
  // Velocity along the heading (and the climb angle): horizontal v cos(alpha), vertical v sin(alpha).
  const double c = idx_.alpha >= 0 ? std::cos(alpha_rad) : 1.0;
  s.x(idx_.vx) = speed_mps * c * std::cos(yaw_rad);
  s.x(idx_.vy) = speed_mps * c * std::sin(yaw_rad);
  if (idx_.vz >= 0) s.x(idx_.vz) = speed_mps * std::sin(alpha_rad);
  s.P = defaultCovariance();
  return s;
}

std::optional<InitialState> Initializer::addGpsFix(double stamp_s, const GpsFixInMap& fix) {
  if (imu_attitude_) {
    const double yaw = imu_attitude_->first, alpha = imu_attitude_->second;
    const core::Matrix3 R = (Eigen::AngleAxisd(yaw, core::Vector3::UnitZ()) *
                             Eigen::AngleAxisd(-alpha, core::Vector3::UnitY())).toRotationMatrix();
    InitialState s = makeState(stamp_s, fix.antenna_map_m - R * fix.lever_arm_m, yaw, alpha, 0.0);
    const int n = idx_.z >= 0 ? 3 : 2;
    const int cols[3] = {idx_.x, idx_.y, idx_.z};
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) s.P(cols[i], cols[j]) = fix.covariance_m2(i, j);
    }
    return s;
  }
  // Restart the track when a fix jumps back in time or the track takes too long (vehicle standing).
  if (!fixes_.empty() && stamp_s < fixes_.back().stamp_s) fixes_.clear();
  fixes_.push_back({stamp_s, fix});
  while (fixes_.size() > 1 && stamp_s - fixes_.front().stamp_s > params_.max_heading_time_s) fixes_.pop_front();

  const Fix& first = fixes_.front();
  const core::Vector3 d = fix.antenna_map_m - first.fix.antenna_map_m;
  const double distance = d.head<2>().norm();
  const double dt = stamp_s - first.stamp_s;
  if (distance < params_.heading_distance_m || dt <= 0.0) return std::nullopt;

  const double yaw = std::atan2(d.y(), d.x());
  // 3d: climb angle from the same track; the altitude of GPS is noisy, so it gets the configured stddev.
  const double alpha = idx_.alpha >= 0 ? std::atan2(d.z(), distance) : 0.0;
  const double speed = d.norm() / dt;
  const core::Matrix3 R = (Eigen::AngleAxisd(yaw, core::Vector3::UnitZ()) *
                           Eigen::AngleAxisd(-alpha, core::Vector3::UnitY())).toRotationMatrix();
  InitialState s = makeState(stamp_s, fix.antenna_map_m - R * fix.lever_arm_m, yaw, alpha, speed);

  const int n = idx_.z >= 0 ? 3 : 2;
  const int cols[3] = {idx_.x, idx_.y, idx_.z};
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) s.P(cols[i], cols[j]) = fix.covariance_m2(i, j);
  }
  // Heading error: cross-track errors of both ends over the track length (small-angle).
  const core::Vector2 across(-std::sin(yaw), std::cos(yaw));
  const double var_across = across.dot(first.fix.covariance_m2.topLeftCorner<2, 2>() * across) +
                            across.dot(fix.covariance_m2.topLeftCorner<2, 2>() * across);
  s.P(idx_.yaw, idx_.yaw) = std::max(var_across / (distance * distance), 1e-6);
  fixes_.clear();
  return s;
}

std::optional<InitialState> Initializer::atConfiguredPose(double stamp_s) const {
  if (needsImuAttitude()) return std::nullopt;
  const auto& p = params_.pose;
  const double yaw = imu_attitude_ ? imu_attitude_->first : p[3];
  const double alpha = imu_attitude_ && idx_.alpha >= 0 ? imu_attitude_->second : 0.0;
  return makeState(stamp_s, core::Vector3(p[0], p[1], p[2]), yaw, alpha, 0.0);
}

std::optional<InitialState> Initializer::fromPose(double stamp_s, const geometry_msgs::PoseWithCovariance& pose,
                                                  std::string* problem) const {
  const auto& o = pose.pose.orientation;
  const Eigen::Quaterniond q(o.w, o.x, o.y, o.z);
  const core::Vector3 p(pose.pose.position.x, pose.pose.position.y, pose.pose.position.z);
  if (!p.allFinite() || !q.coeffs().allFinite() || std::abs(q.norm() - 1.0) > 0.1) {
    if (problem) *problem = "position not finite or orientation not a unit quaternion";
    return std::nullopt;
  }
  const core::Matrix3 R = q.normalized().toRotationMatrix();
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  const double alpha = std::asin(std::clamp(R(2, 0), -1.0, 1.0));
  InitialState s = makeState(stamp_s, p, yaw, idx_.alpha >= 0 ? alpha : 0.0, 0.0);

  // Pose covariance order: x y z roll pitch yaw. ROS pitch = -alpha (sign flip of its correlations).
  const bool all_zero = std::all_of(pose.covariance.begin(), pose.covariance.end(), [](double v) { return v == 0.0; });
  if (all_zero) return s;
  std::vector<int> rows = {0, 1, 5}, cols = {idx_.x, idx_.y, idx_.yaw};
  std::vector<double> sign = {1, 1, 1};
  if (idx_.z >= 0) rows.push_back(2), cols.push_back(idx_.z), sign.push_back(1);
  if (idx_.alpha >= 0) rows.push_back(4), cols.push_back(idx_.alpha), sign.push_back(-1);
  core::Matrix block;
  std::vector<double> defaults(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) defaults[i] = s.P(cols[i], cols[i]);
  if (extractCovariance(pose.covariance.data(), 6, rows, defaults, block, problem) != CovarianceStatus::kValid) {
    if (problem && problem->empty()) *problem = "covariance unusable";
    return std::nullopt;
  }
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (std::size_t j = 0; j < rows.size(); ++j) s.P(cols[i], cols[j]) = sign[i] * sign[j] * block(i, j);
  }
  return s;
}

}  // namespace dkff_localization
