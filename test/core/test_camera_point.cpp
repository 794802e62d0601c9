#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "camera_fixture.h"
#include "dkff_localization/core/measurements/camera_point.h"
#include "jacobian_check.h"

using namespace dkff_localization::core;
using namespace dkff_test;

TEST(CameraPoint, LandmarkStraightAheadIsAtThePrincipalPoint) {
  // Level camera at 1.4 m, landmark 30 m ahead of it at camera height: on the optical axis.
  const StateIndex idx = StateIndex::filter2d();
  Vector x = Vector::Zero(idx.size);
  x(idx.x) = 5, x(idx.y) = 7, x(idx.yaw) = M_PI / 2;
  const CameraPoint point(testCamera(), Vector3(5, 7 + 1.5 + 30, 1.4));
  Vector h;
  Matrix H;
  ASSERT_TRUE(point.evaluate(x, idx, h, H));
  EXPECT_NEAR(h(0), 640.0, 1e-9);
  EXPECT_NEAR(h(1), 360.0, 1e-9);
  // Heading north, map +x is to the vehicle's right: moving there shifts the landmark left by fx / depth.
  EXPECT_NEAR(H(0, idx.x), -1000.0 / 30.0, 1e-9);
}

TEST(CameraPoint, JacobianMatchesFiniteDifferencesInBothLayouts) {
  std::mt19937 rng(15);
  for (const StateIndex& idx : {StateIndex::filter3d(), StateIndex::filter2d()}) {
    for (int trial = 0; trial < 100; ++trial) {
      const auto cam = testCamera(std::uniform_real_distribution<double>(-0.2, 0.2)(rng));
      const Vector x = randomState(idx, rng);
      const CameraPoint point(cam, randomPointInView(*cam, x, idx, rng));
      EXPECT_TRUE(jacobianMatchesFiniteDifferences(point, x, idx));
    }
  }
}

TEST(CameraPoint, BehindTheCameraIsInvalid) {
  const StateIndex idx = StateIndex::filter3d();
  const auto cam = testCamera();
  const Vector x = Vector::Zero(idx.size);
  Vector h;
  Matrix H;
  EXPECT_FALSE(
      CameraPoint(cam, mapPointFromOptical(*cam, x, idx, Vector3(0, 0, -20))).evaluate(x, idx, h, H));
  EXPECT_FALSE(
      CameraPoint(cam, mapPointFromOptical(*cam, x, idx, Vector3(0.2, 0, 1e-3))).evaluate(x, idx, h, H));
}

TEST(CameraPoint, MissingCameraOrBadInputIsRejected) {
  const StateIndex idx = StateIndex::filter3d();
  Vector h;
  Matrix H;
  EXPECT_FALSE(CameraPoint(nullptr, Vector3(10, 0, 1)).evaluate(Vector::Zero(13), idx, h, H));
  EXPECT_FALSE(CameraPoint(testCamera(), Vector3(std::nan(""), 0, 1)).evaluate(Vector::Zero(13), idx, h, H));
  Vector x = Vector::Zero(13);
  x(0) = std::nan("");
  EXPECT_FALSE(CameraPoint(testCamera(), Vector3(10, 0, 1)).evaluate(x, idx, h, H));
}
