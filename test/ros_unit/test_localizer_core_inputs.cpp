// LocalizerCore with the gps velocity_topic and a gnss_heading input (the velocity gets a local filter of its
// own, both steer the estimate, a bad velocity message is counted without touching it), and an IMU's
// orientation next to its estimated gyro bias; the input registry's entries and channels.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <set>
#include <string>

#include "dkff_localization/ros/input_channel.h"
#include "dkff_localization/ros/input_registry.h"
#include "dkff_localization/ros/localizer_core.h"

namespace dkff_localization {
namespace {

class LocalizerCoreInputsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    XmlRpc::XmlRpcValue tree;
    tree["model"] = "3d";
    tree["gps_origin"]["projection"] = "local_cartesian";
    tree["gps_origin"]["latitude"] = 49.0;
    tree["gps_origin"]["longitude"] = 8.4;
    tree["initialization"]["mode"] = "pose";
    tree["initialization"]["yaw_stddev"] = 1.0;  // the heading is 0.7 rad from the configured 0
    tree["inputs"].setSize(2);
    tree["inputs"][0]["name"] = "gnss";
    tree["inputs"][0]["type"] = "gps";
    tree["inputs"][0]["topic"] = "gnss/fix";
    tree["inputs"][0]["velocity_topic"] = "gnss/vel";
    tree["inputs"][1]["name"] = "heading";
    tree["inputs"][1]["type"] = "gnss_heading";
    tree["inputs"][1]["topic"] = "gnss/heading";
    auto tf = std::make_shared<tf2::BufferCore>();
    geometry_msgs::TransformStamped t;
    t.header.frame_id = "base_link";
    t.child_frame_id = "gps";
    t.transform.translation.x = 1.0, t.transform.translation.z = 1.8;
    t.transform.rotation.w = 1.0;
    tf->setTransform(t, "test", true);
    core_ = std::make_unique<LocalizerCore>(loadLocalizerParams(tree, nullptr), tf);
  }

  static geometry_msgs::TwistWithCovarianceStamped velocity(double t_s, double east, double north) {
    geometry_msgs::TwistWithCovarianceStamped m;
    m.header.stamp.fromSec(t_s);
    m.header.frame_id = "gps";
    m.twist.twist.linear.x = east, m.twist.twist.linear.y = north;
    m.twist.covariance[0] = m.twist.covariance[7] = m.twist.covariance[14] = 0.01;
    return m;
  }

  static sensor_msgs::Imu heading(double t_s, double yaw) {
    sensor_msgs::Imu m;
    m.header.stamp.fromSec(t_s);
    m.header.frame_id = "gps";
    m.orientation.z = std::sin(yaw / 2), m.orientation.w = std::cos(yaw / 2);
    m.orientation_covariance = {1.0, 0, 0, 0, 1.0, 0, 0, 0, 1e-4};
    m.angular_velocity_covariance[0] = m.linear_acceleration_covariance[0] = -1.0;
    return m;
  }

  std::unique_ptr<LocalizerCore> core_;
};

