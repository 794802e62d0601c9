// Message -> measurement converters: validation (NaN, covariance conventions, NO_FIX, frames, intrinsics),
// frames from TF, and candidate models for map_id 0.
#include <gtest/gtest.h>

#include <cmath>

#include "dkff_localization/ros/inputs.h"

namespace dkff_localization {
namespace {

using Status = Conversion::Status;

geometry_msgs::TransformStamped staticTf(const std::string& parent, const std::string& child, double x, double y,
                                         double z, double yaw = 0.0, double pitch = 0.0) {
  geometry_msgs::TransformStamped t;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.translation.x = x;
  t.transform.translation.y = y;
  t.transform.translation.z = z;
  const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw, core::Vector3::UnitZ()) *
                               Eigen::AngleAxisd(pitch, core::Vector3::UnitY());
  t.transform.rotation.w = q.w();
  t.transform.rotation.x = q.x();
  t.transform.rotation.y = q.y();
  t.transform.rotation.z = q.z();
  return t;
}

class InputsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    tf_.setTransform(staticTf("base_link", "gps", 1.0, 0.0, 1.8), "test", true);
    tf_.setTransform(staticTf("base_link", "imu_rotated", 0.0, 0.0, 0.3, M_PI_2), "test", true);
    tf_.setTransform(staticTf("base_link", "lidar", 1.2, 0.0, 1.9), "test", true);
    tf_.setTransform(staticTf("base_link", "odom_child", 0.0, 0.0, 0.0, M_PI_2), "test", true);
    geodetic_.configure({"utm", 49.0, 8.4, 0.0});
    ctx_.params = &params_;
    ctx_.tf = &tf_;
    ctx_.idx = core::StateIndex::filter3d();
    ctx_.geodetic = &geodetic_;
    state_ = core::Vector::Zero(ctx_.idx.size);
  }

  /// camera_optical, 1.5 m ahead and 1.4 m up: z forward, x right, y down = base rotated by Rz(-90) Rx(-90).
  void addCameraOpticalFrame() {
  geometry_msgs::TransformStamped t = staticTf("base_link", "camera_optical", 1.5, 0.0, 1.4);
  const Eigen::Quaterniond q(core::Matrix3((core::Matrix3() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished()));
  t.transform.rotation.w = q.w();
  t.transform.rotation.x = q.x();
  t.transform.rotation.y = q.y();
  t.transform.rotation.z = q.z();
  tf_.setTransform(t, "test", true);
  }

  sensor_msgs::NavSatFix fix() const {
    sensor_msgs::NavSatFix f;
    f.header.frame_id = "gps";
    f.header.stamp.fromSec(10.0);
    f.status.status = sensor_msgs::NavSatStatus::STATUS_FIX;
    f.latitude = 49.01;
    f.longitude = 8.42;
    f.altitude = 5.0;
    f.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN;
    f.position_covariance = {0.25, 0, 0, 0, 0.25, 0, 0, 0, 1.0};
    return f;
  }

  tf2::BufferCore tf_;
  GeodeticConverter geodetic_;
  InputParams params_;
  InputContext ctx_;
  core::Vector state_;
};

TEST_F(InputsTest, GpsFixInTheMapFrameWithLeverArm) {
  const Conversion c = convertGps(fix(), ctx_);
  ASSERT_EQ(c.status, Status::kOk) << c.problem;
  ASSERT_EQ(c.measurements.size(), 1u);
  const auto& m = c.measurements[0];
  EXPECT_NEAR(m.z(0), 1471.3335413370514, 1e-6);  // lanelet2 UtmProjector value
  EXPECT_NEAR(m.z(1), 1100.2766642877832, 1e-6);
  EXPECT_NEAR(m.z(2), 5.0, 1e-9);
  EXPECT_NEAR(m.R.trace(), 1.5, 1e-9);  // rotation by the meridian convergence keeps the trace
  // h(x) of the model at the origin with zero yaw is the lever arm.
  core::Vector h;
  core::Matrix H;
  ASSERT_TRUE(m.candidates[0]->evaluate(state_, ctx_.idx, h, H));
  EXPECT_NEAR((h - core::Vector3(1.0, 0.0, 1.8)).norm(), 0.0, 1e-9);
}

