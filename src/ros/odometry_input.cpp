// nav_msgs/Odometry (its twist, in child_frame_id) and geometry_msgs/TwistWithCovarianceStamped -> OdometryTwist (paper eq 11): forward speed, yaw rate and
// optionally lateral speed of base_link.
#include <cmath>

#include "dkff_localization/core/measurements/odometry_twist.h"
#include "dkff_localization/ros/inputs.h"
#include "dkff_localization/ros/message_checks.h"

namespace dkff_localization {

namespace {

core::Matrix3 skew(const core::Vector3& v) {
  core::Matrix3 S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

}  // namespace

Conversion convertOdometry(const nav_msgs::Odometry& msg, const InputContext& ctx) {
  return convertBodyTwist(msg.header.stamp, msg.child_frame_id, msg.twist, ctx);
}

Conversion convertTwist(const geometry_msgs::TwistWithCovarianceStamped& msg, const InputContext& ctx) {
  // The twist of header.frame_id, expressed in it (as an Odometry's twist in its child frame).
  if (normalizeFrame(msg.header.frame_id).empty()) {
    return Conversion::invalid("empty header.frame_id (the frame whose twist this is)");
  }
  return convertBodyTwist(msg.header.stamp, msg.header.frame_id, msg.twist, ctx);
}

Conversion convertBodyTwist(const ros::Time& stamp, const std::string& frame,
                            const geometry_msgs::TwistWithCovariance& msg_twist, const InputContext& ctx) {
  const InputParams& p = *ctx.params;
  Conversion c;
  c.stamp_s = stamp.toSec();
  const auto& t = msg_twist.twist;
  Eigen::Matrix<double, 6, 1> twist;
  twist << t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z;
  if (!twist.allFinite()) return Conversion::invalid("twist not finite");

  // Twist covariance (vx vy vz wx wy wz); zero variances are unknown -> configured defaults.
  const std::vector<double> defaults = {p.speed_variance,    p.lateral_velocity_variance, p.speed_variance,
                                        p.yaw_rate_variance, p.yaw_rate_variance,         p.yaw_rate_variance};
  core::Matrix cov;
  std::string problem;
  switch (extractCovariance(msg_twist.covariance.data(), 6, {0, 1, 2, 3, 4, 5}, defaults, cov, &problem)) {
    case CovarianceStatus::kValid:
      break;
    case CovarianceStatus::kAbsent:
      cov = Eigen::Map<const Eigen::VectorXd>(defaults.data(), 6).asDiagonal();
      break;
    case CovarianceStatus::kInvalid:
      return Conversion::invalid("twist.covariance: " + problem);
  }

  // The twist is given in child_frame_id; bring it to base_link: w_b = R w_c, v_b = R v_c - w_b x r
  // (r = the child origin in base_link), i.e. J = [[R, [r]x R], [0, R]].
  const std::string child = normalizeFrame(frame);
  if (!child.empty() && child != ctx.base_frame) {
    core::Isometry3 base_T_child;
    std::string error;
    if (!lookupTransform(ctx, ctx.base_frame, child, stamp, base_T_child, &error)) {
      return Conversion::waitForTransform(error);
    }
    const core::Matrix3 R = base_T_child.linear();
    Eigen::Matrix<double, 6, 6> J = Eigen::Matrix<double, 6, 6>::Zero();
    J.topLeftCorner<3, 3>() = R;
    J.topRightCorner<3, 3>() = skew(base_T_child.translation()) * R;
    J.bottomRightCorner<3, 3>() = R;
    twist = J * twist;
    cov = J * cov * J.transpose();
  }

  // z order of OdometryTwist: speed, yaw rate, lateral speed.
  std::vector<int> rows;
  if (p.use_speed) rows.push_back(0);
  if (p.use_yaw_rate) rows.push_back(5);
  if (p.use_lateral_velocity) rows.push_back(1);
  core::Measurement m;
  m.z.resize(rows.size());
  m.R.resize(rows.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    m.z(i) = twist(rows[i]);
    for (std::size_t j = 0; j < rows.size(); ++j) m.R(i, j) = cov(rows[i], rows[j]);
  }
  if (!isSymmetricPositiveDefinite(m.R)) return Conversion::invalid("twist covariance of the used fields not SPD");
  m.candidates.push_back(
      std::make_shared<core::OdometryTwist>(p.use_speed, p.use_yaw_rate, p.use_lateral_velocity));
  c.measurements.push_back(std::move(m));
  return c;
}

}  // namespace dkff_localization
