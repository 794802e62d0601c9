// The converters of the input types pose, twist, gnss_heading, the imu orientation and the gps velocity:
// frames from TF, covariance conventions, validation (their parameters: test_parameters.cpp).
#include <gtest/gtest.h>

#include <cmath>

#include "dkff_localization/ros/inputs.h"

namespace dkff_localization {
namespace {

using Status = Conversion::Status;

geometry_msgs::Quaternion quaternion(double yaw, double pitch) {
  const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw, core::Vector3::UnitZ()) *
                               Eigen::AngleAxisd(pitch, core::Vector3::UnitY());
  geometry_msgs::Quaternion out;
  out.w = q.w(), out.x = q.x(), out.y = q.y(), out.z = q.z();
  return out;
}

geometry_msgs::TransformStamped transform(const std::string& parent, const std::string& child,
                                          const core::Vector3& t, double yaw) {
  geometry_msgs::TransformStamped m;
  m.header.frame_id = parent;
  m.child_frame_id = child;
  m.transform.translation.x = t.x(), m.transform.translation.y = t.y(), m.transform.translation.z = t.z();
  m.transform.rotation = quaternion(yaw, 0.0);
  return m;
}

class InputTypesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    tf_.setTransform(transform("map", "world", core::Vector3(10, 0, 0), M_PI_2), "test", true);
    tf_.setTransform(transform("base_link", "gps", core::Vector3(1.0, 0.0, 1.8), 0.0), "test", true);
    tf_.setTransform(transform("base_link", "imu_rotated", core::Vector3(0, 0, 0.3), M_PI_2), "test", true);
    ctx_.params = &params_;
    ctx_.tf = &tf_;
    ctx_.idx = core::StateIndex::filter3d();
  }

  geometry_msgs::PoseWithCovarianceStamped pose(double t_s, double x, double y, double yaw) const {
    geometry_msgs::PoseWithCovarianceStamped m;
    m.header.frame_id = "map";
    m.header.stamp.fromSec(t_s);
    m.pose.pose.position.x = x, m.pose.pose.position.y = y;
    m.pose.pose.orientation = quaternion(yaw, 0.0);
    for (int i = 0; i < 6; ++i) m.pose.covariance[7 * i] = i < 3 ? 0.01 : 1e-4;
    return m;
  }

  sensor_msgs::Imu imu(double yaw, double pitch, const std::string& frame) const {
    sensor_msgs::Imu m;
    m.header.frame_id = frame;
    m.header.stamp.fromSec(3.0);
    m.orientation = quaternion(yaw, pitch);
    m.orientation_covariance = {1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 4e-4};
    return m;
  }

  tf2::BufferCore tf_;
  InputParams params_;
  InputContext ctx_;
};

TEST_F(InputTypesTest, PoseIsBroughtIntoTheMapFrameWithItsCovariance) {
  auto m = pose(2.0, 1.0, 0.0, 0.2);
  m.header.frame_id = "world";                        // map -> world: 10 m along x, turned by 90 deg
  m.pose.covariance[0] = 0.01, m.pose.covariance[7] = 0.04;
  const Conversion c = convertPose(m, ctx_, nullptr);
  ASSERT_EQ(c.status, Status::kOk) << c.problem;
  ASSERT_EQ(c.measurements.size(), 1u);
  const auto& z = c.measurements[0].z;
  ASSERT_EQ(z.size(), 5);  // x y z yaw pitch in 3d
  EXPECT_NEAR(z(0), 10.0, 1e-9);
  EXPECT_NEAR(z(1), 1.0, 1e-9);
  EXPECT_NEAR(z(3), 0.2 + M_PI_2, 1e-9);
  const auto& R = c.measurements[0].R;
  EXPECT_NEAR(R(0, 0), 0.04, 1e-12);  // the message's y variance is the map's x variance
  EXPECT_NEAR(R(1, 1), 0.01, 1e-12);
  EXPECT_NEAR(c.stamp_s, 2.0, 1e-12);
}

