// LocalizerCore driven with messages, without a roscore: initialization, each input moving the estimate the
// way it should, time jumps, missing transforms, and bad input never producing NaN or touching other filters.
#include <gtest/gtest.h>

#include <GeographicLib/LocalCartesian.hpp>

#include <cmath>
#include <memory>

#include "dkff_localization/core/measurements/camera_line.h"
#include "dkff_localization/ros/localizer_core.h"

namespace dkff_localization {
namespace {

XmlRpc::XmlRpcValue input(const std::string& name, const std::string& type, const std::string& topic) {
  XmlRpc::XmlRpcValue v;
  v["name"] = name;
  v["type"] = type;
  v["topic"] = topic;
  return v;
}

geometry_msgs::TransformStamped staticTf(const std::string& parent, const std::string& child, const core::Vector3& t,
                                         const core::Matrix3& R = core::Matrix3::Identity()) {
  geometry_msgs::TransformStamped m;
  m.header.frame_id = parent;
  m.child_frame_id = child;
  m.transform.translation.x = t.x();
  m.transform.translation.y = t.y();
  m.transform.translation.z = t.z();
  const Eigen::Quaterniond q(R);
  m.transform.rotation.w = q.w();
  m.transform.rotation.x = q.x();
  m.transform.rotation.y = q.y();
  m.transform.rotation.z = q.z();
  return m;
}

const core::Vector3 kGpsLever(1.0, 0.0, 1.8);
const core::Vector3 kCameraPosition(1.5, 0.0, 1.4);

class LocalizerCoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    tree_["model"] = "3d";
    tree_["gps_origin"]["projection"] = "local_cartesian";
    tree_["gps_origin"]["latitude"] = 49.0;
    tree_["gps_origin"]["longitude"] = 8.4;
    tree_["inputs"].setSize(4);
    tree_["inputs"][0] = input("gps", "gps", "gps/fix");
    tree_["inputs"][1] = input("odom", "odometry", "wheel/odom");
    tree_["inputs"][1]["use_lateral_velocity"] = true;
    tree_["inputs"][2] = input("imu", "imu", "imu/data");
    tree_["inputs"][3] = input("lines", "camera_lines", "camera/lane_lines");
    tree_["inputs"][3]["camera_info_topic"] = "camera/camera_info";
    tf_ = std::make_shared<tf2::BufferCore>();
    tf_->setTransform(staticTf("base_link", "gps", kGpsLever), "test", true);
    tf_->setTransform(staticTf("base_link", "imu", core::Vector3(0, 0, 0.3)), "test", true);
    core::Matrix3 R_base_optical;
    R_base_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    tf_->setTransform(staticTf("base_link", "camera_optical", kCameraPosition, R_base_optical), "test", true);
  }

  void makeCore() {
    core_ = std::make_unique<LocalizerCore>(loadLocalizerParams(tree_, nullptr), tf_,
                                            [this](LocalizerCore::LogLevel, const std::string& text) {
                                              log_ += text + "\n";
                                            });
  }

  sensor_msgs::NavSatFix fixAt(double t_s, const core::Vector3& antenna_map_m) const {
    GeographicLib::LocalCartesian lc(49.0, 8.4, 0.0);
    sensor_msgs::NavSatFix f;
    f.header.stamp.fromSec(t_s);
    f.header.frame_id = "gps";
    f.status.status = sensor_msgs::NavSatStatus::STATUS_FIX;
    lc.Reverse(antenna_map_m.x(), antenna_map_m.y(), antenna_map_m.z(), f.latitude, f.longitude, f.altitude);
    f.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN;
    f.position_covariance = {0.04, 0, 0, 0, 0.04, 0, 0, 0, 0.09};
    return f;
  }

