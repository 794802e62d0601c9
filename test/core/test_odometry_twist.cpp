#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dkff_localization/core/measurements/odometry_twist.h"
#include "jacobian_check.h"

using namespace dkff_localization::core;
using dkff_test::jacobianMatchesFiniteDifferences;
using dkff_test::randomState;

namespace {

// A vehicle driving along its heading at speed v, climbing at alpha: map velocity v R e_x.
Vector drivingState(const StateIndex& idx, double v, double yaw, double alpha, double yaw_rate) {
  Vector x = Vector::Zero(idx.size);
  const double horizontal = v * std::cos(alpha);
  x(idx.vx) = horizontal * std::cos(yaw), x(idx.vy) = horizontal * std::sin(yaw);
  if (StateIndex::has(idx.vz)) x(idx.vz) = v * std::sin(alpha), x(idx.alpha) = alpha;
  x(idx.yaw) = yaw, x(idx.yaw_rate) = yaw_rate;
  return x;
}

}  // namespace

TEST(OdometryTwist, ForwardSpeedIsTheSpeedAlongTheHeadingEvenWhenClimbing) {
  const StateIndex idx = StateIndex::filter3d();
  const OdometryTwist odom(true, true, true);
  Vector h;
  Matrix H;
  ASSERT_TRUE(odom.evaluate(drivingState(idx, 12.0, 2.5, 0.08, 0.2), idx, h, H));
  ASSERT_EQ(h.size(), 3);
  EXPECT_NEAR(h(0), 12.0, 1e-12);
  EXPECT_NEAR(h(1), 0.2 * std::cos(0.08), 1e-12);  // yaw rate about the tilted base z
  EXPECT_NEAR(h(2), 0.0, 1e-12);                   // no side slip
}

TEST(OdometryTwist, LateralVelocityIsPositiveWhenSlidingLeft) {
  const StateIndex idx = StateIndex::filter2d();
  Vector x = Vector::Zero(idx.size);
  x(idx.yaw) = M_PI / 2;  // heading north; left is west (-x)
  x(idx.vx) = -0.5;
  const OdometryTwist odom(false, false, true);
  Vector h;
  Matrix H;
  ASSERT_TRUE(odom.evaluate(x, idx, h, H));
  ASSERT_EQ(h.size(), 1);
  EXPECT_NEAR(h(0), 0.5, 1e-12);
}

TEST(OdometryTwist, SubsetKeepsTheOrderSpeedYawRateLateral) {
  const StateIndex idx = StateIndex::filter2d();
  const OdometryTwist odom(false, true, true);
  EXPECT_EQ(odom.dimension(), 2);
  Vector h;
  Matrix H;
  ASSERT_TRUE(odom.evaluate(drivingState(idx, 5.0, 0.3, 0.0, -0.4), idx, h, H));
  EXPECT_NEAR(h(0), -0.4, 1e-12);
  EXPECT_NEAR(h(1), 0.0, 1e-12);
}

TEST(OdometryTwist, NothingEnabledIsInvalid) {
  const OdometryTwist odom(false, false, false);
  EXPECT_FALSE(odom.valid());
  Vector h;
  Matrix H;
  EXPECT_FALSE(odom.evaluate(Vector::Zero(7), StateIndex::filter2d(), h, H));
}

TEST(OdometryTwist, JacobianMatchesFiniteDifferencesInBothLayouts) {
  std::mt19937 rng(4);
  const OdometryTwist all(true, true, true), speed(true, false, false);
  for (const StateIndex& idx : {StateIndex::filter3d(), StateIndex::filter2d()}) {
    for (int trial = 0; trial < 100; ++trial) {
      EXPECT_TRUE(jacobianMatchesFiniteDifferences(all, randomState(idx, rng), idx));
      EXPECT_TRUE(jacobianMatchesFiniteDifferences(speed, randomState(idx, rng), idx));
    }
  }
}

TEST(OdometryTwist, VerticalBodySpeedIsZeroAlongTheClimbAndNeeds3d) {
  const StateIndex idx = StateIndex::filter3d();
  Vector x = Vector::Zero(idx.size);
  // Driving 5 m/s up a 0.1 rad grade heading north: no velocity along body z.
  x(idx.yaw) = M_PI / 2, x(idx.alpha) = 0.1;
  x(idx.vy) = 5 * std::cos(0.1), x(idx.vz) = 5 * std::sin(0.1);
  const OdometryTwist vertical(true, false, false, true);
  EXPECT_EQ(vertical.dimension(), 2);
  Vector h;
  Matrix H;
  ASSERT_TRUE(vertical.evaluate(x, idx, h, H));
  EXPECT_NEAR(h(0), 5.0, 1e-12);
  EXPECT_NEAR(h(1), 0.0, 1e-12);
  x(idx.vz) += 1.0;  // climbing faster than the grade: body z speed = cos(alpha) * 1
  ASSERT_TRUE(vertical.evaluate(x, idx, h, H));
  EXPECT_NEAR(h(1), std::cos(0.1), 1e-12);
  EXPECT_FALSE(vertical.supports(StateIndex::filter2d()));
  EXPECT_FALSE(vertical.evaluate(Vector::Zero(7), StateIndex::filter2d(), h, H));
  std::mt19937 rng(14);
  const OdometryTwist all(true, true, true, true);
  for (int trial = 0; trial < 100; ++trial) {
    EXPECT_TRUE(jacobianMatchesFiniteDifferences(all, randomState(idx, rng), idx));
  }
}