TEST_F(InputsTest, GpsRejectsBadFixes) {
  auto f = fix();
  f.status.status = sensor_msgs::NavSatStatus::STATUS_NO_FIX;
  EXPECT_EQ(convertGps(f, ctx_).status, Status::kInvalid);
  f = fix();
  f.latitude = std::nan("");
  EXPECT_EQ(convertGps(f, ctx_).status, Status::kInvalid);
  f = fix();
  f.header.frame_id = "";
  EXPECT_EQ(convertGps(f, ctx_).status, Status::kInvalid);
  f = fix();
  f.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_KNOWN;
  f.position_covariance = {1, 2, 0, 2, 1, 0, 0, 0, 1};  // not positive definite
  EXPECT_EQ(convertGps(f, ctx_).status, Status::kInvalid);
  f = fix();
  f.header.frame_id = "unknown_antenna";
  EXPECT_EQ(convertGps(f, ctx_).status, Status::kWaitForTransform);
  GeodeticConverter unconfigured;
  ctx_.geodetic = &unconfigured;
  EXPECT_EQ(convertGps(fix(), ctx_).status, Status::kNotReady);
}

TEST_F(InputsTest, GpsUnknownCovarianceUsesTheConfiguredVariance) {
  auto f = fix();
  f.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_UNKNOWN;
  params_.position_variance_m2 = 4.0;
  const Conversion c = convertGps(f, ctx_);
  ASSERT_EQ(c.status, Status::kOk);
  EXPECT_NEAR(c.measurements[0].R.trace(), 12.0, 1e-9);
}