  static nav_msgs::Odometry odomMsg(double t_s, double speed_mps, double yaw_rate_radps = 0.0) {
    nav_msgs::Odometry o;
    o.header.stamp.fromSec(t_s);
    o.header.frame_id = "odom";
    o.child_frame_id = "base_link";
    o.twist.twist.linear.x = speed_mps;
    o.twist.twist.angular.z = yaw_rate_radps;
    o.twist.covariance[0] = o.twist.covariance[7] = 0.01;
    o.twist.covariance[35] = 0.01;
    return o;
  }

  static sensor_msgs::Imu imuMsg(double t_s, double yaw_rate_radps) {
    sensor_msgs::Imu m;
    m.header.stamp.fromSec(t_s);
    m.header.frame_id = "imu";
    m.orientation_covariance[0] = -1.0;
    m.angular_velocity.z = yaw_rate_radps;
    m.angular_velocity_covariance = {1e-5, 0, 0, 0, 1e-5, 0, 0, 0, 1e-5};
    m.linear_acceleration.z = 9.80665;
    return m;
  }

  void setPose(double t_s, double x, double y, double yaw, double stddev_m = 1.0) {
    geometry_msgs::PoseWithCovarianceStamped p;
    p.header.frame_id = "map";
    p.header.stamp.fromSec(t_s);
    p.pose.pose.position.x = x;
    p.pose.pose.position.y = y;
    p.pose.pose.orientation.z = std::sin(yaw / 2);
    p.pose.pose.orientation.w = std::cos(yaw / 2);
    p.pose.covariance[0] = p.pose.covariance[7] = stddev_m * stddev_m;
    p.pose.covariance[14] = 0.01;
    p.pose.covariance[21] = p.pose.covariance[28] = 1e-4;
    p.pose.covariance[35] = 1e-4;
    std::string problem;
    ASSERT_TRUE(core_->setPose(p, &problem)) << problem;
  }

  core::Vector state(double t_s) const {
    core::Vector x;
    core::Matrix P;
    EXPECT_TRUE(core_->estimate(t_s, x, P));
    EXPECT_TRUE(x.allFinite() && P.allFinite());
    return x;
  }

  XmlRpc::XmlRpcValue tree_;
  std::shared_ptr<tf2::BufferCore> tf_;
  std::unique_ptr<LocalizerCore> core_;
  std::string log_;
  const core::StateIndex idx_ = core::StateIndex::filter3d();
};

TEST_F(LocalizerCoreTest, GpsTrackInitializesWithTheHeadingOfMotion) {
  makeCore();
  const double yaw = 0.8, speed = 5.0;
  for (int k = 0; k < 60 && !core_->initialized(); ++k) {
    const double t = 100.0 + 0.1 * k;
    const core::Vector3 base(speed * 0.1 * k * std::cos(yaw), speed * 0.1 * k * std::sin(yaw), 0.0);
    const core::Vector3 antenna = base + Eigen::AngleAxisd(yaw, core::Vector3::UnitZ()) * kGpsLever;
    core_->addGps(0, fixAt(t, antenna), t);
    core_->update(t);
  }
  ASSERT_TRUE(core_->initialized()) << log_;
  const core::Vector x = state(core_->inputStats(0).last_stamp_s);
  EXPECT_NEAR(x(idx_.yaw), yaw, 0.05);
  const double travelled = std::hypot(x(idx_.x), x(idx_.y));
  EXPECT_NEAR(std::atan2(x(idx_.y), x(idx_.x)), yaw, 0.05);
  EXPECT_GT(travelled, 15.0 - 0.6);  // heading_distance default: 15 m of track
  EXPECT_NEAR(std::hypot(x(idx_.vx), x(idx_.vy)), speed, 0.5);
}

