// geometry_msgs/PoseWithCovarianceStamped -> AbsolutePose, or with `differential` -> the mean body twist
// between two messages (OdometryTwist, and Imu for the pitch rate).
//
// The message is the pose of base_link in header.frame_id (robot_localization's convention: no lever arm);
// TF map_frame -> header.frame_id brings it and its covariance into the map frame. The covariance is over
// (x y z) and small rotations about the fixed x y z axes (the message's definition).
//
// Differential: the relative pose T = T_prev^-1 T_k of consecutive messages is taken as a constant body
// twist over dt = t_k - t_prev, xi = log_SE3(T) / dt (exact for constant speed and turn rate; the mean twist
// otherwise), fused at the interval's middle (t_prev + t_k) / 2, where the mean equals the instantaneous twist
// to second order. Its covariance is that of T from both poses, assumed independent, divided by dt^2 (first
// order). The twist does not depend on the estimate, so a pose source that drifts (another odometry) adds
// motion without pulling the position. The first message, and one not newer than the previous, only sets the
// reference.
#include <Eigen/Geometry>

#include <cmath>

#include "dkff_localization/core/measurements/absolute_pose.h"
#include "dkff_localization/core/measurements/imu.h"
#include "dkff_localization/core/measurements/odometry_twist.h"
#include "dkff_localization/ros/inputs.h"
#include "dkff_localization/ros/message_checks.h"