TEST_F(InputsTest, OdometryTwistAndCovarianceConventions) {
  nav_msgs::Odometry o;
  o.header.stamp.fromSec(1.0);
  o.child_frame_id = "base_link";
  o.twist.twist.linear.x = 2.0;
  o.twist.twist.angular.z = 0.1;
  params_.use_lateral_velocity = true;
  Conversion c = convertOdometry(o, ctx_);  // all-zero covariance: configured defaults
  ASSERT_EQ(c.status, Status::kOk) << c.problem;
  const auto& m = c.measurements[0];
  EXPECT_NEAR((m.z - core::Vector3(2.0, 0.1, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.R(0, 0), params_.speed_variance);
  EXPECT_DOUBLE_EQ(m.R(1, 1), params_.yaw_rate_variance);
  EXPECT_DOUBLE_EQ(m.R(2, 2), params_.lateral_velocity_variance);

  o.twist.covariance[0] = -0.5;
  EXPECT_EQ(convertOdometry(o, ctx_).status, Status::kInvalid);
  o.twist.covariance[0] = 0.0;
  o.twist.twist.linear.x = INFINITY;
  EXPECT_EQ(convertOdometry(o, ctx_).status, Status::kInvalid);
}

TEST_F(InputsTest, OdometryInAnotherChildFrameIsRotatedIntoBaseLink) {
  nav_msgs::Odometry o;
  o.child_frame_id = "odom_child";  // x of odom_child = y of base_link
  o.twist.twist.linear.x = 1.5;
  params_.use_lateral_velocity = true;
  const Conversion c = convertOdometry(o, ctx_);
  ASSERT_EQ(c.status, Status::kOk) << c.problem;
  EXPECT_NEAR(c.measurements[0].z(0), 0.0, 1e-12);  // forward speed
  EXPECT_NEAR(c.measurements[0].z(2), 1.5, 1e-12);  // lateral speed
}

TEST_F(InputsTest, ImuRatesAreRotatedIntoBaseLink) {
  sensor_msgs::Imu imu;
  imu.header.frame_id = "imu_rotated";  // yawed by 90 deg: imu x = base y
  imu.angular_velocity.z = 0.2;
  imu.angular_velocity.x = -0.05;  // about imu x = about base y
  params_.use_yaw_rate = true;
  params_.use_pitch_rate = true;
  params_.use_longitudinal_accel = true;
  imu.linear_acceleration.y = 0.3;  // imu y = base -x
  imu.linear_acceleration.z = 9.8;
  const Conversion c = convertImu(imu, ctx_);
  ASSERT_EQ(c.status, Status::kOk) << c.problem;
  const auto& m = c.measurements[0];
  EXPECT_NEAR(m.z(0), 0.2, 1e-12);
  EXPECT_NEAR(m.z(1), -0.05, 1e-12);
  EXPECT_NEAR(m.z(2), -0.3, 1e-12);
  EXPECT_NEAR(m.R(2, 2), params_.accel_variance + params_.unmodelled_accel_variance, 1e-12);

  imu.angular_velocity_covariance[0] = -1.0;  // ROS: angular velocity not provided
  EXPECT_EQ(convertImu(imu, ctx_).status, Status::kInvalid);
  imu.angular_velocity_covariance[0] = 0.0;
  imu.header.frame_id = "";
  EXPECT_EQ(convertImu(imu, ctx_).status, Status::kInvalid);
  imu.header.frame_id = "imu_rotated";
  imu.angular_velocity.y = std::nan("");
  EXPECT_EQ(convertImu(imu, ctx_).status, Status::kInvalid);
}

TEST_F(InputsTest, ImuAttitudeGivesYawAndClimbAngle) {
  sensor_msgs::Imu imu;
  imu.header.frame_id = "base_link";
  // ROS pitch -0.1 (nose up) = climb angle +0.1; yaw 0.7.
  const Eigen::Quaterniond q = Eigen::AngleAxisd(0.7, core::Vector3::UnitZ()) *
                               Eigen::AngleAxisd(-0.1, core::Vector3::UnitY());
  imu.orientation.w = q.w();
  imu.orientation.x = q.x();
  imu.orientation.y = q.y();
  imu.orientation.z = q.z();
  double yaw = 0, alpha = 0;
  ASSERT_TRUE(imuAttitude(imu, ctx_, yaw, alpha, nullptr));
  EXPECT_NEAR(yaw, 0.7, 1e-12);
  EXPECT_NEAR(alpha, 0.1, 1e-12);
  imu.orientation_covariance[0] = -1.0;
  EXPECT_FALSE(imuAttitude(imu, ctx_, yaw, alpha, nullptr));
}

TEST_F(InputsTest, SteeringAndRoadHeightValidation) {
  SteeringAngle s;
  s.angle = 0.1;
  s.variance = 1e-4;
  EXPECT_EQ(convertSteering(s, ctx_).status, Status::kOk);
  s.variance = 0.0;
  EXPECT_EQ(convertSteering(s, ctx_).status, Status::kInvalid);
  s.variance = 1e-4;
  s.angle = std::nan("");
  EXPECT_EQ(convertSteering(s, ctx_).status, Status::kInvalid);

  RoadHeight r;
  r.header.frame_id = "base_link";
  r.distance = 20.0;
  r.height = 0.4;
  r.variance = 0.01;
  EXPECT_EQ(convertRoadHeight(r, ctx_).status, Status::kOk);
  r.distance = 0.0;
  EXPECT_EQ(convertRoadHeight(r, ctx_).status, Status::kInvalid);
  r.distance = 20.0;
  r.header.frame_id = "lidar";
  EXPECT_EQ(convertRoadHeight(r, ctx_).status, Status::kInvalid);
  ctx_.idx = core::StateIndex::filter2d();
  r.header.frame_id = "base_link";
  EXPECT_EQ(convertRoadHeight(r, ctx_).status, Status::kInvalid);
}

HdMap testMap() {
  HdMap map;
  map.header.frame_id = "map";
  for (int i = 0; i < 3; ++i) {
    MapLandmark l;
    l.id = 5001 + i;
    l.type = "traffic_sign";
    l.position.x = 10.0 + 20.0 * i;
    l.position.y = 4.0;
    l.position.z = 2.0;
    map.landmarks.push_back(l);
  }
  MapPolyline line;
  line.id = 1001;
  line.type = "line_thin";
  for (double x = 0.0; x <= 60.0; x += 10.0) {
    geometry_msgs::Point p;
    p.x = x;
    p.y = 1.75;
    line.points.push_back(p);
  }
  map.polylines.push_back(line);
  return map;
}

TEST_F(InputsTest, PointDetectionsWithAndWithoutMapId) {
  PointDetectionArray a;
  a.header.frame_id = "lidar";
  PointDetection d;
  d.map_id = 5001;
  d.position.x = 8.8;
  d.position.y = 4.0;
  d.position.z = 0.1;
  d.covariance = {0.01, 0, 0, 0, 0.01, 0, 0, 0, 0.01};
  a.detections.push_back(d);
  EXPECT_EQ(convertPointDetections(a, ctx_).status, Status::kNotReady);  // no map
  ctx_.map = std::make_shared<MapSnapshot>(testMap());
  EXPECT_EQ(convertPointDetections(a, ctx_).status, Status::kNotReady);  // no estimate
  ctx_.state = &state_;
  params_.max_range_m = 35.0;

  Conversion c = convertPointDetections(a, ctx_);
  ASSERT_EQ(c.status, Status::kOk);
  ASSERT_EQ(c.measurements.size(), 1u);
  EXPECT_EQ(c.measurements[0].candidates.size(), 1u);

  a.detections[0].map_id = 0;  // the two landmarks within 35 m of the lidar, nearest first
  c = convertPointDetections(a, ctx_);
  ASSERT_EQ(c.measurements.size(), 1u);
  ASSERT_EQ(c.measurements[0].candidates.size(), 2u);
  core::Vector h;
  core::Matrix H;
  ASSERT_TRUE(c.measurements[0].candidates[0]->evaluate(state_, ctx_.idx, h, H));
  EXPECT_NEAR((h - a.detections[0].position.x * core::Vector3::UnitX() - core::Vector3(0, 4.0, 0.1)).norm(), 0.0,
              1e-9);

  a.detections[0].map_id = 999;  // not in the map: this detection is dropped, counted
  a.detections.push_back(d);
  a.detections.back().covariance[0] = std::nan("");
  c = convertPointDetections(a, ctx_);
  EXPECT_EQ(c.status, Status::kOk);
  EXPECT_EQ(c.rejected_items, 2);
  EXPECT_TRUE(c.measurements.empty());
}

TEST_F(InputsTest, CameraInfoValidation) {
  sensor_msgs::CameraInfo info;
  info.width = 1280;
  info.height = 720;
  info.K = {1000, 0, 640, 0, 1000, 360, 0, 0, 1};
  info.P = {1000, 0, 640, 0, 0, 1000, 360, 0, 0, 0, 1, 0};
  info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::string problem;
  auto k = intrinsicsFromCameraInfo(info, &problem);
  ASSERT_TRUE(k.has_value()) << problem;
  EXPECT_DOUBLE_EQ(k->fx, 1000.0);
  EXPECT_DOUBLE_EQ(k->cy, 360.0);
  EXPECT_EQ(k->width, 1280);
  info.P[0] = 0.0;  // zero focal length
  EXPECT_FALSE(intrinsicsFromCameraInfo(info, &problem).has_value());
  EXPECT_NE(problem.find("focal"), std::string::npos);
}

TEST_F(InputsTest, CameraLinesNeedCameraInfoAndGiveOneCandidatePerMapId) {
  addCameraOpticalFrame();
  ctx_.map = std::make_shared<MapSnapshot>(testMap());
  ctx_.state = &state_;
  ImageLineArray a;
  a.header.frame_id = "camera_optical";
  ImageLine l;
  l.map_id = 1001;
  l.rho = 100.0;
  l.gamma = 0.5;
  l.covariance = {4.0, 0, 0, 1e-4};
  a.lines.push_back(l);
  EXPECT_EQ(convertCameraLines(a, ctx_).status, Status::kNotReady);  // no CameraInfo yet
  ctx_.intrinsics = core::PinholeIntrinsics{1000, 1000, 640, 360, 1280, 720};
  Conversion c = convertCameraLines(a, ctx_);
  ASSERT_EQ(c.status, Status::kOk) << c.problem;
  ASSERT_EQ(c.measurements.size(), 1u);
  EXPECT_EQ(c.measurements[0].candidates.size(), 1u);
  a.lines[0].rho = -100.0;  // the same line as (100, 0.5 + pi): normalized, not rejected
  a.lines[0].gamma = 0.5 - M_PI;
  c = convertCameraLines(a, ctx_);
  ASSERT_EQ(c.measurements.size(), 1u);
  EXPECT_NEAR(c.measurements[0].z(0), 100.0, 1e-12);
  EXPECT_NEAR(c.measurements[0].z(1), 0.5, 1e-12);
  a.lines[0].gamma = std::nan("");
  c = convertCameraLines(a, ctx_);
  EXPECT_EQ(c.rejected_items, 1);
  EXPECT_TRUE(c.measurements.empty());
}

TEST_F(InputsTest, CoincidentPolylinesAreOneCameraLineCandidate) {
  addCameraOpticalFrame();
  ctx_.intrinsics = core::PinholeIntrinsics{1000, 1000, 640, 360, 1280, 720};
  ctx_.state = &state_;
  // 1001 and a second linestring on the same paint 2 mm beside it (two lanelets' bounds); then the second one
  // 0.3 m away, a line of its own.
  for (double offset : {0.002, 0.3}) {
    HdMap map = testMap();
    MapPolyline twin = map.polylines[0];
    twin.id = 1002;
    for (auto& pt : twin.points) pt.y += offset;
    map.polylines.push_back(twin);
    ctx_.map = std::make_shared<MapSnapshot>(map);
    ImageLineArray a;
    a.header.frame_id = "camera_optical";
    ImageLine l;
    l.map_id = 1001;  // first: the image line 1001 predicts, and its endpoints, as the detection
    l.covariance = {4.0, 0, 0, 1e-4};
    l.endpoints = {300.0, 700.0, 560.0, 420.0};
    a.lines.push_back(l);
    Conversion c = convertCameraLines(a, ctx_);
    ASSERT_EQ(c.measurements.size(), 1u) << c.problem;
    core::Vector h;
    core::Matrix H;
    ASSERT_TRUE(c.measurements[0].candidates[0]->evaluate(state_, ctx_.idx, h, H));
    a.lines[0].map_id = 0;
    a.lines[0].rho = h(0);
    a.lines[0].gamma = h(1);
    c = convertCameraLines(a, ctx_);
    ASSERT_EQ(c.measurements.size(), 1u) << c.problem;
    EXPECT_EQ(c.measurements[0].candidates.size(), offset < 0.01 ? 1u : 2u) << "offset " << offset;
  }
}

}  // namespace
}  // namespace dkff_localization

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
