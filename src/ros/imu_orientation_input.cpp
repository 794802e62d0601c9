// sensor_msgs/Imu orientation -> AbsolutePose (yaw and/or pitch of base_link): an AHRS's absolute attitude
// (imu input, use_orientation_yaw/pitch) and a dual-antenna GNSS heading (gnss_heading input).
#include <cmath>

#include "dkff_localization/core/measurements/absolute_pose.h"
#include "dkff_localization/ros/inputs.h"
#include "dkff_localization/ros/message_checks.h"

namespace dkff_localization {

namespace {

/// |sin(pitch)| above this: yaw is undefined (gimbal lock), the message is not used.
constexpr double kMaxSinPitch = 0.99;

/// Yaw and/or ROS pitch of base_link from the orientation of the sensor frame (REP-103/145: ENU, about
/// fixed axes). base_link's orientation is R_world_sensor R_sensor_base (the mounting from TF).
Conversion orientationMeasurement(const sensor_msgs::Imu& msg, const InputContext& ctx, bool use_yaw,
                                  bool use_pitch) {
  const InputParams& p = *ctx.params;
  Conversion c;
  c.stamp_s = msg.header.stamp.toSec();
  const std::string frame = normalizeFrame(msg.header.frame_id);
  if (frame.empty()) return Conversion::invalid("empty header.frame_id (the sensor frame)");
  if (msg.orientation_covariance[0] == -1.0) {
    return Conversion::invalid("orientation not provided (orientation_covariance[0] = -1) but used");
  }
  const auto& o = msg.orientation;
  const Eigen::Quaterniond q(o.w, o.x, o.y, o.z);
  if (!q.coeffs().allFinite()) return Conversion::invalid("orientation not finite");
  if (std::abs(q.norm() - 1.0) > 0.1) return Conversion::invalid("orientation is not a unit quaternion");
  core::Matrix cov;
  std::string problem;
  const std::vector<double> defaults(3, p.orientation_variance_rad2);
  if (extractCovariance(msg.orientation_covariance.data(), 3, {0, 1, 2}, defaults, cov, &problem) !=
      CovarianceStatus::kValid) {
    return Conversion::invalid("orientation_covariance: " + problem);
  }
  core::Isometry3 base_T_sensor;
  std::string error;
  if (!lookupTransform(ctx, ctx.base_frame, frame, msg.header.stamp, base_T_sensor, &error)) {
    return Conversion::waitForTransform(error);
  }
  const core::Matrix3 R = q.normalized().toRotationMatrix() * base_T_sensor.linear().transpose();
  if (std::abs(R(2, 0)) > kMaxSinPitch) return Conversion::invalid("pitch near +-90 deg: yaw undefined");
  const double yaw = core::wrapAngle(std::atan2(R(1, 0), R(0, 0)) + p.yaw_offset_rad);
  const double pitch = std::asin(-R(2, 0));  // ROS pitch, positive nose down

  // Small rotations about the fixed world axes: yaw turns about z, pitch about the yawed y axis.
  Eigen::Matrix<double, 2, 3> J;
  J << 0.0, 0.0, 1.0, -std::sin(yaw), std::cos(yaw), 0.0;
  const Eigen::Matrix2d cov_yp = J * cov * J.transpose();
  core::PoseAxes axes;
  axes.yaw = use_yaw, axes.pitch = use_pitch;
  core::Measurement m;
  if (use_yaw && use_pitch) {
    m.z = Eigen::Vector2d(yaw, pitch);
    m.R = cov_yp;
  } else {
    const int k = use_yaw ? 0 : 1;
    m.z = core::Vector::Constant(1, k == 0 ? yaw : pitch);
    m.R = core::Matrix::Constant(1, 1, cov_yp(k, k));
  }
  if (!isSymmetricPositiveDefinite(m.R)) return Conversion::invalid("orientation covariance not SPD");
  auto model = std::make_shared<core::AbsolutePose>(axes);
  if (!model->supports(ctx.idx)) return Conversion::invalid("orientation pitch needs the 3d model");
  m.candidates.push_back(model);
  c.measurements.push_back(std::move(m));
  return c;
}

}  // namespace

Conversion convertImuInput(const sensor_msgs::Imu& msg, const InputContext& ctx) {
  const InputParams& p = *ctx.params;
  Conversion c;
  c.stamp_s = msg.header.stamp.toSec();
  if (p.use_yaw_rate || p.use_pitch_rate || p.use_longitudinal_accel) {
    c = convertImu(msg, ctx);
    if (c.status != Conversion::Status::kOk) return c;
  }
  if (p.use_orientation_yaw || p.use_orientation_pitch) {
    // A used field that is unusable drops the whole message, as for the rates.
    Conversion o = orientationMeasurement(msg, ctx, p.use_orientation_yaw, p.use_orientation_pitch);
    if (o.status != Conversion::Status::kOk) return o;
    for (auto& m : o.measurements) c.measurements.push_back(std::move(m));
  }
  return c;
}

Conversion convertGnssHeading(const sensor_msgs::Imu& msg, const InputContext& ctx) {
  return orientationMeasurement(msg, ctx, true, false);
}

}  // namespace dkff_localization
