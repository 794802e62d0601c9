#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "camera_fixture.h"
#include "dkff_localization/core/measurements/camera_projection.h"
#include "jacobian_check.h"

using namespace dkff_localization::core;
using namespace dkff_test;

TEST(CameraProjection, PointOnTheOpticalAxisProjectsOntoThePrincipalPoint) {
  const StateIndex idx = StateIndex::filter3d();
  std::mt19937 rng(11);
  const auto cam = testCamera(0.05);
  const Vector x = randomState(idx, rng);
  const ProjectionMatrix pm = cam->projection(x, idx);
  Vector2 uv;
  ASSERT_TRUE(cam->projectPoint(pm, mapPointFromOptical(*cam, x, idx, Vector3(0, 0, 25)), uv));
  EXPECT_NEAR(uv(0), 640.0, 1e-9);
  EXPECT_NEAR(uv(1), 360.0, 1e-9);
  EXPECT_NEAR(CameraProjection::depth(pm, mapPointFromOptical(*cam, x, idx, Vector3(3, -2, 25))), 25.0, 1e-9);
}

TEST(CameraProjection, MatchesThePinholeModelOfTheTransformChain) {
  std::mt19937 rng(12);
  for (const StateIndex& idx : {StateIndex::filter3d(), StateIndex::filter2d()}) {
    const auto cam = testCamera(0.1);
    const Vector x = randomState(idx, rng);
    const ProjectionMatrix pm = cam->projection(x, idx);
    const Isometry3 camera_T_map =
        (VehiclePose::fromState(x, idx).mapTBase() * cam->base_T_camera_optical()).inverse();
    const Vector3 X = randomPointInView(*cam, x, idx, rng);
    const Vector3 q = camera_T_map * X;
    Vector2 uv;
    ASSERT_TRUE(cam->projectPoint(pm, X, uv));
    EXPECT_NEAR(uv(0), 1000.0 * q.x() / q.z() + 640.0, 1e-9);
    EXPECT_NEAR(uv(1), 1010.0 * q.y() / q.z() + 360.0, 1e-9);
    EXPECT_TRUE(pm.camera_center_map_m.isApprox(camera_T_map.inverse().translation(), 1e-12));
  }
}

TEST(CameraProjection, DerivativesOfPMatchFiniteDifferences) {
  std::mt19937 rng(13);
  const auto cam = testCamera(-0.07);
  for (const StateIndex& idx : {StateIndex::filter3d(), StateIndex::filter2d()}) {
    for (int trial = 0; trial < 30; ++trial) {
      const Vector x = randomState(idx, rng);
      const ProjectionMatrix pm = cam->projection(x, idx);
      Matrix analytic = Matrix::Zero(12, idx.size);
      for (int k = 0; k < pm.count; ++k) {
        analytic.col(pm.column[k]) = Eigen::Map<const Eigen::Matrix<double, 12, 1>>(pm.dP[k].data());
      }
      const auto P_of = [&](const Vector& xs) -> Vector {
        const Matrix34 P = cam->projection(xs, idx).P;
        return Eigen::Map<const Eigen::Matrix<double, 12, 1>>(P.data());
      };
      const auto diff = [](const Vector& a, const Vector& b) -> Vector { return a - b; };
      EXPECT_TRUE(matricesClose(analytic, numericJacobian(P_of, x, diff), 1e-6));
    }
  }
}

TEST(CameraProjection, PointJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(14);
  const auto cam = testCamera(0.03);
  for (const StateIndex& idx : {StateIndex::filter3d(), StateIndex::filter2d()}) {
    for (int trial = 0; trial < 30; ++trial) {
      const Vector x = randomState(idx, rng);
      const Vector3 X = randomPointInView(*cam, x, idx, rng);
      Vector2 uv;
      Matrix J;
      ASSERT_TRUE(cam->projectPoint(cam->projection(x, idx), X, uv, &J));
      const auto uv_of = [&](const Vector& xs) -> Vector {
        Vector2 p;
        cam->projectPoint(cam->projection(xs, idx), X, p);
        return p;
      };
      const auto diff = [](const Vector& a, const Vector& b) -> Vector { return a - b; };
      EXPECT_TRUE(matricesClose(J, numericJacobian(uv_of, x, diff), 1e-6));
    }
  }
}

