// LocalizerCore after a total outage (docs/ROBUSTNESS.md, guarantee 21, the multi-host link cut): the heading is
// lost, measurements wait, and the filter is re-initialized from the GPS track or a direct heading measurement.
#include <algorithm>
#include <chrono>
#include <thread>
#include <utility>
#include <vector>

#include "reliability_fixture.h"

namespace dkff_localization {
namespace {
using reliability_test::ReliabilityTest;
using reliability_test::Vehicle;

// The multi-host link cut: after 10 s without any input the yaw stddev is many radians. With GPS, odometry and
// IMU only (no map feature to blame), the first fixes after the cut explained the position offset through the
// prediction's position-yaw correlation and collapsed the yaw variance around the predicted (wrong) heading:
// the estimate drove off with a tight covariance and GPS was gated. With the heading declared lost, GPS waits
// for a track driven since the cut and re-initializes the filter from it.
TEST_F(ReliabilityTest, AfterATotalOutageWithATurnTheLostHeadingIsReinitializedFromGps) {
  for (const bool guard : {true, false}) {
    SCOPED_TRACE(guard ? "max_heading_stddev 0.5 rad" : "max_heading_stddev 0 (never)");
    tree_["inputs"].setSize(3);  // GPS, odometry, IMU
    tree_["robustness"]["max_heading_stddev"] = guard ? 0.5 : 0.0;
    log_.clear(), errors_.clear();
    Vehicle truth = start(30.0, false);
    EXPECT_GT(silentCorner(truth), 1.0);  // the heading is unknown
    double worst_m = 0.0;
    const int confidently_wrong = confidentlyWrongWhileDriving(truth, 40.0, 70.0, &worst_m);
    double e = 0.0, sd = 0.0;
    error(70.0, truth, e, sd);
    if (!guard) {  // what the guard prevents: confidently wrong for most of the 30 s after the cut
      EXPECT_GT(confidently_wrong, 200) << "worst " << worst_m << " m";
      continue;
    }
    EXPECT_EQ(confidently_wrong, 0) << "worst " << worst_m << " m\n" << log_;
    EXPECT_LT(e, 1.0);
    EXPECT_EQ(core_->inputStats(0).reinitializations, 1u) << log_;
    EXPECT_GT(core_->inputStats(0).waiting, 0u);  // the fixes before the track was long enough waited
    // The track needed only the heading's accuracy (initialization.yaw_stddev 0.1 rad from 0.3 m fixes at
    // 6 m/s: 6 fixes, 3 m), not heading_distance (15 m: 25 fixes).
    EXPECT_LT(core_->inputStats(0).waiting, 12u);
    EXPECT_NE(errors_.find("heading lost"), std::string::npos) << errors_;
    EXPECT_GT(core_->filterStats(0).used, 200u) << log_;  // GPS fused again after the re-initialization
  }
}

// The live link cut (multihost_link_cut): when the link comes back, TCP delivers what the sockets held (here
// the first second of the cut's odometry and IMU) and what the publishers' queues kept (the last 0.3 s) in one
// burst, connection after connection, and the GPS connection's backlog comes later (here never). Judged by "nothing newer received", the
// hole in the streams was no silence (the burst's newest stamps were ahead of the filter time), the heading
// was not declared lost and the odometry and IMU after the hole were fused (the demo drive so replayed,
// `scripts/link_cut_replay --backlog 1 --late-topics ...`: 526-572 of 572 estimates after the cut
// confidently wrong, up to 117 m off). The hole itself is the silence: the heading is lost and re-initialized
// from the GPS track.
TEST_F(ReliabilityTest, TheHoleInABacklogDeliveredAfterALinkCutIsASilence) {
  tree_["inputs"].setSize(3);  // GPS, odometry, IMU
  Vehicle truth = start(30.0, false);
  truth.v = 6.0, truth.w = 0.15;
  std::vector<std::pair<double, Vehicle>> held;
  for (int k = 0; k < 500; ++k) {
    const double t = 30.0 + 0.02 * k;
    truth.step(0.02);
    if (t < 31.0 || t >= 39.7) held.emplace_back(t, truth);
  }
  // One connection's backlog after the other's: the IMU's from before the hole comes after the loss was seen
  // in the odometry's, and must not end it.
  for (const auto& [t, v] : held) core_->addOdometry(1, odom(t, v), 40.0);
  for (const auto& [t, v] : held) core_->addImu(2, imu(t, v), 40.0);
  core_->update(40.0);
  EXPECT_EQ(core_->inputStats(1).waiting, 15u);  // the 15 messages after the hole wait, the odometry's ...
  EXPECT_EQ(core_->inputStats(2).waiting, 15u);  // ... and the IMU's, after the IMU's older ones were fused
  expectLostHeadingRecoveredFromGps(truth);
  double e = 0.0, sd = 0.0;
  error(60.0, truth, e, sd);
  EXPECT_LT(e, 1.0);
}

// The live link cut with the node's watermark (wait_for_inputs under sim time): while every input is silent
// the fusion is released up to the clock, and the backlog TCP delivers when the link is back, seconds older
// than that, is dropped as late before its conversion (counted). Fused, a 10 s backlog kept the node's one
// callback thread busy for 2.2 s without output, and a GPS backlog fused without the odometry's was 1.4 m off
// with a 0.13 m stddev (multihost_link_cut, 25 Dec). The backlog's GPS fixes and yaw rates still make the
// track: the heading is re-initialized from the cut's last 15 m at the first fix after the backlog, not after
// another 0.6-1.1 s of driving. Connection after connection, GPS last.
TEST_F(ReliabilityTest, ALinkCutBacklogIsDroppedAsLateAndItsFixesMakeTheTrack) {
  tree_["inputs"].setSize(3);  // GPS, odometry, IMU
  Vehicle truth = start(30.0, false);
  core_->setWaitForInputs(true);
  drive(truth, 30.0, 30.5, true, false);
  std::this_thread::sleep_for(std::chrono::milliseconds(600));  // past the watermark's patience (wall time)
  truth.v = 6.0, truth.w = 0.15;
  std::vector<std::pair<double, Vehicle>> held;
  for (int k = 0; k < 500; ++k) {  // the cut: the vehicle turns by 1.5 rad, the clock ticks, nothing arrives
    const double t = 30.5 + 0.02 * k;
    if (k == 350) truth.w = 0.0;  // straight for its last 3 s
    truth.step(0.02);
    held.emplace_back(t, truth);
    core_->update(t);
  }
  const double now_s = 40.5;
  // The odometry's publisher queue kept its last 0.3 s only: the IMU's messages from before those, inside the
  // hole the odometry's revealed, come after it and must wait too.
  for (const auto& [t, v] : held) {
    if (t < 39.0 || t >= 40.2) core_->addOdometry(1, odom(t, v), now_s);
  }
  for (const auto& [t, v] : held) core_->addImu(2, imu(t, v), now_s);
  for (std::size_t k = 0; k < held.size(); k += 5) core_->addGps(0, fix(held[k].first, held[k].second), now_s);
  core_->update(now_s);
  // Released up to the last tick (40.48 s): everything more than 0.5 s before it is late.
  // (The stamps' nanoseconds decide the one at 39.98 s.)
  const auto late = static_cast<double>(std::count_if(
      held.begin(), held.end(), [&](const auto& h) { return h.first < held.back().first - 0.5; }));
  EXPECT_GT(late, 470.0);
  EXPECT_NEAR(static_cast<double>(core_->inputStats(2).dropped_late), late, 1.0);
  EXPECT_EQ(core_->filterStatus(ros::Time(now_s)).filters[2].dropped_late, core_->inputStats(2).dropped_late);
  EXPECT_EQ(core_->inputStats(0).reinitializations, 1u) << log_;
  EXPECT_LE(core_->inputStats(0).waiting, 1u) << log_;  // the track was there: no fix waited for more
  EXPECT_NE(errors_.find("heading lost"), std::string::npos) << errors_;
  double e = 0.0, sd = 0.0;
  error(now_s, truth, e, sd);
  EXPECT_LT(e, 1.0);
  double worst_m = 0.0;
  EXPECT_EQ(confidentlyWrongWhileDriving(truth, now_s, 60.0, &worst_m), 0) << "worst " << worst_m << " m\n" << log_;
}

// The live link cut, run 2 of 25 Dec: the steering input's socket held its whole cut, and its backlog filled
// the hole in the stamps, so the heading was not declared lost and GPS was fused through the position-yaw
// correlation of a 10 s prediction. A steering angle says nothing about the heading: its stamps are no end
// of a silence.
TEST_F(ReliabilityTest, AStreamOfSteeringAnglesIsNoEndOfTheSilence) {
  tree_["inputs"][3]["name"] = "steering", tree_["inputs"][3]["type"] = "steering";
  tree_["inputs"][3]["topic"] = "steering";
  Vehicle truth = start(30.0, false);
  truth.v = 6.0, truth.w = 0.15;
  std::vector<std::pair<double, Vehicle>> held;
  for (int k = 0; k < 500; ++k) held.emplace_back(30.0 + 0.02 * k, truth), truth.step(0.02);
  for (const auto& [t, v] : held) {
    SteeringAngle a;
    a.header.stamp.fromSec(t);
    a.header.frame_id = "base_link";
    a.angle = std::atan(v.w * 2.7 / v.v), a.variance = 1e-4;
    core_->addSteering(3, a, 40.0);
  }
  core_->update(40.0);
  expectLostHeadingRecoveredFromGps(truth);
}

// A direct heading measurement (here an IMU fusing its orientation's yaw; heading_loss.cpp asks the model, not
// the input type) re-initializes a lost heading at once, without a GPS track; the position keeps its predicted
// stddev (no linear update through the meaningless position-yaw correlation: fused, the yaw moved the position
// tens of metres with a tight covariance, 402 of 1000 samples more than 3 sigma + 0.5 m off, until the GPS
// re-initialization 8 s later) and GPS brings it back.
TEST_F(ReliabilityTest, ADirectHeadingMeasurementReinitializesTheLostHeading) {
  tree_["inputs"].setSize(3);  // GPS, odometry, IMU with its orientation
  tree_["inputs"][2]["use_orientation_yaw"] = true;
  imu_orientation_ = true;
  Vehicle truth = start(30.0, false);
  ASSERT_GT(silentCorner(truth), 1.0);
  core::Vector x;
  core::Matrix P;
  drive(truth, 40.0, 40.02, false, false);  // one IMU and one odometry message, no GPS
  EXPECT_EQ(core_->inputStats(2).reinitializations, 1u) << log_;
  EXPECT_EQ(core_->inputStats(1).waiting, 1u) << log_;  // the odometry before it waited, not the later ones
  ASSERT_TRUE(core_->estimate(40.02, x, P));
  EXPECT_LT(std::abs(core::wrapAngle(x(core_->stateIndex().yaw) - truth.yaw)), 0.05);
  EXPECT_LT(std::sqrt(P(core_->stateIndex().yaw, core_->stateIndex().yaw)), 0.05);
  double e = 0.0, sd = 0.0;
  error(40.02, truth, e, sd);
  EXPECT_GT(sd, 10.0);  // the position is as unknown as before
  EXPECT_EQ(confidentlyWrongWhileDriving(truth, 40.02, 60.0), 0) << log_;
  error(60.0, truth, e, sd);
  EXPECT_LT(e, 1.0);
  EXPECT_EQ(core_->inputStats(0).reinitializations, 0u) << log_;  // no GPS track was needed
  EXPECT_EQ(core_->inputStats(1).waiting, 1u) << log_;
  EXPECT_NE(errors_.find("heading lost"), std::string::npos) << errors_;
}

}  // namespace
}  // namespace dkff_localization

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