TEST_F(InputTypesTest, PoseAxesAreSelectableAndPitchHasTheRosSign) {
  params_.use_y = false, params_.use_z = false;
  auto m = pose(2.0, 1.0, 2.0, 0.0);
  m.pose.pose.orientation = quaternion(0.3, -0.05);  // nose up
  const Conversion c = convertPose(m, ctx_, nullptr);
  ASSERT_EQ(c.status, Status::kOk) << c.problem;
  const auto& z = c.measurements[0].z;
  ASSERT_EQ(z.size(), 3);  // x yaw pitch
  EXPECT_NEAR(z(0), 1.0, 1e-9);
  EXPECT_NEAR(z(1), 0.3, 1e-9);
  EXPECT_NEAR(z(2), -0.05, 1e-9);
  core::Vector x = core::Vector::Zero(ctx_.idx.size), h;
  core::Matrix H;
  x(ctx_.idx.alpha) = 0.05;  // climb angle nose up = the same attitude
  ASSERT_TRUE(c.measurements[0].candidates[0]->evaluate(x, ctx_.idx, h, H));
  EXPECT_NEAR(h(2), -0.05, 1e-12);
}

TEST_F(InputTypesTest, BadPosesAreInvalidAndAnUnknownFrameWaitsForTf) {
  auto nan = pose(2.0, std::nan(""), 0.0, 0.0);
  EXPECT_EQ(convertPose(nan, ctx_, nullptr).status, Status::kInvalid);
  auto not_unit = pose(2.0, 0.0, 0.0, 0.0);
  not_unit.pose.pose.orientation.w = 3.0;
  EXPECT_EQ(convertPose(not_unit, ctx_, nullptr).status, Status::kInvalid);
  auto absent = pose(2.0, 0.0, 0.0, 0.0);
  absent.pose.covariance[0] = -1.0;
  EXPECT_EQ(convertPose(absent, ctx_, nullptr).status, Status::kInvalid);
  auto not_spd = pose(2.0, 0.0, 0.0, 0.0);
  not_spd.pose.covariance[1] = not_spd.pose.covariance[6] = 1.0;  // |correlation| > 1
  EXPECT_EQ(convertPose(not_spd, ctx_, nullptr).status, Status::kInvalid);
  auto empty_frame = pose(2.0, 0.0, 0.0, 0.0);
  empty_frame.header.frame_id = "";
  EXPECT_EQ(convertPose(empty_frame, ctx_, nullptr).status, Status::kInvalid);
  auto unknown = pose(2.0, 0.0, 0.0, 0.0);
  unknown.header.frame_id = "nowhere";
  EXPECT_EQ(convertPose(unknown, ctx_, nullptr).status, Status::kWaitForTransform);
  // All-zero covariance: the configured variances.
  auto zero = pose(2.0, 0.0, 0.0, 0.0);
  zero.pose.covariance.fill(0.0);
  const Conversion c = convertPose(zero, ctx_, nullptr);
  ASSERT_EQ(c.status, Status::kOk) << c.problem;
  EXPECT_NEAR(c.measurements[0].R(0, 0), params_.position_variance_m2, 1e-12);
  EXPECT_NEAR(c.measurements[0].R(3, 3), params_.orientation_variance_rad2, 1e-12);
}