TEST_F(LocalizerCoreInputsTest, VelocityAndHeadingSteerTheEstimate) {
  ASSERT_EQ(core_->numInputs(), 3u);  // gnss, heading, and gnss_velocity from velocity_topic
  const LocalFilterStatusArray names = core_->filterStatus(ros::Time(1.0));
  EXPECT_EQ(names.filters[2].name, "gnss_velocity");
  EXPECT_EQ(names.filters[2].type, "gps_velocity");
  const double yaw = 0.7, speed = 5.0;
  for (int k = 0; k < 30; ++k) {
    const double t = 1.0 + 0.1 * k;
    EXPECT_TRUE(deliverMessage(*core_, 1, heading(t, yaw), t));
    deliverMessage(*core_, 2, velocity(t + 0.05, speed * std::cos(yaw), speed * std::sin(yaw)), t + 0.05);
    core_->update(t + 0.06);
  }
  core::Vector x;
  core::Matrix P;
  ASSERT_TRUE(core_->estimate(4.0, x, P));
  const core::StateIndex& idx = core_->stateIndex();
  EXPECT_NEAR(x(idx.yaw), yaw, 0.02);
  EXPECT_NEAR(x(idx.vx), speed * std::cos(yaw), 0.2);
  EXPECT_NEAR(x(idx.vy), speed * std::sin(yaw), 0.2);
  EXPECT_GT(core_->filterStats(2).used, 20u);
  EXPECT_GT(core_->filterStats(1).used, 20u);

  auto absent = velocity(4.5, 0.0, 0.0);
  absent.twist.covariance[0] = -1.0;
  deliverMessage(*core_, 2, absent, 4.5);
  core_->update(4.6);
  EXPECT_EQ(core_->inputStats(2).invalid, 1u);
  EXPECT_EQ(core_->inputStats(1).invalid, 0u);
  ASSERT_TRUE(core_->estimate(4.6, x, P));
  EXPECT_NEAR(x(idx.vx), speed * std::cos(yaw), 0.3);  // the rejected zero velocity never reached it
}

TEST_F(LocalizerCoreInputsTest, AMessageOfAnotherClassIsRefusedByTheChannel) {
  // Input 1 is a gnss_heading (sensor_msgs/Imu): a twist given to it reaches neither its converter nor its
  // counters.
  EXPECT_FALSE(deliverMessage(*core_, 1, velocity(1.0, 1.0, 0.0), 1.0));
  EXPECT_EQ(core_->inputStats(1).messages, 0u);
  EXPECT_TRUE(deliverMessage(*core_, 1, heading(1.0, 0.3), 1.0));
  EXPECT_EQ(core_->inputStats(1).messages, 1u);
}

TEST(InputRegistry, EveryTypeHasAnEntryAndAChannel) {
  for (int t = 0; t <= static_cast<int>(InputType::kMapRoadHeight); ++t) {
    const InputTypeInfo& info = inputType(static_cast<InputType>(t));
    EXPECT_EQ(static_cast<int>(info.type), t);
    EXPECT_TRUE(info.channel) << info.name;
    EXPECT_STREQ(inputTypeName(info.type), info.name.c_str());
  }
  EXPECT_EQ(inputType(InputType::kTwist).channel->dataType(), "geometry_msgs/TwistWithCovarianceStamped");
  EXPECT_EQ(inputType(InputType::kGnssHeading).channel->dataType(), "sensor_msgs/Imu");
  // gps_velocity and map_road_height come from a gps input's velocity_topic and an odometry input's
  // road_height_from_map, never from `type:`.
  const auto names = configurableInputTypeNames();
  for (const auto& name : names) EXPECT_EQ(std::count(names.begin(), names.end(), name), 1) << name;
  EXPECT_EQ(std::count(names.begin(), names.end(), "gps_velocity"), 0);
  EXPECT_EQ(std::count(names.begin(), names.end(), "map_road_height"), 0);
}

