#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dkff_localization/core/measurements/gps_position.h"
#include "jacobian_check.h"

using namespace dkff_localization::core;
using dkff_test::jacobianMatchesFiniteDifferences;
using dkff_test::randomState;

TEST(GpsPosition, LeverArmForwardAtYaw90AddsToY) {
  const StateIndex idx = StateIndex::filter3d();
  Vector x = Vector::Zero(idx.size);
  x(idx.x) = 10, x(idx.y) = 20, x(idx.z) = 3, x(idx.yaw) = M_PI / 2;
  const GpsPosition gps(Vector3(1, 0, 0), true);
  Vector h;
  Matrix H;
  ASSERT_TRUE(gps.evaluate(x, idx, h, H));
  ASSERT_EQ(h.size(), 3);
  EXPECT_NEAR(h(0), 10, 1e-12);
  EXPECT_NEAR(h(1), 21, 1e-12);
  EXPECT_NEAR(h(2), 3, 1e-12);
}

TEST(GpsPosition, LeverArmRisesWithTheClimbAngle) {
  const StateIndex idx = StateIndex::filter3d();
  Vector x = Vector::Zero(idx.size);
  x(idx.alpha) = 0.1;
  const GpsPosition gps(Vector3(2, 0, 1.5), true);
  Vector h;
  Matrix H;
  ASSERT_TRUE(gps.evaluate(x, idx, h, H));
  EXPECT_NEAR(h(0), 2 * std::cos(0.1) - 1.5 * std::sin(0.1), 1e-12);
  EXPECT_NEAR(h(2), 2 * std::sin(0.1) + 1.5 * std::cos(0.1), 1e-12);
}

TEST(GpsPosition, HorizontalOnlyHasTwoRowsAndWorksIn2d) {
  const StateIndex idx = StateIndex::filter2d();
  Vector x = Vector::Zero(idx.size);
  x(idx.x) = 1, x(idx.y) = 2, x(idx.yaw) = M_PI;
  const GpsPosition gps(Vector3(0.5, 0.2, 1.0), false);
  EXPECT_EQ(gps.dimension(), 2);
  Vector h;
  Matrix H;
  ASSERT_TRUE(gps.evaluate(x, idx, h, H));
  EXPECT_TRUE(h.isApprox(Vector2(0.5, 1.8), 1e-12));
  EXPECT_EQ(H.rows(), 2);
  EXPECT_EQ(H.cols(), 7);
}

TEST(GpsPosition, AltitudeIsUnavailableWithoutAZState) {
  const GpsPosition gps(Vector3::Zero(), true);
  EXPECT_FALSE(gps.supports(StateIndex::filter2d()));
  EXPECT_TRUE(gps.supports(StateIndex::filter3d()));
  Vector h;
  Matrix H;
  EXPECT_FALSE(gps.evaluate(Vector::Zero(7), StateIndex::filter2d(), h, H));
}

TEST(GpsPosition, BadInputIsRejected) {
  Vector h;
  Matrix H;
  const GpsPosition bad(Vector3(std::nan(""), 0, 0), true);
  EXPECT_FALSE(bad.valid());
  EXPECT_FALSE(bad.evaluate(Vector::Zero(13), StateIndex::filter3d(), h, H));
  const GpsPosition gps(Vector3::Zero(), true);
  Vector x = Vector::Zero(13);
  x(6) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(gps.evaluate(x, StateIndex::filter3d(), h, H));
  EXPECT_FALSE(gps.evaluate(Vector::Zero(5), StateIndex::filter3d(), h, H));
}

TEST(GpsPosition, JacobianMatchesFiniteDifferences) {
  std::mt19937 rng(3);
  const GpsPosition with_altitude(Vector3(1.2, -0.3, 1.6), true);
  const GpsPosition horizontal(Vector3(1.2, -0.3, 1.6), false);
  for (int trial = 0; trial < 100; ++trial) {
    const StateIndex s3 = StateIndex::filter3d(), s2 = StateIndex::filter2d();
    EXPECT_TRUE(jacobianMatchesFiniteDifferences(with_altitude, randomState(s3, rng), s3));
    EXPECT_TRUE(jacobianMatchesFiniteDifferences(horizontal, randomState(s3, rng), s3));
    EXPECT_TRUE(jacobianMatchesFiniteDifferences(horizontal, randomState(s2, rng), s2));
  }
}
