#include "dkff_localization/ros/state_output.h"

#include <cmath>

#include "dkff_localization/core/measurements/vehicle_pose.h"

namespace dkff_localization {

core::Isometry3 mapTBase(const core::Vector& x, const core::StateIndex& idx) {
  return core::VehiclePose::fromState(x, idx).mapTBase();
}

namespace {

/// Covariance J P J^T with `unmodelled_variance` on the rows of J that are all zero.
void propagate(const core::Matrix& J, const core::Matrix& P, double unmodelled_variance,
               boost::array<double, 36>& out) {
  core::Matrix C = J * P * J.transpose();
  C = 0.5 * (C + C.transpose());
  for (int i = 0; i < 6; ++i) {
    if (J.row(i).isZero(0.0)) C(i, i) = unmodelled_variance;
  }
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) out[6 * i + j] = C(i, j);
  }
}

}  // namespace

nav_msgs::Odometry toOdometry(const core::Vector& x, const core::Matrix& P, const core::StateIndex& idx,
                              const ros::Time& stamp, const std::string& map_frame,
                              const std::string& base_frame, double unmodelled_variance) {
  const core::VehiclePose pose = core::VehiclePose::fromState(x, idx);
  const int n = idx.size;
  const double alpha = idx.alpha >= 0 ? x(idx.alpha) : 0.0;

  nav_msgs::Odometry odom;
  odom.header.stamp = stamp;
  odom.header.frame_id = map_frame;
  odom.child_frame_id = base_frame;
  odom.pose.pose.position.x = pose.p.x();
  odom.pose.pose.position.y = pose.p.y();
  odom.pose.pose.position.z = pose.p.z();
  const Eigen::Quaterniond q(pose.R);
  odom.pose.pose.orientation.w = q.w();
  odom.pose.pose.orientation.x = q.x();
  odom.pose.pose.orientation.y = q.y();
  odom.pose.pose.orientation.z = q.z();

  // Pose covariance over (x, y, z, roll, pitch, yaw); ROS pitch = -alpha.
  core::Matrix J = core::Matrix::Zero(6, n);
  J(0, idx.x) = 1.0;
  J(1, idx.y) = 1.0;
  if (idx.z >= 0) J(2, idx.z) = 1.0;
  if (idx.alpha >= 0) J(4, idx.alpha) = -1.0;
  J(5, idx.yaw) = 1.0;
  propagate(J, P, unmodelled_variance, odom.pose.covariance);

  // Twist in base_link: v_b = R^T v_map, w_b = (yaw_rate sin(alpha), -alpha_rate, yaw_rate cos(alpha)).
  core::Vector3 v_map(x(idx.vx), x(idx.vy), idx.vz >= 0 ? x(idx.vz) : 0.0);
  const core::Vector3 v_b = pose.R.transpose() * v_map;
  const double yaw_rate = x(idx.yaw_rate);
  const double alpha_rate = idx.alpha_rate >= 0 ? x(idx.alpha_rate) : 0.0;
  const core::Vector3 w_b(yaw_rate * std::sin(alpha), -alpha_rate, yaw_rate * std::cos(alpha));
  odom.twist.twist.linear.x = v_b.x();
  odom.twist.twist.linear.y = v_b.y();
  odom.twist.twist.linear.z = v_b.z();
  odom.twist.twist.angular.x = w_b.x();
  odom.twist.twist.angular.y = w_b.y();
  odom.twist.twist.angular.z = w_b.z();

  core::Matrix Jt = core::Matrix::Zero(6, n);
  const core::Matrix3 Rt = pose.R.transpose();
  const int vcols[3] = {idx.vx, idx.vy, idx.vz};
  for (int k = 0; k < 3; ++k) {
    if (vcols[k] >= 0) Jt.block<3, 1>(0, vcols[k]) = Rt.col(k);
  }
  Jt.block<3, 1>(0, idx.yaw) = pose.dR_dyaw.transpose() * v_map;
  if (idx.alpha >= 0) {
    Jt.block<3, 1>(0, idx.alpha) = pose.dR_dalpha.transpose() * v_map;
    Jt(3, idx.alpha) = yaw_rate * std::cos(alpha);
    Jt(5, idx.alpha) = -yaw_rate * std::sin(alpha);
    Jt(3, idx.yaw_rate) = std::sin(alpha);
  }
  if (idx.alpha_rate >= 0) Jt(4, idx.alpha_rate) = -1.0;
  Jt(5, idx.yaw_rate) = std::cos(alpha);
  propagate(Jt, P, unmodelled_variance, odom.twist.covariance);
  return odom;
}

}  // namespace dkff_localization
