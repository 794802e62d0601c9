// LocalizerCore on the ways an independent probe lost the estimate or the machine (docs/ROBUSTNESS.md): map
// associations after a total outage, pose requests with absurd stamps, positions and covariances, duplicated
// messages, huge arrays, frame ids that defeat the warning throttle, and re-initialization from GPS.
#include "reliability_fixture.h"

namespace dkff_localization {
namespace {
using reliability_test::ReliabilityTest;
using reliability_test::Vehicle;

// Bug 1: after 10 s of total silence the position stddev is tens of metres; landmarks associated by nearest
// neighbour then pulled the estimate onto a wrong pose with a tight covariance, and GPS was gated from then on.
TEST_F(ReliabilityTest, AfterATotalOutageLandmarksWaitUntilGpsMadeTheEstimatePreciseEnough) {
  Vehicle truth = start(30.0, true);
  double e = 0.0, sd = 0.0;
  error(30.0, truth, e, sd);
  ASSERT_LT(e, 1.0);
  // 10 s with every input silent while the vehicle slows down and turns: the prediction keeps 10 m/s.
  truth.v = 6.0, truth.w = 0.05;
  for (double t = 30.0; t < 40.0; t += 0.02) truth.step(0.02), core_->update(t);
  error(40.0, truth, e, sd);
  EXPECT_GT(sd, 10.0);  // the outage left a position stddev far beyond the landmark spacing
  const auto waiting_before = core_->inputStats(3).waiting;
  int confidently_wrong = 0;
  drive(truth, 40.0, 80.0, true, true, [&](double t) {
    double err = 0.0, sdev = 0.0;
    error(t, truth, err, sdev);
    if (err > 3.0 * sdev + 0.5) ++confidently_wrong;
  });
  EXPECT_EQ(confidently_wrong, 0) << log_;
  error(80.0, truth, e, sd);
  EXPECT_LT(e, 1.0);
  EXPECT_GT(core_->inputStats(3).waiting, waiting_before);           // the landmarks waited ...
  EXPECT_GT(core_->filterStats(3).used, 100u)  // ... and were fused again afterwards
      << "gated " << core_->filterStats(3).rejected_gate << ", invalid " << core_->filterStats(3).rejected_invalid
      << " + " << core_->inputStats(3).invalid << ", waiting " << core_->inputStats(3).waiting << ", not ready "
      << core_->inputStats(3).not_ready << "\n" << log_;
  EXPECT_EQ(core_->filterStatus(ros::Time(80.0)).filters[3].waiting, core_->inputStats(3).waiting);
}

// Bug 2: a pose stamped far in the future held every later measurement back as late; one from long ago
// predicted over measurements that were gone.
TEST_F(ReliabilityTest, PoseRequestsWithStampsFarFromTheClockAreRefused) {
  makeCore();
  Vehicle truth;
  ASSERT_TRUE(setPose(1000.0, 0.0, 0.0, 0.0, 0.5));
  drive(truth, 1000.0, 1002.0);
  std::string problem;
  for (double ahead_s : {100.0, 1e6}) {
    EXPECT_FALSE(setPose(1002.0 + ahead_s, truth.x, truth.y, 0.0, 0.5, &problem));
    EXPECT_NE(problem.find("ahead of the clock"), std::string::npos) << problem;
  }
  EXPECT_FALSE(setPose(1002.0 - 500.0, truth.x, truth.y, 0.0, 0.5, &problem));
  EXPECT_NE(problem.find("older than the clock"), std::string::npos) << problem;
  const auto used = core_->filterStats(1).used;
  drive(truth, 1002.0, 1003.0);
  EXPECT_GE(core_->filterStats(1).used, used + 49u);  // the refused requests changed nothing
  EXPECT_EQ(core_->filterStats(1).dropped_late, 0u);
  EXPECT_TRUE(setPose(0.0, truth.x, truth.y, 0.0, 0.5, &problem)) << problem;  // stamp 0: now
  EXPECT_TRUE(setPose(1002.9, truth.x, truth.y, 0.0, 0.5, &problem)) << problem;  // inside the window
}

// Bugs 3 and 4: positions and covariances no input could ever bring back.
TEST_F(ReliabilityTest, AbsurdPosesAndCovariancesAreRefusedWithAReason) {
  Vehicle truth = start(11.0, false);
  std::string problem;
  for (double x : {1e300, 1e7, -2e6}) {
    EXPECT_FALSE(setPose(0.0, x, 0.0, 0.0, 0.5, &problem)) << x;
    EXPECT_NE(problem.find("from the map origin"), std::string::npos) << problem;
  }
  for (double stddev : {1e150, 1e3, std::nan("")}) {
    EXPECT_FALSE(setPose(0.0, truth.x, truth.y, 0.0, stddev, &problem)) << stddev;
    EXPECT_FALSE(problem.empty());
  }
  geometry_msgs::PoseWithCovarianceStamped p;
  p.header.frame_id = "map";
  p.pose.pose.orientation.w = 1.0;
  p.pose.covariance[0] = p.pose.covariance[7] = 1.0;
  p.pose.covariance[1] = p.pose.covariance[6] = 2.0;  // not positive definite
  EXPECT_FALSE(core_->setPose(p, &problem));
  p.pose.covariance[1] = p.pose.covariance[6] = 0.0;
  p.pose.covariance[35] = 100.0;  // a yaw stddev of 10 rad
  EXPECT_FALSE(core_->setPose(p, &problem));
  EXPECT_NE(problem.find("yaw stddev"), std::string::npos) << problem;
  EXPECT_TRUE(setPose(0.0, 5e5, 0.0, 0.0, 50.0, &problem)) << problem;  // far but within the bounds
}

// Bug 5: the TF error text names the frame, so frame ids that differ per message made a warning each and a
// throttle key each, never freed.
TEST_F(ReliabilityTest, RandomFrameIdsWarnOncePerPeriodWithFixedMemory) {
  makeCore();
  Vehicle truth;
  ASSERT_TRUE(setPose(10.0, 0.0, 0.0, 0.0, 0.5));
  std::mt19937 rng(3);
  for (int k = 0; k < 1000; ++k) {
    const double t = 10.0 + 0.001 * k;
    core_->addImu(2, imu(t, truth, "frame_" + std::to_string(rng()) + std::string(2000, 'x')), t);
    core_->update(t);
  }
  core_->update(11.5);  // the last ones have waited transform_timeout too
  std::size_t lines = 0;
  const std::string text = "transform unavailable";
  for (auto p = log_.find(text); p != std::string::npos; p = log_.find(text, p + 1)) {
    ++lines;
  }
  EXPECT_EQ(lines, 1u);
  EXPECT_EQ(core_->inputStats(2).invalid, 1000u);  // every one counted
}

// Bug 6: only the last 16 stamps were remembered, so a replayed buffer was fused a second time.
TEST_F(ReliabilityTest, DuplicatesAreDroppedAndCountedOverTheWholeWindow) {
  Vehicle truth = start(12.0, false);
  const auto used_imu = core_->filterStats(2).used, used_odom = core_->filterStats(1).used;
  // The last 0.4 s of IMU and odometry messages (20 each), sent again 20 times.
  Vehicle replay = truth;
  for (int r = 0; r < 20; ++r) {
    for (int k = 0; k < 20; ++k) {
      const double t = 12.0 - 0.02 * (k + 1);
      sensor_msgs::Imu m = imu(t, replay);
      m.header.seq = 1000 * r + k;  // a publisher numbers every message it sends, a re-sent one too
      core_->addImu(2, m, 12.0);
      core_->addOdometry(1, odom(t, replay), 12.0);
    }
    core_->update(12.0);
  }
  EXPECT_EQ(core_->inputStats(2).dropped_duplicate, 400u);
  EXPECT_EQ(core_->inputStats(1).dropped_duplicate, 400u);
  EXPECT_EQ(core_->filterStats(2).used, used_imu);
  EXPECT_EQ(core_->filterStats(1).used, used_odom);
  EXPECT_EQ(core_->filterStatus(ros::Time(12.0)).filters[2].dropped_duplicate, 400u);
  // A different message with a stamp already seen is no duplicate.
  Vehicle turning = truth;
  turning.w = 0.1;
  core_->addImu(2, imu(11.98, turning), 12.0);
  EXPECT_EQ(core_->inputStats(2).dropped_duplicate, 400u);
}

// Bug 7: a 100k-detection array blocked the callback for over a second and kept a gigabyte.
TEST_F(ReliabilityTest, ArraysBeyondTheBoundAreDroppedWholeAndCounted) {
  tree_["robustness"]["max_array_size"] = 500;
  Vehicle truth = start(11.0, true);
  PointDetectionArray huge = detections(11.0, truth);
  huge.detections.resize(100000, huge.detections.front());
  const auto used = core_->filterStats(3).used;
  core_->addPointDetections(3, huge, 11.0);
  EXPECT_EQ(core_->inputStats(3).too_large, 1u);
  EXPECT_EQ(core_->inputStats(3).invalid, 1u);
  EXPECT_NE(log_.find("max_array_size"), std::string::npos);
  core_->update(11.0);
  EXPECT_EQ(core_->filterStats(3).used, used);
  PointDetectionArray fits = detections(11.01, truth);
  ASSERT_GT(fits.detections.size(), 0u);
  core_->addPointDetections(3, fits, 11.01);
  EXPECT_EQ(core_->inputStats(3).too_large, 1u);
}

// Weaker finding: a world frame as the sensor frame made the vehicle's position a lever arm.
TEST_F(ReliabilityTest, WorldFramesAreRefusedAsSensorFrames) {
  makeCore();
  Vehicle truth;
  ASSERT_TRUE(setPose(10.0, 0.0, 0.0, 0.0, 0.5));
  for (const char* frame : {"map", "/odom"}) {
    core_->addImu(2, imu(10.1, truth, frame), 10.1);
    EXPECT_NE(core_->inputStats(2).last_problem.find("world frame"), std::string::npos);
  }
  EXPECT_EQ(core_->inputStats(2).invalid, 2u);
}

// Weaker finding: a republished map whose origin differs by float noise reset the filter.
TEST_F(ReliabilityTest, AnOriginDifferingByFloatNoiseIsTheSameOrigin) {
  start(11.0, true);
  HdMap m;
  m.header.frame_id = "map";
  m.projection = "local_cartesian";
  m.origin_latitude = 49.0 + 1e-12, m.origin_longitude = 8.4 - 1e-12;
  core_->setMap(m);
  EXPECT_TRUE(core_->initialized());
  EXPECT_EQ(log_.find("reset"), std::string::npos);
}

// Weaker finding: the output extrapolated far beyond the newest measurement without a word.
TEST_F(ReliabilityTest, ExtrapolationBeyondTheNewestMeasurementIsAWarning) {
  start(11.0, false);
  diagnostic_updater::DiagnosticStatusWrapper ok, late;
  fillFilterDiagnostics(*core_, 11.0, ok);
  EXPECT_EQ(ok.level, diagnostic_msgs::DiagnosticStatus::OK) << ok.message;
  fillFilterDiagnostics(*core_, 111.0, late);
  EXPECT_EQ(late.level, diagnostic_msgs::DiagnosticStatus::WARN);
  EXPECT_NE(late.message.find("extrapolated"), std::string::npos);
}

// "Never lost for good": forced 50 m / 90 deg off with a tight covariance, GPS is gated; the filter
// re-initializes from the GPS track, with an ERROR, and is back within 15 s of driving.
TEST_F(ReliabilityTest, AnEstimateInconsistentWithAConsistentGpsTrackIsReinitialized) {
  makeCore();
  Vehicle truth;
  truth.w = 0.02;  // a gentle curve
  ASSERT_TRUE(setPose(10.0, 0.0, 0.0, 0.0, 0.5));
  drive(truth, 10.0, 20.0, true, false);
  ASSERT_TRUE(setPose(20.0, truth.x + 50.0, truth.y, truth.yaw + M_PI / 2, 0.3));
  double recovered_s = -1.0;
  drive(truth, 20.0, 35.0, true, false, [&](double t) {
    double e = 0.0, sd = 0.0;
    error(t, truth, e, sd);
    if (recovered_s < 0.0 && core_->reinitializations() > 0 && e < 2.0) recovered_s = t;
  });
  ASSERT_GT(recovered_s, 0.0) << log_;
  EXPECT_LT(recovered_s - 20.0, 15.0);
  EXPECT_EQ(core_->reinitializations(), 1u);
  EXPECT_EQ(core_->filterStatus(ros::Time(35.0)).filters[0].reinitializations, 1u);
  EXPECT_NE(errors_.find("re-initializing from input 'gps'"), std::string::npos);
  double e = 0.0, sd = 0.0;
  error(35.0, truth, e, sd);
  EXPECT_LT(e, 1.0);
  core::Vector x;
  core::Matrix P;
  ASSERT_TRUE(core_->estimate(35.0, x, P));
  EXPECT_NEAR(core::wrapAngle(x(core_->stateIndex().yaw) - truth.yaw), 0.0, 0.05);
  diagnostic_updater::DiagnosticStatusWrapper stat;
  fillFilterDiagnostics(*core_, core_->lastReinitializationS() + 1.0, stat);
  EXPECT_EQ(stat.level, diagnostic_msgs::DiagnosticStatus::ERROR);
}

// The same with GPS noise and a consistent estimate: no re-initialization ever.
TEST_F(ReliabilityTest, AConsistentEstimateIsNeverReinitialized) {
  makeCore();
  Vehicle truth;
  truth.w = 0.03;
  ASSERT_TRUE(setPose(10.0, 0.0, 0.0, 0.0, 0.5));
  drive(truth, 10.0, 70.0, true, false);
  EXPECT_EQ(core_->reinitializations(), 0u);
  EXPECT_EQ(errors_, "");
}

}  // namespace
}  // namespace dkff_localization

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