TEST(CameraProjection, PointsBehindOrOnTheCameraPlaneAreInvalid) {
  const StateIndex idx = StateIndex::filter2d();
  const auto cam = testCamera();
  const Vector x = Vector::Zero(idx.size);
  const ProjectionMatrix pm = cam->projection(x, idx);
  Vector2 uv;
  EXPECT_FALSE(cam->projectPoint(pm, mapPointFromOptical(*cam, x, idx, Vector3(1, 1, -5)), uv));
  EXPECT_FALSE(cam->projectPoint(pm, mapPointFromOptical(*cam, x, idx, Vector3(1, 1, 0.0)), uv));
  EXPECT_FALSE(cam->projectPoint(pm, mapPointFromOptical(*cam, x, idx, Vector3(1, 1, 0.05)), uv));
  EXPECT_TRUE(cam->projectPoint(pm, mapPointFromOptical(*cam, x, idx, Vector3(1, 1, 0.5)), uv));
}

TEST(CameraProjection, ClipToFrontMovesOnlyTheHiddenEndpoint) {
  const StateIndex idx = StateIndex::filter3d();
  const auto cam = testCamera();
  const Vector x = Vector::Zero(idx.size);
  const ProjectionMatrix pm = cam->projection(x, idx);
  const Vector3 front = mapPointFromOptical(*cam, x, idx, Vector3(2, 1, 20));
  const Vector3 behind = mapPointFromOptical(*cam, x, idx, Vector3(2, 1, -10));
  Vector3 a = behind, b = front;
  ASSERT_TRUE(cam->clipToFront(pm, a, b));
  EXPECT_NEAR(CameraProjection::depth(pm, a), cam->min_depth_m(), 1e-9);
  EXPECT_TRUE(b.isApprox(front));
  EXPECT_NEAR(((a - behind).cross(front - behind)).norm(), 0.0, 1e-9);  // still on the same 3D line
  Vector3 c = behind, d = behind + Vector3(0, 1, 0);
  EXPECT_FALSE(cam->clipToFront(pm, c, d));
}

TEST(CameraProjection, BadIntrinsicsAreInvalid) {
  EXPECT_TRUE(CameraProjection(testIntrinsics(), forwardCamera()).valid());
  EXPECT_FALSE(CameraProjection(PinholeIntrinsics{0.0, 1000, 640, 360}, forwardCamera()).valid());
  EXPECT_FALSE(CameraProjection(PinholeIntrinsics{1000, 1000, std::nan(""), 360}, forwardCamera()).valid());
  EXPECT_FALSE(CameraProjection(testIntrinsics(), forwardCamera(), 0.0).valid());
  EXPECT_FALSE(CameraProjection(PinholeIntrinsics{}, forwardCamera()).valid());
}

TEST(CameraProjection, CachedProjectionFollowsCameraLayoutAndState) {
  std::mt19937 rng(20);
  const StateIndex s3 = StateIndex::filter3d(), s2 = StateIndex::filter2d();
  const auto cam_a = testCamera(0.0), cam_b = testCamera(0.2);
  Vector x = randomState(s3, rng);
  EXPECT_TRUE(cam_a->cachedProjection(x, s3).P.isApprox(cam_a->projection(x, s3).P));
  EXPECT_TRUE(cam_b->cachedProjection(x, s3).P.isApprox(cam_b->projection(x, s3).P));
  x(s3.yaw) += 0.1;
  EXPECT_TRUE(cam_b->cachedProjection(x, s3).P.isApprox(cam_b->projection(x, s3).P));
  const Vector x2 = x.head(7);
  EXPECT_TRUE(cam_b->cachedProjection(x2, s2).P.isApprox(cam_b->projection(x2, s2).P));
  EXPECT_EQ(cam_b->cachedProjection(x2, s2).state_size, 7);
  // A camera built later at the same address must not see its predecessor's entry.
  for (int i = 0; i < 3; ++i) {
    const CameraProjection tilted(testIntrinsics(), forwardCamera(0.1 * i));
    EXPECT_TRUE(tilted.cachedProjection(x, s3).P.isApprox(tilted.projection(x, s3).P));
  }
}