TEST(InputRegistry, TraitsAreConsistentAndSetWhereTheTypesNeedThem) {
  std::set<std::string> not_sensor_frame, map_relative, yaw_rate, calibrated, seeded, deriving;
  for (const auto& info : inputTypes()) {
    const InputTraits& t = info.traits;
    EXPECT_EQ(static_cast<bool>(t.calibrations), static_cast<bool>(t.wrap_calibration)) << info.name;
    EXPECT_TRUE(!t.seed || t.calibrations) << info.name;
    EXPECT_TRUE(!t.position_bias || t.calibrations) << info.name;
    EXPECT_TRUE(!t.derived || info.configurable) << info.name;
    if (!t.sensor_frame) not_sensor_frame.insert(info.name);
    if (t.map_relative) map_relative.insert(info.name);
    if (t.yaw_rate_row) yaw_rate.insert(info.name);
    if (t.calibrations) calibrated.insert(info.name);
    if (t.seed) seeded.insert(info.name);
    if (t.derived) deriving.insert(info.name);
  }
  using Set = std::set<std::string>;
  EXPECT_EQ(not_sensor_frame, (Set{"odometry", "pose", "steering", "road_height", "map_road_height"}));
  EXPECT_EQ(map_relative, (Set{"points3d", "camera_points", "camera_lines"}));
  EXPECT_EQ(yaw_rate, (Set{"odometry", "twist", "imu"}));
  EXPECT_EQ(calibrated, (Set{"odometry", "imu", "gps"}));
  EXPECT_EQ(seeded, (Set{"odometry", "imu"}));
  EXPECT_EQ(deriving, (Set{"gps", "odometry"}));
  // The yaw rate's row in the odometry twist's z (speed, yaw rate, lateral): second after a fused speed.
  InputParams odom = inputDefaults(InputType::kOdometry);
  EXPECT_EQ(inputType(InputType::kOdometry).traits.yaw_rate_row(odom), 1);
  odom.use_speed = false;
  EXPECT_EQ(inputType(InputType::kOdometry).traits.yaw_rate_row(odom), 0);
  odom.use_yaw_rate = false;
  EXPECT_EQ(inputType(InputType::kOdometry).traits.yaw_rate_row(odom), -1);
  InputParams gps = inputDefaults(InputType::kGps);
  gps.estimate_bias = true;
  EXPECT_EQ(inputType(InputType::kGps).traits.calibrations(gps).size(), 3u);
  gps.use_altitude = false;
  EXPECT_EQ(inputType(InputType::kGps).traits.calibrations(gps).size(), 2u);
}

TEST(LocalizerCoreImuOrientation, TheOrientationHoldsTheYawWhileTheGyroBiasIsEstimated) {
  XmlRpc::XmlRpcValue tree;
  tree["model"] = "3d";
  tree["initialization"]["mode"] = "pose";
  tree["inputs"].setSize(1);
  tree["inputs"][0]["name"] = "imu";
  tree["inputs"][0]["type"] = "imu";
  tree["inputs"][0]["topic"] = "imu/data";
  tree["inputs"][0]["use_pitch_rate"] = false;
  tree["inputs"][0]["use_orientation_yaw"] = true;
  tree["inputs"][0]["estimate_gyro_bias"] = true;
  auto tf = std::make_shared<tf2::BufferCore>();
  LocalizerCore core(loadLocalizerParams(tree, nullptr), tf);
  // Standing still with a gyro that reads 0.02 rad/s: the orientation says the heading does not change.
  const double bias = 0.02, yaw = 0.3;
  for (int k = 0; k < 400; ++k) {
    const double t = 1.0 + 0.05 * k;
    sensor_msgs::Imu m;
    m.header.stamp.fromSec(t);
    m.header.frame_id = "base_link";
    m.orientation.z = std::sin(yaw / 2), m.orientation.w = std::cos(yaw / 2);
    m.orientation_covariance = {1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4};
    m.angular_velocity.z = bias;
    m.angular_velocity_covariance = {1e-6, 0, 0, 0, 1e-6, 0, 0, 0, 1e-6};
    m.linear_acceleration_covariance[0] = -1.0;
    core.addImu(0, m, t);
    core.update(t + 0.01);
  }
  core::Vector x;
  core::Matrix P;
  ASSERT_TRUE(core.estimate(21.0, x, P));
  EXPECT_NEAR(x(core.stateIndex().yaw), yaw, 0.01);
  EXPECT_NEAR(x(core.stateIndex().yaw_rate), 0.0, 0.005);
  double b = 0.0, b_stddev = 0.0;
  ASSERT_TRUE(core.calibration(0, b, b_stddev));
  EXPECT_NEAR(b, bias, 0.005);
}

}  // namespace
}  // namespace dkff_localization

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