TEST_F(LocalizerCoreTest, GpsTrackInACurveUsesTheYawRate) {
  // A 25 m radius circle at 5 m/s (0.2 rad/s): the 15 m track turns by 0.6 rad; its chord direction is the
  // heading at the middle, 0.3 rad behind. The IMU's yaw rate carries it to the end.
  makeCore();
  const double radius = 25.0, speed = 5.0, w = speed / radius;
  double t = 100.0;
  for (int k = 0; k < 600 && !core_->initialized(); ++k, t += 0.01) {
    core_->addImu(2, imuMsg(t, w), t);
    if (k % 10 == 0) {
      const double yaw = w * (t - 100.0);
      const core::Vector3 base(radius * std::sin(yaw), radius * (1.0 - std::cos(yaw)), 0.0);
      core_->addGps(0, fixAt(t, base + Eigen::AngleAxisd(yaw, core::Vector3::UnitZ()) * kGpsLever), t);
    }
    core_->update(t);
  }
  ASSERT_TRUE(core_->initialized()) << log_;
  core::Vector x;
  core::Matrix P;
  ASSERT_TRUE(core_->estimate(core_->inputStats(0).last_stamp_s, x, P));
  const double true_yaw = w * (core_->inputStats(0).last_stamp_s - 100.0);
  EXPECT_GT(true_yaw, 0.5);
  EXPECT_NEAR(x(idx_.yaw), true_yaw, 0.05);
  EXPECT_LT(std::sqrt(P(idx_.yaw, idx_.yaw)), 0.1);
}

TEST_F(LocalizerCoreTest, AGpsFixPullsThePosition) {
  tree_["initialization"]["mode"] = "pose";
  makeCore();
  setPose(10.0, 0.0, 0.0, 0.0);
  const core::Vector3 base_true(2.0, -1.5, 0.0);
  for (int k = 1; k <= 20; ++k) {
    const double t = 10.0 + 0.1 * k;
    core_->addGps(0, fixAt(t, base_true + kGpsLever), t);
    core_->addOdometry(1, odomMsg(t, 0.0), t);
    core_->update(t);
  }
  const core::Vector x = state(12.0);
  EXPECT_NEAR(x(idx_.x), base_true.x(), 0.15);
  EXPECT_NEAR(x(idx_.y), base_true.y(), 0.15);
  EXPECT_GT(core_->filterStats(0).used, 15u);
}

TEST_F(LocalizerCoreTest, AYawRateTurnsTheHeading) {
  tree_["initialization"]["mode"] = "pose";
  makeCore();
  setPose(10.0, 0.0, 0.0, 0.0);
  for (int k = 1; k <= 200; ++k) {  // 2 s at 100 Hz, 0.3 rad/s
    const double t = 10.0 + 0.01 * k;
    core_->addImu(2, imuMsg(t, 0.3), t);
    if (k % 2 == 0) core_->addOdometry(1, odomMsg(t, 2.0, 0.3), t);
    core_->update(t);
  }
  const core::Vector x = state(12.0);
  EXPECT_NEAR(x(idx_.yaw), 0.6, 0.03);
  EXPECT_NEAR(x(idx_.yaw_rate), 0.3, 0.02);
}