TEST_F(InputTypesTest, DifferentialPoseIsTheMeanBodyTwistAtTheIntervalsMiddle) {
  params_.differential = true, params_.use_z = false, params_.use_pitch = false;
  PoseDifferencer previous;
  // An arc at 2 m/s and 0.2 rad/s for 0.5 s, starting at (5, 5) with yaw 0.3.
  const double v = 2.0, w = 0.2, dt = 0.5, yaw0 = 0.3, yaw1 = yaw0 + w * dt;
  const Conversion first = convertPose(pose(1.0, 5.0, 5.0, yaw0), ctx_, &previous);
  ASSERT_EQ(first.status, Status::kOk) << first.problem;
  EXPECT_TRUE(first.measurements.empty());
  const double x1 = 5.0 + v / w * (std::sin(yaw1) - std::sin(yaw0));
  const double y1 = 5.0 - v / w * (std::cos(yaw1) - std::cos(yaw0));
  const Conversion c = convertPose(pose(1.0 + dt, x1, y1, yaw1), ctx_, &previous);
  ASSERT_EQ(c.status, Status::kOk) << c.problem;
  ASSERT_EQ(c.measurements.size(), 1u);
  const auto& z = c.measurements[0].z;
  ASSERT_EQ(z.size(), 3);  // speed, yaw rate, lateral speed
  EXPECT_NEAR(z(0), v, 1e-9);
  EXPECT_NEAR(z(1), w, 1e-9);
  EXPECT_NEAR(z(2), 0.0, 1e-9);
  EXPECT_NEAR(c.stamp_s, 1.0 + dt / 2, 1e-12);
  // Both poses' position variances (0.01 each) over dt^2, at least.
  EXPECT_GE(c.measurements[0].R(0, 0), 2 * 0.01 / (dt * dt) - 1e-12);
  EXPECT_NEAR(c.measurements[0].R(1, 1), 2 * 1e-4 / (dt * dt), 1e-9);
  // A message not newer than the previous only resets the reference.
  const Conversion older = convertPose(pose(1.2, 0.0, 0.0, 0.0), ctx_, &previous);
  ASSERT_EQ(older.status, Status::kOk);
  EXPECT_TRUE(older.measurements.empty());
}

TEST_F(InputTypesTest, TwistOfAnotherFrameIsBroughtToBaseLinkAndNeedsAFrame) {
  params_.use_lateral_velocity = true;
  geometry_msgs::TwistWithCovarianceStamped m;
  m.header.frame_id = "imu_rotated";  // x of this frame is base_link's y
  m.header.stamp.fromSec(2.0);
  m.twist.twist.linear.x = 0.5;
  m.twist.twist.linear.y = -3.0;
  m.twist.twist.angular.z = 0.1;
  const Conversion c = convertTwist(m, ctx_);
  ASSERT_EQ(c.status, Status::kOk) << c.problem;
  const auto& z = c.measurements[0].z;  // speed, yaw rate, lateral
  EXPECT_NEAR(z(0), 3.0, 1e-9);
  EXPECT_NEAR(z(1), 0.1, 1e-9);
  EXPECT_NEAR(z(2), 0.5, 1e-9);
  m.header.frame_id = "";
  EXPECT_EQ(convertTwist(m, ctx_).status, Status::kInvalid);
  m.header.frame_id = "base_link";
  m.twist.twist.linear.x = std::nan("");
  EXPECT_EQ(convertTwist(m, ctx_).status, Status::kInvalid);
}

TEST_F(InputTypesTest, ImuOrientationTakesTheMountingYawOffsetAndRosPitch) {
  params_.use_yaw_rate = false, params_.use_pitch_rate = false;
  params_.use_orientation_yaw = true, params_.use_orientation_pitch = true;
  params_.yaw_offset_rad = 0.1;
  // The IMU is turned by 90 deg on base_link: base_link's yaw 0.5 is the IMU's 0.5 + pi/2.
  const Conversion c = convertImuInput(imu(0.5 + M_PI_2, 0.0, "imu_rotated"), ctx_);
  ASSERT_EQ(c.status, Status::kOk) << c.problem;
  ASSERT_EQ(c.measurements.size(), 1u);
  EXPECT_NEAR(c.measurements[0].z(0), 0.6, 1e-9);
  EXPECT_NEAR(c.measurements[0].R(0, 0), 4e-4, 1e-12);
  // Nose up by 0.05 rad (ROS pitch -0.05) on an unrotated IMU.
  tf_.setTransform(transform("base_link", "imu", core::Vector3::Zero(), 0.0), "test", true);
  const Conversion up = convertImuInput(imu(0.0, -0.05, "imu"), ctx_);
  ASSERT_EQ(up.status, Status::kOk) << up.problem;
  EXPECT_NEAR(up.measurements[0].z(1), -0.05, 1e-9);
  // With the rates on, the rate measurement comes first and the orientation second.
  params_.use_yaw_rate = true;
  EXPECT_EQ(convertImuInput(imu(0.0, 0.0, "imu"), ctx_).measurements.size(), 2u);
}

