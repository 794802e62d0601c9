// InputWatermark and LocalizerCore::setWaitForInputs: with two inputs whose messages arrive skewed by more than
// out_of_order_window (as from a fast `rosbag play` on a loaded machine), waiting for the inputs fuses every
// measurement and gives the estimate of in-order delivery; fusing up to the clock drops the late ones.
#include <gtest/gtest.h>

#include <tf2/buffer_core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "dkff_localization/ros/input_watermark.h"
#include "dkff_localization/ros/localizer_core.h"

namespace dkff_localization {
namespace {

TEST(InputWatermark, HoldsBeforeTheNextMessageDueFromEachDeliveringInput) {
  InputWatermark w(2, 0.0, 0.5);
  EXPECT_TRUE(std::isinf(w.fuseUntil(10.0, 0.1)));  // nothing received yet: both may still start
  EXPECT_EQ(w.fuseUntil(10.0, 0.6), 10.0);          // nothing for 0.6 s of wall time: neither holds
  w.received(0, 1.0, 5.0);  // data flows at 5 s of wall time: input 1 may still start
  EXPECT_TRUE(std::isinf(w.fuseUntil(10.0, 5.1)));
  w.received(0, 1.02, 5.4);
  EXPECT_NEAR(w.fuseUntil(10.0, 5.6), 1.03, 1e-9);  // input 1 did not start within 0.5 s: given up on
  w.reset(0.0);
  for (int k = 0; k <= 10; ++k) w.received(0, 1.0 + 0.02 * k, 0.0);  // 50 Hz up to 1.2 s
  for (int k = 0; k <= 5; ++k) w.received(1, 1.0 + 0.02 * k, 0.0);   // the other one reached 1.1 s
  EXPECT_NEAR(w.fuseUntil(10.0, 0.1), 1.11, 1e-9);  // half a period after input 1's newest
  EXPECT_NEAR(w.fuseUntil(1.05, 0.1), 1.05, 1e-12);  // never past the clock
  w.received(0, 1.22, 0.6);  // nothing from input 1 for 0.6 s of wall time: it has stopped, it does not hold
  EXPECT_NEAR(w.fuseUntil(10.0, 0.6), 1.23, 1e-9);
  w.reset(0.6);
  EXPECT_EQ(w.fuseUntil(10.0, 1.2), 10.0);
}

// After a total silence (a link cut) the fusion is released up to the clock; what arrives afterwards more than
// out_of_order_window older than that is late (dropped before its conversion, LocalizerCore::droppedAsLate).
TEST(InputWatermark, WhatIsOlderThanTheReleaseByTheWindowIsLate) {
  InputWatermark w(2, 0.0, 0.5);
  EXPECT_FALSE(w.late(-1e9, 0.5));  // nothing released yet
  w.received(0, 10.0, 1.0);
  w.received(1, 10.0, 1.0);
  EXPECT_FALSE(w.silent(1.4));
  EXPECT_TRUE(w.silent(1.6));  // nothing from either for more than the patience
  w.released(w.fuseUntil(20.0, 1.6));  // both silent: up to the clock
  w.released(15.0);                    // never back
  EXPECT_TRUE(w.late(19.4, 0.5));
  EXPECT_FALSE(w.late(19.6, 0.5));
  w.released(std::numeric_limits<double>::infinity());  // ignored
  EXPECT_FALSE(w.late(19.6, 0.5));
  w.reset(2.0);
  EXPECT_FALSE(w.late(0.0, 0.5));
}

nav_msgs::Odometry odomAt(double t_s) {
  nav_msgs::Odometry o;
  o.header.stamp.fromSec(t_s);
  o.header.frame_id = "odom";
  o.child_frame_id = "base_link";
  o.twist.twist.linear.x = 2.0 + 0.5 * std::sin(t_s);
  o.twist.covariance[0] = o.twist.covariance[7] = 0.01;
  o.twist.covariance[35] = 0.01;
  return o;
}

sensor_msgs::Imu imuAt(double t_s) {
  sensor_msgs::Imu m;
  m.header.stamp.fromSec(t_s);
  m.header.frame_id = "base_link";
  m.orientation.w = 1.0;
  m.angular_velocity.z = 0.2 * std::cos(0.5 * t_s);
  m.angular_velocity_covariance = {1e-5, 0, 0, 0, 1e-5, 0, 0, 0, 1e-5};
  m.linear_acceleration.z = 9.80665;
  return m;
}

struct Drive {
  core::Vector x;
  std::uint64_t odom_used = 0, odom_late = 0;
};

/// 4 s of 50 Hz odometry and IMU; each odometry message arrives `skew_s` after the IMU message of its time; the
/// clock is the arrival time and ticks at 30 Hz.
Drive drive(double skew_s, bool wait) {
  XmlRpc::XmlRpcValue tree;
  tree["model"] = "3d";
  tree["initialization"]["mode"] = "pose";
  const char* keys[3] = {"name", "type", "topic"};
  const char* inputs[2][3] = {{"odom", "odometry", "wheel/odom"}, {"imu", "imu", "imu/data"}};
  tree["inputs"].setSize(2);
  for (int i = 0; i < 2; ++i) {
    for (int k = 0; k < 3; ++k) tree["inputs"][i][keys[k]] = inputs[i][k];
  }
  tree["inputs"][1]["use_yaw_rate"] = true;
  LocalizerCore core(loadLocalizerParams(tree, nullptr), std::make_shared<tf2::BufferCore>());
  core.setWaitForInputs(wait);
  std::vector<std::pair<double, int>> arrivals;  // (arrival time, message index: odom 2k, imu 2k+1)
  for (int k = 0; k < 200; ++k) {
    arrivals.emplace_back(1.0 + 0.02 * k + skew_s, 2 * k);
    arrivals.emplace_back(1.0 + 0.02 * k, 2 * k + 1);
  }
  std::stable_sort(arrivals.begin(), arrivals.end());
  double next_tick_s = 0.0;
  for (const auto& [arrival_s, i] : arrivals) {
    const double t_s = 1.0 + 0.02 * (i / 2);
    const double now_s = arrival_s;
    if (i % 2 == 0) core.addOdometry(0, odomAt(t_s), now_s);
    if (i % 2 == 1) core.addImu(1, imuAt(t_s), now_s);
    while (next_tick_s <= now_s) {
      core.update(next_tick_s);
      next_tick_s += 1.0 / 30.0;
    }
  }
  core.update(10.0);  // long after the last message: every input has stopped and nothing holds
  Drive r;
  core::Matrix P;
  EXPECT_TRUE(core.estimate(5.0, r.x, P));
  r.odom_used = core.filterStats(0).used;
  r.odom_late = core.filterStats(0).dropped_late;
  return r;
}

TEST(WaitForInputs, SkewedDeliveryGivesTheInOrderEstimate) {
  const Drive in_order = drive(0.0, true);
  const Drive skewed = drive(1.0, true);  // twice out_of_order_window
  EXPECT_EQ(in_order.odom_late, 0u);
  EXPECT_EQ(skewed.odom_late, 0u);
  EXPECT_EQ(skewed.odom_used, in_order.odom_used);
  EXPECT_LT((skewed.x - in_order.x).norm(), 1e-6) << skewed.x.transpose() << "\nvs\n" << in_order.x.transpose();

  const Drive eager = drive(1.0, false);  // up to the clock: the odometry arrives too late
  EXPECT_GT(eager.odom_late, 0u);
}

// A camera that sees no landmark sends empty arrays: each still shows how far that input has reached, so the
// fusion follows the odometry instead of waiting the watermark's patience (0.5 s of wall time) for the camera.
// Before, an empty array did not count: nothing was fused while the camera kept sending empty arrays.
TEST(WaitForInputs, EmptyDetectionArraysDoNotHoldTheFusionBack) {
  XmlRpc::XmlRpcValue tree;
  tree["model"] = "3d";
  tree["initialization"]["mode"] = "pose";
  tree["inputs"].setSize(2);
  tree["inputs"][0]["name"] = "odom";
  tree["inputs"][0]["type"] = "odometry";
  tree["inputs"][0]["topic"] = "wheel/odom";
  tree["inputs"][1]["name"] = "camera";
  tree["inputs"][1]["type"] = "camera_points";
  tree["inputs"][1]["topic"] = "camera/landmarks";
  tree["inputs"][1]["camera_info_topic"] = "camera/camera_info";
  LocalizerCore core(loadLocalizerParams(tree, nullptr), std::make_shared<tf2::BufferCore>());
  core.setWaitForInputs(true);
  for (int k = 0; k < 100; ++k) {  // 2 s of 50 Hz odometry and 10 Hz empty camera arrays, in far less wall time
    const double t_s = 1.0 + 0.02 * k;
    core.addOdometry(0, odomAt(t_s), t_s);
    if (k % 5 == 0) {
      ImagePointArray empty;
      empty.header.stamp.fromSec(t_s);
      empty.header.frame_id = "camera";
      core.addCameraPoints(1, empty, t_s);
    }
    core.update(t_s);
  }
  // Fused up to half a camera period after the newest empty array (2.8 s + 0.05 s): the odometry up to there.
  EXPECT_GE(core.filterStats(0).used, 90u);
}

}  // namespace
}  // namespace dkff_localization

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