TEST_F(LocalizerCoreTest, ALaneLineCorrectsTheLateralOffset) {
  tree_["initialization"]["mode"] = "pose";
  makeCore();
  // Two lane lines along x at y = +-1.75 m; the vehicle drives along y = 0, the estimate starts 0.6 m off and
  // 0.02 rad off in yaw. The lines pass through the principal point (rho = 0): both (rho, gamma) forms of the
  // same line are sent, and the yaw error makes the rho residual matter.
  HdMap map;
  map.header.frame_id = "map";
  for (int side = 0; side < 2; ++side) {
    MapPolyline pl;
    pl.id = 1001 + side;
    pl.type = "line_thin";
    for (double x = -10.0; x <= 200.0; x += 10.0) {
      geometry_msgs::Point p;
      p.x = x;
      p.y = side == 0 ? 1.75 : -1.75;
      pl.points.push_back(p);
    }
    map.polylines.push_back(pl);
  }
  core_->setMap(map);
  sensor_msgs::CameraInfo info;
  info.width = 1280;
  info.height = 720;
  info.K = {1000, 0, 640, 0, 1000, 360, 0, 0, 1};
  info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.P = {1000, 0, 640, 0, 0, 1000, 360, 0, 0, 0, 1, 0};
  core_->addCameraInfo(3, info);
  setPose(10.0, 0.0, 0.6, 0.02, 1.0);

  core::Matrix3 R_base_optical;
  R_base_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  core::Isometry3 base_T_optical = core::Isometry3::Identity();
  base_T_optical.linear() = R_base_optical;
  base_T_optical.translation() = kCameraPosition;
  auto cam = std::make_shared<core::CameraProjection>(core::PinholeIntrinsics{1000, 1000, 640, 360, 1280, 720},
                                                      base_T_optical);
  const double speed = 5.0;
  for (int k = 1; k <= 30; ++k) {  // 3 s at 10 Hz
    const double t = 10.0 + 0.1 * k;
    core::Vector truth = core::Vector::Zero(idx_.size);
    truth(idx_.x) = speed * (t - 10.0);
    truth(idx_.vx) = speed;
    ImageLineArray lines;
    lines.header.stamp.fromSec(t);
    lines.header.frame_id = "camera_optical";
    for (int side = 0; side < 2; ++side) {
      const double y = side == 0 ? 1.75 : -1.75;
      const core::Vector3 a(truth(idx_.x) + 6.0, y, 0.0), b(truth(idx_.x) + 20.0, y, 0.0);
      core::CameraLine model(cam, a, b);
      core::Vector h;
      core::Matrix H;
      ASSERT_TRUE(model.evaluate(truth, idx_, h, H));
      ImageLine l;
      l.map_id = side == 0 ? 1001 : 0;  // one by id, one associated by the localizer
      l.rho = h(0);
      l.gamma = k % 2 ? h(1) : core::wrapAngle(h(1) + M_PI);  // both forms of the same line (rho ~ 0)
      l.covariance = {4.0, 0, 0, 1e-5};
      // The detected segment's endpoints (they choose the polyline segment).
      const core::ProjectionMatrix pm = cam->projection(truth, idx_);
      core::Vector2 ua, ub;
      ASSERT_TRUE(cam->projectPoint(pm, a, ua) && cam->projectPoint(pm, b, ub));
      l.endpoints = {ua.x(), ua.y(), ub.x(), ub.y()};
      lines.lines.push_back(l);
    }
    core_->addCameraLines(3, lines, t);
    core_->addOdometry(1, odomMsg(t, speed), t);
    core_->update(t);
  }
  const core::Vector x = state(13.0);
  EXPECT_NEAR(x(idx_.y), 0.0, 0.1) << log_;
  EXPECT_NEAR(x(idx_.yaw), 0.0, 0.005);
  EXPECT_GT(core_->filterStats(3).used, 30u);
}

TEST_F(LocalizerCoreTest, AJumpBackInTimeResets) {
  tree_["initialization"]["mode"] = "pose";
  makeCore();
  core_->addOdometry(1, odomMsg(50.0, 1.0), 50.0);
  core_->update(50.0);
  ASSERT_TRUE(core_->initialized());
  core_->update(40.0);  // bag loop
  EXPECT_FALSE(core_->initialized());
  EXPECT_NE(log_.find("time jumped back"), std::string::npos);
  core_->addOdometry(1, odomMsg(40.1, 1.0), 40.1);  // pose mode: starts again
  core_->update(40.1);
  EXPECT_TRUE(core_->initialized());
}

