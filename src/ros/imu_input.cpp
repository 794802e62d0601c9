// sensor_msgs/Imu -> Imu model (paper eq 11): angular rates and specific force rotated into base_link by TF.
#include <algorithm>
#include <cmath>

#include "dkff_localization/core/measurements/imu.h"
#include "dkff_localization/ros/inputs.h"
#include "dkff_localization/ros/message_checks.h"

namespace dkff_localization {

namespace {

core::Vector3 toVector(const geometry_msgs::Vector3& v) { return core::Vector3(v.x, v.y, v.z); }

/// 3x3 covariance of an IMU field, rotated by R; zero variances -> default.
CovarianceStatus rotatedCovariance(const boost::array<double, 9>& cov, double default_variance,
                                   const core::Matrix3& R, core::Matrix3& out, std::string* problem) {
  core::Matrix m;
  const CovarianceStatus s =
      extractCovariance(cov.data(), 3, {0, 1, 2}, std::vector<double>(3, default_variance), m, problem);
  if (s == CovarianceStatus::kValid) out = R * m * R.transpose();
  return s;
}

}  // namespace

Conversion convertImu(const sensor_msgs::Imu& msg, const InputContext& ctx) {
  const InputParams& p = *ctx.params;
  Conversion c;
  c.stamp_s = msg.header.stamp.toSec();
  const std::string frame = normalizeFrame(msg.header.frame_id);
  if (frame.empty()) return Conversion::invalid("empty header.frame_id (the IMU frame)");
  const bool use_gyro = p.use_yaw_rate || p.use_pitch_rate;
  const core::Vector3 w_imu = toVector(msg.angular_velocity);
  const core::Vector3 a_imu = toVector(msg.linear_acceleration);
  if (use_gyro && !w_imu.allFinite()) return Conversion::invalid("angular_velocity not finite");
  if (p.use_longitudinal_accel && !a_imu.allFinite()) return Conversion::invalid("linear_acceleration not finite");

  core::Isometry3 base_T_imu;
  std::string error;
  if (!lookupTransform(ctx, ctx.base_frame, frame, msg.header.stamp, base_T_imu, &error)) {
    return Conversion::waitForTransform(error);
  }
  const core::Matrix3 R_bi = base_T_imu.linear();

  core::Matrix3 cov_w = core::Matrix3::Identity(), cov_a = core::Matrix3::Identity();
  std::string problem;
  if (use_gyro) {
    const double def = std::max(p.yaw_rate_variance, p.pitch_rate_variance);
    switch (rotatedCovariance(msg.angular_velocity_covariance, def, R_bi, cov_w, &problem)) {
      case CovarianceStatus::kValid:
        break;
      case CovarianceStatus::kAbsent:
        return Conversion::invalid("angular_velocity not provided (covariance[0] = -1) but used");
      case CovarianceStatus::kInvalid:
        return Conversion::invalid("angular_velocity_covariance: " + problem);
    }
  }
  if (p.use_longitudinal_accel) {
    switch (rotatedCovariance(msg.linear_acceleration_covariance, p.accel_variance, R_bi, cov_a, &problem)) {
      case CovarianceStatus::kValid:
        break;
      case CovarianceStatus::kAbsent:
        return Conversion::invalid("linear_acceleration not provided (covariance[0] = -1) but used");
      case CovarianceStatus::kInvalid:
        return Conversion::invalid("linear_acceleration_covariance: " + problem);
    }
  }
  const core::Vector3 w_b = R_bi * w_imu;
  const core::Vector3 a_b = R_bi * a_imu;

  // z order of the Imu model: yaw rate (about base z), pitch rate (about base y), specific force along x.
  std::vector<double> z;
  std::vector<double> var;
  int gyro_rows[2] = {-1, -1};
  if (p.use_yaw_rate) {
    gyro_rows[0] = static_cast<int>(z.size());
    z.push_back(w_b.z());
    var.push_back(cov_w(2, 2));
  }
  if (p.use_pitch_rate) {
    gyro_rows[1] = static_cast<int>(z.size());
    z.push_back(w_b.y());
    var.push_back(cov_w(1, 1));
  }
  if (p.use_longitudinal_accel) {
    z.push_back(a_b.x());
    // The states hold no acceleration: the vehicle's own acceleration is noise of this measurement.
    var.push_back(cov_a(0, 0) + p.unmodelled_accel_variance);
  }
  core::Measurement m;
  m.z = Eigen::Map<const core::Vector>(z.data(), z.size());
  m.R = Eigen::Map<const core::Vector>(var.data(), var.size()).asDiagonal();
  if (gyro_rows[0] >= 0 && gyro_rows[1] >= 0) {
    m.R(gyro_rows[0], gyro_rows[1]) = m.R(gyro_rows[1], gyro_rows[0]) = cov_w(2, 1);
  }
  if (!isSymmetricPositiveDefinite(m.R)) return Conversion::invalid("covariance of the used fields not SPD");
  auto model = std::make_shared<core::Imu>(p.use_yaw_rate, p.use_pitch_rate, p.use_longitudinal_accel,
                                           p.gravity_mps2);
  if (!model->valid() || !model->supports(ctx.idx)) return Conversion::invalid("IMU model unusable");
  m.candidates.push_back(model);
  c.measurements.push_back(std::move(m));
  return c;
}

bool imuAttitude(const sensor_msgs::Imu& msg, const InputContext& ctx, double& yaw_rad, double& alpha_rad,
                 std::string* problem) {
  auto fail = [problem](const std::string& why) {
    if (problem) *problem = why;
    return false;
  };
  if (msg.orientation_covariance[0] == -1.0) return fail("orientation not provided (covariance[0] = -1)");
  const auto& o = msg.orientation;
  const Eigen::Quaterniond q(o.w, o.x, o.y, o.z);
  if (!q.coeffs().allFinite() || std::abs(q.norm() - 1.0) > 0.1) return fail("orientation is not a unit quaternion");
  core::Isometry3 base_T_imu;
  std::string error;
  if (!lookupTransform(ctx, ctx.base_frame, normalizeFrame(msg.header.frame_id), msg.header.stamp,
                       base_T_imu, &error)) {
    return fail(error);
  }
  // R_world_base = R_world_imu R_imu_base; with R = Rz(yaw) Ry(-alpha) its first column is
  // (cos yaw cos alpha, sin yaw cos alpha, sin alpha).
  const core::Matrix3 R = q.normalized().toRotationMatrix() * base_T_imu.linear().transpose();
  yaw_rad = std::atan2(R(1, 0), R(0, 0));
  alpha_rad = std::asin(std::clamp(R(2, 0), -1.0, 1.0));
  return true;
}

}  // namespace dkff_localization
