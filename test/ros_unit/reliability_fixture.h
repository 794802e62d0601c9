// The LocalizerCore fixture of the reliability gtests (test_reliability.cpp, test_heading_loss.cpp): a vehicle on
// the plane driven with GPS, odometry, IMU and lidar landmarks, without a roscore.
#pragma once

#include <diagnostic_updater/DiagnosticStatusWrapper.h>
#include <gtest/gtest.h>

#include <GeographicLib/LocalCartesian.hpp>
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "dkff_localization/ros/diagnostics.h"
#include "dkff_localization/ros/localizer_core.h"

namespace dkff_localization {
namespace reliability_test {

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

  /// Drives `truth` over [t0, t1) with GPS (no lidar) and counts the estimates that are confidently wrong:
  /// off by more than 3 sigma + 0.5 m. worst_m: the largest error.
  int confidentlyWrongWhileDriving(Vehicle& truth, double t0_s, double t1_s, double* worst_m = nullptr) {
    int count = 0;
    double worst = 0.0;
    drive(truth, t0_s, t1_s, true, false, [&](double t) {
      double e = 0.0, sd = 0.0;
      error(t, truth, e, sd);
      if (e > 3.0 * sd + 0.5) ++count;
      worst = std::max(worst, e);
    });
    if (worst_m) *worst_m = worst;
    return count;
  }

  /// A silence of [30 s, 40 s): the vehicle slows from 10 to 6 m/s and turns by 1.5 rad (a corner) while
  /// the prediction keeps going straight at 10 m/s; the yaw stddev at 40 s, then straight on again.
  double silentCorner(Vehicle& truth) {
    truth.v = 6.0, truth.w = 0.15;
    for (double t = 30.0; t < 40.0; t += 0.02) truth.step(0.02), core_->update(t);
    core::Vector x;
    core::Matrix P;
    EXPECT_TRUE(core_->estimate(40.0, x, P));
    truth.w = 0.0;
    return std::sqrt(P(core_->stateIndex().yaw, core_->stateIndex().yaw));
  }

  /// Driving straight on over [40 s, 60 s) after a silent corner and its backlog: never confidently wrong, the
  /// heading declared lost and the filter re-initialized once from the GPS track (input 0).
  void expectLostHeadingRecoveredFromGps(Vehicle& truth) {
    truth.w = 0.0;
    double worst_m = 0.0;
    const int confidently_wrong = confidentlyWrongWhileDriving(truth, 40.0, 60.0, &worst_m);
    EXPECT_EQ(confidently_wrong, 0) << "worst " << worst_m << " m\n" << log_;
    EXPECT_NE(errors_.find("heading lost"), std::string::npos) << errors_;
    EXPECT_EQ(core_->inputStats(0).reinitializations, 1u) << log_;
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

}  // namespace reliability_test
}  // namespace dkff_localization
