#include "dkff_localization/ros/initializer.h"

#include <algorithm>
#include <cmath>

#include "dkff_localization/ros/message_checks.h"

namespace dkff_localization {

Initializer::Initializer(const InitializationParams& params, const core::StateIndex& idx)
    : params_(params), idx_(idx) {}

void Initializer::reset() {
  fixes_.clear();
  yaw_rates_.clear();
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
  const double distance = (fix.antenna_map_m - fixes_.front().fix.antenna_map_m).head<2>().norm();
  const bool short_track = distance < params_.heading_distance_m;
  if (fixes_.size() < 3 || (short_track && !(shorter_track_heading_stddev_rad_ > 0.0))) return std::nullopt;

  // Least-squares line p(t) = p_mean + v (t - t_mean) through the fixes.
  double t_mean = 0.0;
  core::Vector3 p_mean = core::Vector3::Zero();
  core::Matrix3 cov_mean = core::Matrix3::Zero();
  for (const auto& f : fixes_) {
    t_mean += f.stamp_s;
    p_mean += f.fix.antenna_map_m;
    cov_mean += f.fix.covariance_m2;
  }
  const double n = static_cast<double>(fixes_.size());
  t_mean /= n;
  p_mean /= n;
  cov_mean /= n;
  double stt = 0.0;
  core::Vector3 spt = core::Vector3::Zero();
  for (const auto& f : fixes_) {
    stt += (f.stamp_s - t_mean) * (f.stamp_s - t_mean);
    spt += (f.stamp_s - t_mean) * (f.fix.antenna_map_m - p_mean);
  }
  if (!(stt > 0.0)) return std::nullopt;
  const core::Vector3 v = spt / stt;
  const double speed_h = v.head<2>().norm();
  const Eigen::Matrix2d cov_v = cov_mean.topLeftCorner<2, 2>() / stt;  // of the fitted horizontal velocity

  // Heading at the middle of the track, carried to its end by the mean measured yaw rate.
  double rate_sum = 0.0;
  int rate_count = 0;
  for (const auto& w : yaw_rates_) {
    if (w.first >= t_mean && w.first <= stamp_s) rate_sum += w.second, ++rate_count;
  }
  const double half_track_s = stamp_s - t_mean;
  const double turn_rad = rate_count > 0 ? rate_sum / rate_count * half_track_s : 0.0;
  const double yaw_mid = std::atan2(v.y(), v.x());
  const double yaw = core::wrapAngle(yaw_mid + turn_rad);
  // Climb angle: the fitted vertical velocity over the speed carries the GPS altitude noise (1 m over a 15 m
  // track at 5 m/s: ~0.1 rad), so it is fused with the prior alpha = 0 +- alpha_stddev (roads are mostly
  // level) by the two variances; the map's road grade replaces both when there is a map (LocalizerCore).
  double alpha = 0.0, var_alpha = params_.alpha_stddev_rad * params_.alpha_stddev_rad;
  if (idx_.alpha >= 0 && speed_h > 0.1) {
    const double var_fit = cov_mean(2, 2) / stt / (speed_h * speed_h);
    const double alpha_fit = std::atan2(v.z(), speed_h);
    alpha = var_alpha / (var_alpha + var_fit) * alpha_fit;
    var_alpha = var_alpha * var_fit / (var_alpha + var_fit);
  }
  const core::Matrix3 R = (Eigen::AngleAxisd(yaw, core::Vector3::UnitZ()) *
                           Eigen::AngleAxisd(-alpha, core::Vector3::UnitY())).toRotationMatrix();
  InitialState s =
      makeState(stamp_s, fix.antenna_map_m - R * fix.lever_arm_m, yaw, alpha, speed_h / std::cos(alpha));
  if (idx_.alpha >= 0) s.P(idx_.alpha, idx_.alpha) = std::max(var_alpha, 1e-8);

  const int np = idx_.z >= 0 ? 3 : 2;
  const int cols[3] = {idx_.x, idx_.y, idx_.z};
  for (int i = 0; i < np; ++i) {
    for (int j = 0; j < np; ++j) s.P(cols[i], cols[j]) = fix.covariance_m2(i, j);
  }
  // Heading: the fit's cross-track velocity error over the speed, plus the turn correction's uncertainty
  // (without yaw rates the whole half-track turn is unknown).
  const core::Vector2 across(-std::sin(yaw_mid), std::cos(yaw_mid));
  const double var_yaw_fit = across.dot(cov_v * across) / std::max(speed_h * speed_h, 1e-6);
  const double turn_sigma = rate_count > 0 ? 0.2 * std::abs(turn_rad) + 0.01 : 0.3;
  s.P(idx_.yaw, idx_.yaw) = std::max(var_yaw_fit + turn_sigma * turn_sigma, 1e-4);
  // A short track is enough once the heading is known as well as asked (the fit's heading stddev is that of
  // the fixes' noise over the track's length and duration: sigma_v / v with sigma_v^2 = sigma^2 / stt).
  const double accept_rad = shorter_track_heading_stddev_rad_;
  if (short_track && !(s.P(idx_.yaw, idx_.yaw) <= accept_rad * accept_rad)) return std::nullopt;
  // The velocity is known from the fit (four times its variance, for the unmodelled curvature of the track).
  const Eigen::Matrix2d cov_v_state = 4.0 * cov_v + 0.25 * Eigen::Matrix2d::Identity();
  s.P(idx_.vx, idx_.vx) = cov_v_state(0, 0);
  s.P(idx_.vy, idx_.vy) = cov_v_state(1, 1);
  s.P(idx_.vx, idx_.vy) = s.P(idx_.vy, idx_.vx) = cov_v_state(0, 1);
  fixes_.clear();
  yaw_rates_.clear();
  return s;
}

void Initializer::addYawRate(double stamp_s, double yaw_rate_radps) {
  if (!std::isfinite(stamp_s) || !std::isfinite(yaw_rate_radps)) return;
  yaw_rates_.emplace_back(stamp_s, yaw_rate_radps);
  while (!yaw_rates_.empty() && (yaw_rates_.front().first < stamp_s - params_.max_heading_time_s ||
                                 yaw_rates_.front().first > stamp_s + params_.max_heading_time_s)) {
    yaw_rates_.pop_front();
  }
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
