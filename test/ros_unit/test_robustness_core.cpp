// LocalizerCore without a roscore on the bad input the robustness rostests found it mishandling (issue 7):
// stamps far ahead of the clock, duplicated messages, and a map whose projection is unusable.
#include <gtest/gtest.h>

#include <GeographicLib/LocalCartesian.hpp>
#include <cmath>
#include <memory>
#include <string>

#include "dkff_localization/ros/localizer_core.h"

namespace dkff_localization {
namespace {

class RobustnessCoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    tree_["model"] = "3d";
    tree_["initialization"]["mode"] = "pose";
    tree_["inputs"].setSize(2);
    tree_["inputs"][0]["name"] = "gps", tree_["inputs"][0]["type"] = "gps",
    tree_["inputs"][0]["topic"] = "fix";
    tree_["inputs"][1]["name"] = "odom", tree_["inputs"][1]["type"] = "odometry";
    tree_["inputs"][1]["topic"] = "odom";
    tf_ = std::make_shared<tf2::BufferCore>();
    geometry_msgs::TransformStamped t;
    t.header.frame_id = "base_link";
    t.child_frame_id = "gps";
    t.transform.rotation.w = 1.0;
    tf_->setTransform(t, "test", true);
    core_ = std::make_unique<LocalizerCore>(
        loadLocalizerParams(tree_, nullptr), tf_,
        [this](LocalizerCore::LogLevel, const std::string& s) { log_ += s + "\n"; });
  }

  static nav_msgs::Odometry odom(double stamp_s, double speed_mps = 1.0) {
    nav_msgs::Odometry o;
    o.header.stamp.fromSec(stamp_s);
    o.header.frame_id = "odom";
    o.child_frame_id = "base_link";
    o.twist.twist.linear.x = speed_mps;
    o.twist.covariance[0] = o.twist.covariance[35] = 0.01;
    return o;
  }

  static sensor_msgs::NavSatFix fix(double stamp_s, double east_m) {
    GeographicLib::LocalCartesian lc(49.0, 8.4, 0.0);
    sensor_msgs::NavSatFix f;
    f.header.stamp.fromSec(stamp_s);
    f.header.frame_id = "gps";
    f.status.status = sensor_msgs::NavSatStatus::STATUS_FIX;
    lc.Reverse(east_m, 0.0, 0.0, f.latitude, f.longitude, f.altitude);
    f.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN;
    f.position_covariance = {0.04, 0, 0, 0, 0.04, 0, 0, 0, 0.09};
    return f;
  }

  static HdMap map(const std::string& projection, double latitude_deg) {
    HdMap m;
    m.header.frame_id = "map";
    m.projection = projection;
    m.origin_latitude = latitude_deg;
    m.origin_longitude = 8.4;
    return m;
  }

  /// Odometry at 50 Hz over [t0, t1), the clock equal to the stamps; everything fused up to t1.
  void drive(double t0_s, double t1_s) {
    for (int k = 0; t0_s + 0.02 * k < t1_s - 1e-9; ++k) {
      const double t = t0_s + 0.02 * k;
      core_->addOdometry(1, odom(t), t);
      core_->update(t);
    }
    core_->update(t1_s);
  }

  XmlRpc::XmlRpcValue tree_;
  std::shared_ptr<tf2::BufferCore> tf_;
  std::unique_ptr<LocalizerCore> core_;
  std::string log_;
};

TEST_F(RobustnessCoreTest, StampsFarAheadOfTheClockAreCountedAndNeverQueued) {
  drive(10.0, 11.0);
  ASSERT_TRUE(core_->initialized());
  const auto used = core_->filterStats(1).used;
  for (int k = 0; k < 5; ++k) core_->addOdometry(1, odom(11.0 + 1e5 + k), 11.0);
  EXPECT_EQ(core_->inputStats(1).invalid, 5u);
  EXPECT_EQ(core_->dkffStatistics().queued, 0u);  // nothing waits in the filter for a clock that never comes
  EXPECT_NE(log_.find("ahead of the clock"), std::string::npos);
  drive(11.0, 12.0);
  EXPECT_GE(core_->filterStats(1).used, used + 49u);
  // Slightly ahead (an unsynchronized sensor clock): accepted, fused once the clock reaches it.
  core_->addOdometry(1, odom(12.5), 12.0);
  EXPECT_EQ(core_->inputStats(1).invalid, 5u);
}

TEST_F(RobustnessCoreTest, DuplicatedStampsAreCountedOnceAndFusedOnce) {
  drive(10.0, 11.0);
  const auto used = core_->filterStats(1).used;
  core_->addOdometry(1, odom(11.0), 11.0);
  core_->addOdometry(1, odom(11.0), 11.0);  // the same message again
  core_->update(11.01);
  EXPECT_EQ(core_->inputStats(1).dropped_duplicate, 1u);
  EXPECT_EQ(core_->inputStats(1).invalid, 0u);
  EXPECT_EQ(core_->filterStats(1).used, used + 1);
  EXPECT_NE(log_.find("duplicate"), std::string::npos);
}

TEST_F(RobustnessCoreTest, ABagLoopRepeatsStampsWithoutThemCountingAsDuplicates) {
  drive(10.0, 11.0);
  core_->update(5.0);  // the clock jumps back: reset
  EXPECT_NE(log_.find("time jumped back"), std::string::npos);
  drive(10.0, 10.2);  // the same stamps again after the loop
  EXPECT_EQ(core_->inputStats(1).invalid, 0u);
}

TEST_F(RobustnessCoreTest, WarningsAboutLateMessagesAreThrottledThoughTheirStampsDiffer) {
  drive(10.0, 11.0);
  for (int k = 0; k < 50; ++k) core_->addOdometry(1, odom(5.0 + 0.02 * k), 11.0);  // 6 s late: dropped
  EXPECT_EQ(core_->filterStats(1).dropped_late, 50u);
  std::size_t lines = 0;
  for (std::size_t p = log_.find("dropped by the filter"); p != std::string::npos;
       p = log_.find("dropped by the filter", p + 1)) {
    ++lines;
  }
  EXPECT_EQ(lines, 1u);  // one per 5 s of ROS time, not one per message
}

TEST_F(RobustnessCoreTest, AMapWithAnUnusableProjectionKeepsTheOneInUse) {
  core_->setMap(map("local_cartesian", 49.0));
  for (int k = 0; k < 40; ++k) {  // pose mode starts at the first measurement; GPS then pulls it east
    const double t = 10.0 + 0.1 * k;
    core_->addGps(0, fix(t, 0.0), t);
    core_->update(t);
  }
  const auto used = core_->filterStats(0).used;
  ASSERT_GT(used, 30u);
  core_->setMap(map("mercator", std::nan("")));
  EXPECT_NE(log_.find("keeping the one in use"), std::string::npos);
  for (int k = 0; k < 10; ++k) {
    const double t = 14.0 + 0.1 * k;
    core_->addGps(0, fix(t, 0.0), t);
    core_->update(t);
  }
  EXPECT_EQ(core_->filterStats(0).used, used + 10);  // still converted and fused
  EXPECT_EQ(core_->inputStats(0).not_ready, 0u);
}

}  // namespace
}  // namespace dkff_localization

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