TEST_F(InputTypesTest, ImuWithoutOrientationIsDroppedOnlyWhenOrientationIsUsed) {
  tf_.setTransform(transform("base_link", "imu", core::Vector3::Zero(), 0.0), "test", true);
  auto m = imu(0.0, 0.0, "imu");
  m.orientation_covariance[0] = -1.0;
  params_.use_pitch_rate = false;
  EXPECT_EQ(convertImuInput(m, ctx_).status, Status::kOk);  // rates only
  params_.use_orientation_yaw = true;
  const Conversion c = convertImuInput(m, ctx_);
  EXPECT_EQ(c.status, Status::kInvalid);
  EXPECT_NE(c.problem.find("orientation not provided"), std::string::npos) << c.problem;
  auto nan = imu(0.0, 0.0, "imu");
  nan.orientation.x = std::nan("");
  EXPECT_EQ(convertImuInput(nan, ctx_).status, Status::kInvalid);
}

TEST_F(InputTypesTest, GnssHeadingIsYawOnlyWithItsOffset) {
  params_.yaw_offset_rad = -M_PI_2;  // the baseline points to base_link's left
  const Conversion c = convertGnssHeading(imu(1.0 + M_PI_2, 0.2, "gps"), ctx_);
  ASSERT_EQ(c.status, Status::kOk) << c.problem;
  ASSERT_EQ(c.measurements[0].z.size(), 1);
  EXPECT_NEAR(c.measurements[0].z(0), 1.0, 1e-9);
  auto unknown = imu(0.0, 0.0, "antenna_nowhere");
  EXPECT_EQ(convertGnssHeading(unknown, ctx_).status, Status::kWaitForTransform);
}

TEST_F(InputTypesTest, GpsVelocityInTheMapGridWithTheAntennaLeverArm) {
  params_.use_vertical_velocity = true;
  geometry_msgs::TwistWithCovarianceStamped m;
  m.header.frame_id = "gps";
  m.header.stamp.fromSec(4.0);
  m.twist.twist.linear.x = 3.0, m.twist.twist.linear.y = 4.0, m.twist.twist.linear.z = 0.1;
  m.twist.covariance[0] = m.twist.covariance[7] = 0.01, m.twist.covariance[14] = 0.04;
  EXPECT_EQ(convertGpsVelocity(m, ctx_).status, Status::kNotReady);  // no projection yet
  GeodeticConverter geodetic;
  ASSERT_TRUE(geodetic.configure({"utm", 49.0, 8.4, 0.0}));
  ctx_.geodetic = &geodetic;
  const Conversion c = convertGpsVelocity(m, ctx_);
  ASSERT_EQ(c.status, Status::kOk) << c.problem;
  const auto& z = c.measurements[0].z;
  ASSERT_EQ(z.size(), 3);
  EXPECT_NEAR(z.head(2).norm(), 5.0, 1e-9);  // turned by the meridian convergence, not scaled
  EXPECT_GT(std::abs(z(0) - 3.0), 1e-4);     // 8.4 deg E is 0.6 deg west of zone 32's meridian
  EXPECT_NEAR(z(2), 0.1, 1e-12);
  EXPECT_NEAR(c.measurements[0].R.trace(), 0.06, 1e-12);
  // Turning on the spot at 0.5 rad/s, the antenna 1 m ahead moves at 0.5 m/s to the left.
  core::Vector x = core::Vector::Zero(ctx_.idx.size), h;
  core::Matrix H;
  x(ctx_.idx.yaw_rate) = 0.5;
  ASSERT_TRUE(c.measurements[0].candidates[0]->evaluate(x, ctx_.idx, h, H));
  EXPECT_NEAR(h(1), 0.5, 1e-12);
  auto absent = m;
  absent.twist.covariance[0] = -1.0;
  EXPECT_EQ(convertGpsVelocity(absent, ctx_).status, Status::kInvalid);
  auto nan = m;
  nan.twist.twist.linear.y = std::nan("");
  EXPECT_EQ(convertGpsVelocity(nan, ctx_).status, Status::kInvalid);
}

}  // namespace
}  // namespace dkff_localization

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
