// LocalizerCore on the ways an independent probe lost the estimate or the machine (docs/ROBUSTNESS.md): map
// associations after a total outage, pose requests with absurd stamps, positions and covariances, duplicated
// messages, huge arrays, frame ids that defeat the warning throttle, and re-initialization from GPS.
#include <diagnostic_updater/DiagnosticStatusWrapper.h>
#include <gtest/gtest.h>

#include <GeographicLib/LocalCartesian.hpp>
#include <cmath>
#include <memory>
#include <random>
#include <string>

#include "dkff_localization/ros/diagnostics.h"
#include "dkff_localization/ros/localizer_core.h"

namespace dkff_localization {
namespace {

constexpr double kGpsHeightM = 1.5;  ///< antenna above base_link

/// A vehicle on the plane: constant speed and yaw rate between changes.
struct Vehicle {
  double x = 0.0, y = 0.0, yaw = 0.0, v = 10.0, w = 0.0;
  void step(double dt) {
    x += v * dt * std::cos(yaw + 0.5 * w * dt);
    y += v * dt * std::sin(yaw + 0.5 * w * dt);
    yaw += w * dt;
  }
};

class ReliabilityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    tree_["model"] = "3d";
    tree_["initialization"]["mode"] = "pose";
    tree_["gps_origin"]["projection"] = "local_cartesian";
    tree_["gps_origin"]["latitude"] = 49.0;
    tree_["gps_origin"]["longitude"] = 8.4;
    tree_["inputs"].setSize(4);
    auto input = [this](int i, const std::string& name, const std::string& type) {
      tree_["inputs"][i]["name"] = name, tree_["inputs"][i]["type"] = type, tree_["inputs"][i]["topic"] = name;
    };
    input(0, "gps", "gps");
    input(1, "odom", "odometry");
    input(2, "imu", "imu");
    input(3, "lidar", "points3d");
    tf_ = std::make_shared<tf2::BufferCore>();
    for (const char* child : {"gps", "imu", "lidar"}) {
      geometry_msgs::TransformStamped t;
      t.header.frame_id = "base_link";
      t.child_frame_id = child;
      t.transform.translation.z = std::string(child) == "gps" ? kGpsHeightM : 0.0;
      t.transform.rotation.w = 1.0;
      tf_->setTransform(t, "test", true);
    }
  }

  void makeCore() {
    core_ = std::make_unique<LocalizerCore>(loadLocalizerParams(tree_, nullptr), tf_,
                                            [this](LocalizerCore::LogLevel level, const std::string& s) {
                                              log_ += s + "\n";
                                              if (level == LocalizerCore::LogLevel::kError) errors_ += s + "\n";
                                            });
  }

  /// Landmarks every `spacing` m along y = +-6 m, alternating sides (a road with sparse signs and poles).
  void setLandmarkMap(double spacing_m) {
    HdMap m;
    m.header.frame_id = "map";
    m.projection = "local_cartesian";
    m.origin_latitude = 49.0, m.origin_longitude = 8.4;
    int id = 1;
    for (double x = -200.0; x < 3000.0; x += spacing_m, ++id) {
      MapLandmark l;
      l.id = id;
      l.type = "pole";
      l.position.x = x, l.position.y = id % 2 ? 6.0 : -6.0, l.position.z = 2.0;
      m.landmarks.push_back(l);
      landmarks_.push_back(l.position);
    }
    core_->setMap(m);
  }

  bool setPose(double t_s, double x, double y, double yaw, double stddev_m, std::string* problem = nullptr) {
    geometry_msgs::PoseWithCovarianceStamped p;
    p.header.frame_id = "map";
    p.header.stamp.fromSec(t_s);
    p.pose.pose.position.x = x, p.pose.pose.position.y = y;
    p.pose.pose.orientation.z = std::sin(yaw / 2), p.pose.pose.orientation.w = std::cos(yaw / 2);
    p.pose.covariance[0] = p.pose.covariance[7] = stddev_m * stddev_m;
    p.pose.covariance[14] = 0.01, p.pose.covariance[21] = p.pose.covariance[28] = 1e-4;
    p.pose.covariance[35] = 1e-3;
    std::string ignored;
    return core_->setPose(p, problem ? problem : &ignored);
  }

