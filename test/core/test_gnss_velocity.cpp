#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dkff_localization/core/measurements/gnss_velocity.h"
#include "jacobian_check.h"

using namespace dkff_localization::core;
using dkff_test::jacobianMatchesFiniteDifferences;
using dkff_test::randomState;

TEST(GnssVelocity, AntennaAtBaseLinkMeasuresTheStateVelocity) {
  const StateIndex idx = StateIndex::filter3d();
  Vector x = Vector::Zero(idx.size);
  x(idx.vx) = 3, x(idx.vy) = -1, x(idx.vz) = 0.2, x(idx.yaw_rate) = 0.5;
  const GnssVelocity v(Vector3::Zero(), true);
  Vector h;
  Matrix H;
  ASSERT_TRUE(v.evaluate(x, idx, h, H));
  EXPECT_TRUE(h.isApprox(Vector3(3, -1, 0.2), 1e-12));
}

TEST(GnssVelocity, LeverArmAddsTheTurnVelocity) {
  // Turning on the spot at 0.5 rad/s, heading east: an antenna 2 m ahead moves north at 1 m/s.
  const StateIndex idx = StateIndex::filter2d();
  Vector x = Vector::Zero(idx.size);
  x(idx.yaw_rate) = 0.5;
  const GnssVelocity v(Vector3(2, 0, 1), false);
  EXPECT_EQ(v.dimension(), 2);
  Vector h;
  Matrix H;
  ASSERT_TRUE(v.evaluate(x, idx, h, H));
  EXPECT_NEAR(h(0), 0.0, 1e-12);
  EXPECT_NEAR(h(1), 1.0, 1e-12);
  // Heading north, the same antenna moves west.
  x(idx.yaw) = M_PI / 2;
  ASSERT_TRUE(v.evaluate(x, idx, h, H));
  EXPECT_NEAR(h(0), -1.0, 1e-12);
  EXPECT_NEAR(h(1), 0.0, 1e-12);
}

TEST(GnssVelocity, VerticalNeedsThe3dLayoutAndBadInputIsRejected) {
  Vector h;
  Matrix H;
  const GnssVelocity vertical(Vector3::Zero(), true);
  EXPECT_FALSE(vertical.supports(StateIndex::filter2d()));
  EXPECT_FALSE(vertical.evaluate(Vector::Zero(7), StateIndex::filter2d(), h, H));
  const GnssVelocity bad(Vector3(std::nan(""), 0, 0), false);
  EXPECT_FALSE(bad.valid());
  EXPECT_FALSE(bad.evaluate(Vector::Zero(7), StateIndex::filter2d(), h, H));
}

TEST(GnssVelocity, JacobianMatchesFiniteDifferences) {
  std::mt19937 rng(22);
  const GnssVelocity vertical(Vector3(1.5, -0.4, 1.2), true), horizontal(Vector3(-0.8, 0.3, 0.9), false);
  for (int trial = 0; trial < 100; ++trial) {
    const StateIndex s3 = StateIndex::filter3d(), s2 = StateIndex::filter2d();
    EXPECT_TRUE(jacobianMatchesFiniteDifferences(vertical, randomState(s3, rng), s3));
    EXPECT_TRUE(jacobianMatchesFiniteDifferences(horizontal, randomState(s3, rng), s3));
    EXPECT_TRUE(jacobianMatchesFiniteDifferences(horizontal, randomState(s2, rng), s2));
  }
}