namespace dkff_localization {

namespace {

using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

constexpr double kMaxSinPitch = 0.99;  ///< beyond: yaw undefined (gimbal lock)

core::Matrix3 skew(const core::Vector3& v) {
  core::Matrix3 S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

/// log of SE(3): (translation part rho, rotation vector phi) with T = exp([rho; phi]).
Vector6 logSE3(const core::Isometry3& T) {
  const Eigen::AngleAxisd aa(T.linear());
  const core::Vector3 phi = aa.angle() * aa.axis();
  const double theta = aa.angle();
  const core::Matrix3 W = skew(phi);
  // V^-1 = I - W/2 + c W^2, c = (1 - theta sin(theta) / (2 (1 - cos(theta)))) / theta^2 (-> 1/12).
  const double c = theta < 1e-4 ? 1.0 / 12.0
                                : (1.0 - theta * std::sin(theta) / (2.0 * (1.0 - std::cos(theta)))) / (theta * theta);
  const core::Matrix3 V_inv = core::Matrix3::Identity() - 0.5 * W + c * W * W;
  Vector6 xi;
  xi << V_inv * T.translation(), phi;
  return xi;
}

/// The message's pose of base_link in the map frame, with its 6x6 covariance there.
Conversion poseInMap(const geometry_msgs::PoseWithCovarianceStamped& msg, const InputContext& ctx,
                     PoseDifferencer::Pose& out) {
  const InputParams& p = *ctx.params;
  const std::string frame = normalizeFrame(msg.header.frame_id);
  if (frame.empty()) return Conversion::invalid("empty header.frame_id (the frame the pose is given in)");
  const auto& pos = msg.pose.pose.position;
  const auto& o = msg.pose.pose.orientation;
  const core::Vector3 t(pos.x, pos.y, pos.z);
  const Eigen::Quaterniond q(o.w, o.x, o.y, o.z);
  if (!t.allFinite() || !q.coeffs().allFinite()) return Conversion::invalid("pose not finite");
  if (std::abs(q.norm() - 1.0) > 0.1) return Conversion::invalid("orientation is not a unit quaternion");
  const double pv = p.position_variance_m2, ov = p.orientation_variance_rad2;
  core::Matrix cov;
  std::string problem;
  switch (extractCovariance(msg.pose.covariance.data(), 6, {0, 1, 2, 3, 4, 5}, {pv, pv, pv, ov, ov, ov}, cov,
                            &problem)) {
    case CovarianceStatus::kValid:
      break;
    case CovarianceStatus::kAbsent:
      return Conversion::invalid("pose.covariance[0] = -1 (no pose)");
    case CovarianceStatus::kInvalid:
      return Conversion::invalid("pose.covariance: " + problem);
  }
  core::Isometry3 map_T_frame;
  std::string error;
  if (!lookupTransform(ctx, ctx.map_frame, frame, msg.header.stamp, map_T_frame, &error)) {
    return Conversion::waitForTransform(error);
  }
  core::Isometry3 frame_T_base = core::Isometry3::Identity();
  frame_T_base.linear() = q.normalized().toRotationMatrix();
  frame_T_base.translation() = t;
  out.stamp_s = msg.header.stamp.toSec();
  out.map_T_base = map_T_frame * frame_T_base;
  Matrix6 A = Matrix6::Zero();
  A.topLeftCorner<3, 3>() = A.bottomRightCorner<3, 3>() = map_T_frame.linear();
  out.covariance = A * cov * A.transpose();
  return Conversion();
}

Conversion absolutePose(const PoseDifferencer::Pose& pose, const InputContext& ctx) {
  const InputParams& p = *ctx.params;
  const core::Matrix3 R = pose.map_T_base.linear();
  if (std::abs(R(2, 0)) > kMaxSinPitch) return Conversion::invalid("pitch near +-90 deg: yaw undefined");
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  Vector6 full;  // x y z yaw pitch (ROS sign), and a spare row
  full << pose.map_T_base.translation(), yaw, std::asin(-R(2, 0)), 0.0;
  // Small rotations about the fixed axes: yaw turns about z, pitch about the yawed y axis.
  Eigen::Matrix<double, 5, 6> J = Eigen::Matrix<double, 5, 6>::Zero();
  J.topLeftCorner<3, 3>().setIdentity();
  J(3, 5) = 1.0;
  J(4, 3) = -std::sin(yaw), J(4, 4) = std::cos(yaw);
  const Eigen::Matrix<double, 5, 5> cov = J * pose.covariance * J.transpose();
  core::PoseAxes axes;
  axes.x = p.use_x, axes.y = p.use_y, axes.z = p.use_z, axes.yaw = p.use_yaw, axes.pitch = p.use_pitch;
  const bool used[5] = {p.use_x, p.use_y, p.use_z, p.use_yaw, p.use_pitch};
  std::vector<int> rows;
  for (int i = 0; i < 5; ++i) {
    if (used[i]) rows.push_back(i);
  }
  core::Measurement m;
  m.z.resize(rows.size());
  m.R.resize(rows.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    m.z(i) = full(rows[i]);
    for (std::size_t j = 0; j < rows.size(); ++j) m.R(i, j) = cov(rows[i], rows[j]);
  }
  if (!isSymmetricPositiveDefinite(m.R)) return Conversion::invalid("covariance of the used axes not SPD");
  auto model = std::make_shared<core::AbsolutePose>(axes);
  if (!model->valid() || !model->supports(ctx.idx)) return Conversion::invalid("pose model unusable");
  m.candidates.push_back(model);
  Conversion c;
  c.stamp_s = pose.stamp_s;
  c.measurements.push_back(std::move(m));
  return c;
}

Conversion differentialPose(const PoseDifferencer::Pose& prev, const PoseDifferencer::Pose& cur,
                            const InputContext& ctx) {
  const InputParams& p = *ctx.params;
  const double dt = cur.stamp_s - prev.stamp_s;
  const core::Matrix3 Rp_t = prev.map_T_base.linear().transpose();
  const core::Vector3 d = cur.map_T_base.translation() - prev.map_T_base.translation();
  // Covariance of T_prev^-1 T_k in the earlier body frame (world-frame perturbations of both poses).
  Matrix6 J_prev = Matrix6::Zero(), J_cur = Matrix6::Zero();
  J_prev.topLeftCorner<3, 3>() = -Rp_t;
  J_prev.topRightCorner<3, 3>() = Rp_t * skew(d);
  J_prev.bottomRightCorner<3, 3>() = -Rp_t;
  J_cur.topLeftCorner<3, 3>() = J_cur.bottomRightCorner<3, 3>() = Rp_t;
  const Matrix6 cov_rel =
      J_prev * prev.covariance * J_prev.transpose() + J_cur * cur.covariance * J_cur.transpose();
  const Vector6 xi = logSE3(prev.map_T_base.inverse() * cur.map_T_base) / dt;  // (v_body, omega_body)
  const Matrix6 cov_xi = cov_rel / (dt * dt);

  Conversion c;
  c.stamp_s = 0.5 * (prev.stamp_s + cur.stamp_s);
  auto add = [&](const std::vector<int>& rows, core::MeasurementModelPtr model) {
    if (rows.empty()) return true;
    core::Measurement m;
    m.z.resize(rows.size());
    m.R.resize(rows.size(), rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      m.z(i) = xi(rows[i]);
      for (std::size_t j = 0; j < rows.size(); ++j) m.R(i, j) = cov_xi(rows[i], rows[j]);
    }
    if (!isSymmetricPositiveDefinite(m.R)) return false;
    m.candidates.push_back(std::move(model));
    c.measurements.push_back(std::move(m));
    return true;
  };
  // OdometryTwist's order: forward speed (x), yaw rate (about z), lateral speed (y), vertical speed (z).
  std::vector<int> twist_rows;
  if (p.use_x) twist_rows.push_back(0);
  if (p.use_yaw) twist_rows.push_back(5);
  if (p.use_y) twist_rows.push_back(1);
  if (p.use_z) twist_rows.push_back(2);
  auto twist = std::make_shared<core::OdometryTwist>(p.use_x, p.use_yaw, p.use_y, p.use_z);
  if (!twist_rows.empty() && !twist->supports(ctx.idx)) return Conversion::invalid("vertical speed needs 3d");
  if (!add(twist_rows, twist)) return Conversion::invalid("covariance of the pose change not SPD");
  // The pitch rate about base y (ROS sign), as an IMU's.
  auto pitch_rate = std::make_shared<core::Imu>(false, true, false);
  if (p.use_pitch && !pitch_rate->supports(ctx.idx)) return Conversion::invalid("pitch rate needs 3d");
  if (p.use_pitch && !add({4}, pitch_rate)) return Conversion::invalid("covariance of the pose change not SPD");
  return c;
}

}  // namespace

Conversion convertPose(const geometry_msgs::PoseWithCovarianceStamped& msg, const InputContext& ctx,
                       PoseDifferencer* previous) {
  PoseDifferencer::Pose pose;
  Conversion c = poseInMap(msg, ctx, pose);
  c.stamp_s = msg.header.stamp.toSec();
  if (c.status != Conversion::Status::kOk) return c;
  if (!ctx.params->differential || !previous) return absolutePose(pose, ctx);
  const std::optional<PoseDifferencer::Pose> prev = previous->previous;
  previous->previous = pose;
  if (!prev || !(pose.stamp_s > prev->stamp_s)) {
    c.problem = "first pose of the differential input: reference only";
    return c;
  }
  return differentialPose(*prev, pose, ctx);
}

}  // namespace dkff_localization