  sensor_msgs::NavSatFix fix(double t_s, const Vehicle& v) const {
    GeographicLib::LocalCartesian lc(49.0, 8.4, 0.0);
    sensor_msgs::NavSatFix f;
    f.header.stamp.fromSec(t_s);
    f.header.frame_id = "gps";
    f.status.status = sensor_msgs::NavSatStatus::STATUS_FIX;
    lc.Reverse(v.x, v.y, kGpsHeightM, f.latitude, f.longitude, f.altitude);
    f.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN;
    f.position_covariance = {0.09, 0, 0, 0, 0.09, 0, 0, 0, 0.25};
    return f;
  }
  static nav_msgs::Odometry odom(double t_s, const Vehicle& v) {
    nav_msgs::Odometry o;
    o.header.stamp.fromSec(t_s);
    o.header.frame_id = "odom", o.child_frame_id = "base_link";
    o.twist.twist.linear.x = v.v, o.twist.twist.angular.z = v.w;
    o.twist.covariance[0] = o.twist.covariance[35] = 0.01;
    return o;
  }
  sensor_msgs::Imu imu(double t_s, const Vehicle& v, const std::string& frame = "imu") const {
    sensor_msgs::Imu m;
    m.header.stamp.fromSec(t_s);
    m.header.frame_id = frame;
    m.orientation.z = std::sin(v.yaw / 2), m.orientation.w = std::cos(v.yaw / 2);
    m.orientation_covariance[0] = -1.0;
    if (imu_orientation_) m.orientation_covariance = {1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4};
    m.angular_velocity.z = v.w;
    m.angular_velocity_covariance = {1e-5, 0, 0, 0, 1e-5, 0, 0, 0, 1e-5};
    m.linear_acceleration.z = 9.80665;
    return m;
  }
  /// The landmarks within 40 m in front of the vehicle, in base_link (= lidar), map_id 0.
  PointDetectionArray detections(double t_s, const Vehicle& v) const {
    PointDetectionArray a;
    a.header.stamp.fromSec(t_s);
    a.header.frame_id = "lidar";
    const double c = std::cos(v.yaw), s = std::sin(v.yaw);
    for (const auto& p : landmarks_) {
      const double dx = p.x - v.x, dy = p.y - v.y;
      const double fx = c * dx + s * dy, fy = -s * dx + c * dy;
      if (fx < 2.0 || std::hypot(fx, fy) > 40.0) continue;
      PointDetection d;
      d.position.x = fx, d.position.y = fy, d.position.z = p.z;
      d.covariance = {0.04, 0, 0, 0, 0.04, 0, 0, 0, 0.04};
      a.detections.push_back(d);
    }
    return a;
  }

  /// Drives `truth` over [t0, t1) at 50 Hz: odometry and IMU at 50 Hz, GPS and lidar at 10 Hz (each when
  /// enabled), the clock at the stamps. `each` runs after every update.
  template <class Each>
  void drive(Vehicle& truth, double t0_s, double t1_s, bool gps, bool lidar, Each each) {
    for (int k = 0; t0_s + 0.02 * k < t1_s - 1e-9; ++k) {
      const double t = t0_s + 0.02 * k;
      truth.step(0.02);
      core_->addOdometry(1, odom(t, truth), t);
      core_->addImu(2, imu(t, truth), t);
      if (k % 5 == 0 && gps) core_->addGps(0, fix(t, truth), t);
      if (k % 5 == 0 && lidar) core_->addPointDetections(3, detections(t, truth), t);
      core_->update(t);
      each(t);
    }
  }
  void drive(Vehicle& truth, double t0_s, double t1_s, bool gps = true, bool lidar = true) {
    drive(truth, t0_s, t1_s, gps, lidar, [](double) {});
  }

  /// A core (with the landmark map if asked), started at the origin at 10 s and driven straight to until_s.
  Vehicle start(double until_s, bool with_map) {
    makeCore();
    if (with_map) setLandmarkMap(35.0);
    Vehicle truth;
    EXPECT_TRUE(setPose(10.0, 0.0, 0.0, 0.0, 0.5));
    drive(truth, 10.0, until_s);
    return truth;
  }

  /// Horizontal error [m] and horizontal position stddev [m] at t_s.
  void error(double t_s, const Vehicle& truth, double& error_m, double& stddev_m) const {
    core::Vector x;
    core::Matrix P;
    ASSERT_TRUE(core_->estimate(t_s, x, P));
    const auto& idx = core_->stateIndex();
    error_m = std::hypot(x(idx.x) - truth.x, x(idx.y) - truth.y);
    stddev_m = std::sqrt(P(idx.x, idx.x) + P(idx.y, idx.y));
  }