TEST_F(LocalizerCoreTest, BadMessagesAreCountedWarnedAndNeverTouchTheEstimateOrOtherFilters) {
  tree_["initialization"]["mode"] = "pose";
  makeCore();
  setPose(10.0, 0.0, 0.0, 0.0);
  for (int k = 1; k <= 50; ++k) {
    const double t = 10.0 + 0.02 * k;
    core_->addOdometry(1, odomMsg(t, 1.0), t);
    auto bad_imu = imuMsg(t, std::nan(""));
    core_->addImu(2, bad_imu, t);
    auto bad_fix = fixAt(t, core::Vector3::Zero());
    bad_fix.status.status = sensor_msgs::NavSatStatus::STATUS_NO_FIX;
    core_->addGps(0, bad_fix, t);
    auto inf_odom = odomMsg(t, INFINITY);
    inf_odom.header.stamp.fromSec(t + 0.001);
    core_->addOdometry(1, inf_odom, t);
    core_->update(t);
  }
  const core::Vector x = state(11.0);
  EXPECT_NEAR(x(idx_.x), 1.0, 0.1);                 // driven by the good odometry only
  EXPECT_EQ(core_->inputStats(2).invalid, 50u);     // every NaN IMU message
  EXPECT_EQ(core_->inputStats(0).invalid, 50u);     // every NO_FIX
  EXPECT_EQ(core_->inputStats(1).invalid, 50u);     // every Inf odometry
  EXPECT_GE(core_->filterStats(1).used, 49u);       // the good odometry is unaffected
  EXPECT_NE(log_.find("input 'imu' (imu/data): message rejected: angular_velocity not finite"), std::string::npos);
  // Throttled: one warning per input and problem per 5 s, not one per message.
  std::size_t count = 0;
  for (std::size_t p = log_.find("angular_velocity not finite"); p != std::string::npos;
       p = log_.find("angular_velocity not finite", p + 1)) {
    ++count;
  }
  EXPECT_EQ(count, 1u);
}

TEST_F(LocalizerCoreTest, AMissingTransformDelaysThenDrops) {
  tree_["initialization"]["mode"] = "pose";
  tree_["inputs"][2]["queue_size"] = 10;
  makeCore();
  setPose(10.0, 0.0, 0.0, 0.0);
  auto m = imuMsg(10.1, 0.1);
  m.header.frame_id = "imu_late";
  core_->addImu(2, m, 10.1);  // no transform yet: waits
  core_->update(10.15);
  EXPECT_EQ(core_->inputStats(2).invalid, 0u);
  EXPECT_EQ(core_->inputStats(2).delayed, 1u);
  tf_->setTransform(staticTf("base_link", "imu_late", core::Vector3::Zero()), "test", true);
  core_->update(10.2);  // the transform came within transform_timeout: used
  EXPECT_EQ(core_->filterStats(2).used, 1u);

  m.header.frame_id = "imu_never";
  m.header.stamp.fromSec(10.3);
  core_->addImu(2, m, 10.3);
  core_->update(10.4);
  core_->update(10.6);  // past transform_timeout (0.2 s): dropped with a warning
  EXPECT_EQ(core_->inputStats(2).invalid, 1u);
  EXPECT_NE(log_.find("transform unavailable"), std::string::npos);
}

TEST_F(LocalizerCoreTest, SetPoseTakesTheCovarianceAndRejectsOtherFrames) {
  tree_["initialization"]["mode"] = "pose";
  makeCore();
  setPose(5.0, 3.0, 4.0, 1.0, 2.0);
  core::Vector x;
  core::Matrix P;
  ASSERT_TRUE(core_->estimate(5.0, x, P));
  EXPECT_NEAR(x(idx_.x), 3.0, 1e-12);
  EXPECT_NEAR(x(idx_.yaw), 1.0, 1e-12);
  EXPECT_NEAR(P(idx_.x, idx_.x), 4.0, 1e-12);
  EXPECT_NEAR(P(idx_.yaw, idx_.yaw), 1e-4, 1e-12);
  geometry_msgs::PoseWithCovarianceStamped p;
  p.header.frame_id = "odom";
  p.pose.pose.orientation.w = 1.0;
  std::string problem;
  EXPECT_FALSE(core_->setPose(p, &problem));
  EXPECT_NE(problem.find("odom"), std::string::npos);
  core_->reset("test");
  EXPECT_FALSE(core_->initialized());
}

}  // namespace
}  // namespace dkff_localization

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
