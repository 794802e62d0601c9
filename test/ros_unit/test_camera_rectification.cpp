// Camera inputs with `rectified: false`: detections in the raw image of a plumb_bob camera with real distortion
// are mapped into the rectified image (points, lines, their covariances) before fusion.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include <cmath>

#include "dkff_localization/ros/camera_rectification.h"
#include "dkff_localization/ros/inputs.h"

namespace dkff_localization {
namespace {

sensor_msgs::CameraInfo plumbBob() {
  sensor_msgs::CameraInfo info;
  info.width = 1280;
  info.height = 720;
  info.distortion_model = "plumb_bob";
  info.D = {-0.28, 0.09, 0.0008, -0.0005, 0.0};  // barrel distortion of a wide automotive lens
  info.K = {800, 0, 640.3, 0, 805, 360.7, 0, 0, 1};
  info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.P = {760, 0, 632.0, 0, 0, 760, 355.0, 0, 0, 0, 1, 0};
  return info;
}

/// The raw pixel of a rectified pixel: its ray through P, distorted and projected with K, D.
cv::Point2d distort(const sensor_msgs::CameraInfo& info, const cv::Point2d& rect) {
  const double x = (rect.x - info.P[2]) / info.P[0], y = (rect.y - info.P[6]) / info.P[5];
  std::vector<cv::Point3d> ray{{x, y, 1.0}};
  std::vector<cv::Point2d> raw;
  const cv::Matx33d K(info.K.data());
  cv::projectPoints(ray, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, info.D, raw);
  return raw[0];
}

void hesse(const cv::Point2d& a, const cv::Point2d& b, const cv::Point2d& pp, double& rho, double& gamma) {
  cv::Point2d d = (b - a) * (1.0 / cv::norm(b - a));
  cv::Point2d n(-d.y, d.x);
  rho = n.dot(a - pp);
  if (rho < 0) {
    n = -n;
    rho = -rho;
  }
  gamma = std::atan2(n.y, n.x);
}

TEST(CameraRectification, PointsMoveToTheirRectifiedPixelWithTheCovariance) {
  const auto info = plumbBob();
  std::string problem;
  auto model = rawCameraModel(info, &problem);
  ASSERT_TRUE(model) << problem;
  for (const cv::Point2d rect : {cv::Point2d(100, 650), cv::Point2d(632, 355), cv::Point2d(1100, 200)}) {
    const cv::Point2d raw = distort(info, rect);
    core::Vector2 uv(raw.x, raw.y);
    Eigen::Matrix2d R = Eigen::Matrix2d::Identity();
    ASSERT_TRUE(rectifyImagePoint(*model, uv, R));
    EXPECT_NEAR(uv.x(), rect.x, 1e-2);
    EXPECT_NEAR(uv.y(), rect.y, 1e-2);
    // The covariance follows the local scale of the undistortion: near the corners barrel distortion
    // compresses the raw image, so a 1 px raw error is more than 1 px rectified.
    EXPECT_GT(R.determinant(), 0.0);
    EXPECT_NEAR(R(0, 1), R(1, 0), 1e-12);
    if (rect.x == 100) {
      EXPECT_GT(R.trace(), 2.2);
    }
  }
  core::Vector2 bad(std::nan(""), 3.0);
  Eigen::Matrix2d R = Eigen::Matrix2d::Identity();
  EXPECT_FALSE(rectifyImagePoint(*model, bad, R));
}

TEST(CameraRectification, LinesThroughRawEndpointsBecomeTheRectifiedLine) {
  const auto info = plumbBob();
  std::string problem;
  auto model = rawCameraModel(info, &problem);
  ASSERT_TRUE(model) << problem;
  const cv::Point2d A(200, 700), B(520, 420);  // a lane marking segment in the rectified image
  const cv::Point2d a = distort(info, A), b = distort(info, B);
  ImageLine line;
  hesse(a, b, cv::Point2d(info.K[2], info.K[5]), line.rho, line.gamma);
  line.endpoints = {a.x, a.y, b.x, b.y};
  line.covariance = {1.0, 0.0, 0.0, 1e-5};
  ASSERT_TRUE(rectifyImageLine(*model, line, &problem)) << problem;
  double rho, gamma;
  hesse(A, B, cv::Point2d(info.P[2], info.P[6]), rho, gamma);
  EXPECT_NEAR(line.rho, rho, 0.02);
  EXPECT_NEAR(std::remainder(line.gamma - gamma, 2 * M_PI), 0.0, 1e-4);
  EXPECT_NEAR(line.endpoints[0], A.x, 0.02);
  EXPECT_NEAR(line.endpoints[3], B.y, 0.02);
  // Not taking the distortion into account would be wrong by many pixels here.
  double rho_raw, gamma_raw;
  hesse(a, b, cv::Point2d(info.P[2], info.P[6]), rho_raw, gamma_raw);
  EXPECT_GT(std::abs(rho_raw - rho) + 300 * std::abs(gamma_raw - gamma), 5.0);
  const Eigen::Matrix2d R = Eigen::Map<const Eigen::Matrix<double, 2, 2, Eigen::RowMajor>>(line.covariance.data());
  EXPECT_GT(R.determinant(), 0.0);
  EXPECT_NE(R(0, 1), 0.0);  // the map mixes rho and gamma
  EXPECT_DOUBLE_EQ(R(0, 1), R(1, 0));

  // Without endpoints the chord across the raw image is used; the endpoints stay unknown.
  ImageLine no_ends;
  hesse(a, b, cv::Point2d(info.K[2], info.K[5]), no_ends.rho, no_ends.gamma);
  no_ends.covariance = {1.0, 0.0, 0.0, 1e-5};
  ASSERT_TRUE(rectifyImageLine(*model, no_ends, &problem)) << problem;
  EXPECT_EQ(no_ends.endpoints[0], 0.0);
  ImageLine nan_line = no_ends;
  nan_line.rho = std::nan("");
  EXPECT_FALSE(rectifyImageLine(*model, nan_line, &problem));
}

TEST(CameraRectification, UnsupportedCameraInfosAreRejected) {
  auto info = plumbBob();
  std::string problem;
  info.D[0] = std::nan("");
  EXPECT_FALSE(rawCameraModel(info, &problem));
  EXPECT_NE(problem.find("finite"), std::string::npos) << problem;
  info = plumbBob();
  info.K[0] = 0.0;
  EXPECT_FALSE(rawCameraModel(info, &problem));
  EXPECT_NE(problem.find("K"), std::string::npos) << problem;
}

TEST(CameraRectification, ConvertersRectifyWhenTheInputIsRaw) {
  // A camera 1.4 m above base_link looking forward (optical: z forward, x right, y down), a map line 1.75 m to
  // the left, the vehicle at the origin: the converter's measurement is the rectified line.
  const auto info = plumbBob();
  tf2::BufferCore tf;
  geometry_msgs::TransformStamped t;
  t.header.frame_id = "base_link";
  t.child_frame_id = "camera_optical";
  t.transform.translation.x = 1.5;
  t.transform.translation.z = 1.4;
  const Eigen::Quaterniond q(core::Matrix3((core::Matrix3() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished()));
  t.transform.rotation.w = q.w();
  t.transform.rotation.x = q.x();
  t.transform.rotation.y = q.y();
  t.transform.rotation.z = q.z();
  tf.setTransform(t, "test", true);
  HdMap map;
  map.header.frame_id = "map";
  MapPolyline pl;
  pl.id = 1001;
  pl.type = "line_thin";
  for (double x = 0.0; x <= 60.0; x += 10.0) {
    geometry_msgs::Point p;
    p.x = x;
    p.y = 1.75;
    pl.points.push_back(p);
  }
  map.polylines.push_back(pl);
  InputParams params;
  params.rectified = false;
  InputContext ctx;
  ctx.params = &params;
  ctx.tf = &tf;
  ctx.idx = core::StateIndex::filter3d();
  const core::Vector state = core::Vector::Zero(ctx.idx.size);
  ctx.state = &state;
  ctx.map = std::make_shared<MapSnapshot>(map);
  std::string problem;
  ctx.intrinsics = intrinsicsFromCameraInfo(info, &problem);
  ASSERT_TRUE(ctx.intrinsics) << problem;

  const cv::Point2d A(300, 600), B(560, 420);
  const cv::Point2d a = distort(info, A), b = distort(info, B);
  ImageLineArray msg;
  msg.header.frame_id = "camera_optical";
  ImageLine line;
  line.map_id = 1001;
  hesse(a, b, cv::Point2d(info.K[2], info.K[5]), line.rho, line.gamma);
  line.endpoints = {a.x, a.y, b.x, b.y};
  line.covariance = {1.0, 0.0, 0.0, 1e-5};
  msg.lines.push_back(line);
  // Raw detections without the camera model are never fused as if rectified.
  Conversion c = convertCameraLines(msg, ctx);
  EXPECT_EQ(c.rejected_items, 1);
  EXPECT_TRUE(c.measurements.empty());
  ctx.raw_camera = rawCameraModel(info, &problem);
  ASSERT_TRUE(ctx.raw_camera) << problem;
  c = convertCameraLines(msg, ctx);
  ASSERT_EQ(c.status, Conversion::Status::kOk) << c.problem;
  ASSERT_EQ(c.measurements.size(), 1u) << c.problem;
  double rho, gamma;
  hesse(A, B, cv::Point2d(info.P[2], info.P[6]), rho, gamma);
  EXPECT_NEAR(c.measurements[0].z(0), rho, 0.02);
  EXPECT_NEAR(c.measurements[0].z(1), gamma, 1e-4);

  ImagePointArray points;
  points.header.frame_id = "camera_optical";
  ImagePoint pt;
  const cv::Point2d raw = distort(info, cv::Point2d(150, 600));
  pt.u = raw.x;
  pt.v = raw.y;
  pt.covariance = {1, 0, 0, 1};
  points.points.push_back(pt);
  map.polylines.clear();
  MapLandmark l;
  l.id = 5001;
  l.position.x = 20.0;
  l.position.y = 4.0;
  l.position.z = 2.0;
  map.landmarks.push_back(l);
  ctx.map = std::make_shared<MapSnapshot>(map);
  c = convertCameraPoints(points, ctx);
  ASSERT_EQ(c.measurements.size(), 1u) << c.problem;
  EXPECT_NEAR(c.measurements[0].z(0), 150.0, 1e-2);
  EXPECT_NEAR(c.measurements[0].z(1), 600.0, 1e-2);
}

}  // namespace
}  // namespace dkff_localization

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