  XmlRpc::XmlRpcValue tree_;
  std::shared_ptr<tf2::BufferCore> tf_;
  std::unique_ptr<LocalizerCore> core_;
  std::vector<geometry_msgs::Point> landmarks_;
  std::string log_, errors_;
  bool imu_orientation_ = false;  ///< the IMU messages carry the true orientation
};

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
    // The silence: the vehicle slows from 10 to 6 m/s and turns by 1.5 rad (a corner), the prediction keeps
    // going straight at 10 m/s.
    truth.v = 6.0, truth.w = 0.15;
    for (double t = 30.0; t < 40.0; t += 0.02) truth.step(0.02), core_->update(t);
    core::Vector x;
    core::Matrix P;
    ASSERT_TRUE(core_->estimate(40.0, x, P));
    EXPECT_GT(std::sqrt(P(core_->stateIndex().yaw, core_->stateIndex().yaw)), 1.0);  // the heading is unknown
    truth.w = 0.0;
    int confidently_wrong = 0;
    double worst_m = 0.0;
    drive(truth, 40.0, 70.0, true, false, [&](double t) {
      double e = 0.0, sd = 0.0;
      error(t, truth, e, sd);
      if (e > 3.0 * sd + 0.5) ++confidently_wrong;
      worst_m = std::max(worst_m, e);
    });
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
  truth.w = 0.0;
  int confidently_wrong = 0;
  double worst_m = 0.0;
  drive(truth, 40.0, 60.0, true, false, [&](double t) {
    double e = 0.0, sd = 0.0;
    error(t, truth, e, sd);
    if (e > 3.0 * sd + 0.5) ++confidently_wrong;
    worst_m = std::max(worst_m, e);
  });
  EXPECT_EQ(confidently_wrong, 0) << "worst " << worst_m << " m\n" << log_;
  EXPECT_NE(errors_.find("heading lost"), std::string::npos) << errors_;
  EXPECT_EQ(core_->inputStats(0).reinitializations, 1u) << log_;
  double e = 0.0, sd = 0.0;
  error(60.0, truth, e, sd);
  EXPECT_LT(e, 1.0);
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
  truth.w = 0.0;
  int confidently_wrong = 0;
  double worst_m = 0.0;
  drive(truth, 40.0, 60.0, true, false, [&](double t) {
    double e = 0.0, sd = 0.0;
    error(t, truth, e, sd);
    if (e > 3.0 * sd + 0.5) ++confidently_wrong;
    worst_m = std::max(worst_m, e);
  });
  EXPECT_EQ(confidently_wrong, 0) << "worst " << worst_m << " m\n" << log_;
  EXPECT_NE(errors_.find("heading lost"), std::string::npos) << errors_;
  EXPECT_EQ(core_->inputStats(0).reinitializations, 1u) << log_;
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
  truth.v = 6.0, truth.w = 0.15;
  for (double t = 30.0; t < 40.0; t += 0.02) truth.step(0.02), core_->update(t);
  core::Vector x;
  core::Matrix P;
  ASSERT_TRUE(core_->estimate(40.0, x, P));
  ASSERT_GT(std::sqrt(P(core_->stateIndex().yaw, core_->stateIndex().yaw)), 1.0);
  truth.w = 0.0;
  drive(truth, 40.0, 40.02, false, false);  // one IMU and one odometry message, no GPS
  EXPECT_EQ(core_->inputStats(2).reinitializations, 1u) << log_;
  EXPECT_EQ(core_->inputStats(1).waiting, 1u) << log_;  // the odometry before it waited, not the later ones
  ASSERT_TRUE(core_->estimate(40.02, x, P));
  EXPECT_LT(std::abs(core::wrapAngle(x(core_->stateIndex().yaw) - truth.yaw)), 0.05);
  EXPECT_LT(std::sqrt(P(core_->stateIndex().yaw, core_->stateIndex().yaw)), 0.05);
  double e = 0.0, sd = 0.0;
  error(40.02, truth, e, sd);
  EXPECT_GT(sd, 10.0);  // the position is as unknown as before
  int confidently_wrong = 0;
  drive(truth, 40.02, 60.0, true, false, [&](double t) {
    error(t, truth, e, sd);
    if (e > 3.0 * sd + 0.5) ++confidently_wrong;
  });
  EXPECT_EQ(confidently_wrong, 0) << log_;
  EXPECT_LT(e, 1.0);
  EXPECT_EQ(core_->inputStats(0).reinitializations, 0u) << log_;  // no GPS track was needed
  EXPECT_EQ(core_->inputStats(1).waiting, 1u) << log_;
  EXPECT_NE(errors_.find("heading lost"), std::string::npos) << errors_;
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
