#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dkff_localization/core/measurements/imu.h"
#include "dkff_localization/core/measurements/vehicle_pose.h"
#include "jacobian_check.h"

using namespace dkff_localization::core;
using dkff_test::jacobianMatchesFiniteDifferences;
using dkff_test::randomState;

TEST(Imu, RatesAreTheBodyRatesOfTheAttitude) {
  // omega_base from R^T dR/dt by finite differences in time, with yaw and alpha moving at their rates.
  std::mt19937 rng(5);
  const StateIndex idx = StateIndex::filter3d();
  const Imu imu(true, true, false);
  for (int trial = 0; trial < 20; ++trial) {
    const Vector x = randomState(idx, rng);
    const double dt = 1e-6;
    Vector xp = x, xm = x;
    xp(idx.yaw) += x(idx.yaw_rate) * dt, xp(idx.alpha) += x(idx.alpha_rate) * dt;
    xm(idx.yaw) -= x(idx.yaw_rate) * dt, xm(idx.alpha) -= x(idx.alpha_rate) * dt;
    const Matrix3 R = VehiclePose::fromState(x, idx).R;
    const Matrix3 dR = (VehiclePose::fromState(xp, idx).R - VehiclePose::fromState(xm, idx).R) / (2 * dt);
    const Matrix3 omega_skew = R.transpose() * dR;
    Vector h;
    Matrix H;
    ASSERT_TRUE(imu.evaluate(x, idx, h, H));
    EXPECT_NEAR(h(0), omega_skew(1, 0), 1e-8);  // about base z
    EXPECT_NEAR(h(1), omega_skew(0, 2), 1e-8);  // about base y
  }
}

TEST(Imu, PitchRateHasTheRosSignAndAccelSeesGravityUphill) {
  const StateIndex idx = StateIndex::filter3d();
  Vector x = Vector::Zero(idx.size);
  x(idx.alpha) = 0.05, x(idx.alpha_rate) = 0.02;  // starting to climb: nose going up
  const Imu imu(false, true, true, 9.81);
  Vector h;
  Matrix H;
  ASSERT_TRUE(imu.evaluate(x, idx, h, H));
  ASSERT_EQ(h.size(), 2);
  EXPECT_NEAR(h(0), -0.02, 1e-15);  // ROS pitch rate is positive nose down
  EXPECT_NEAR(h(1), 9.81 * std::sin(0.05), 1e-12);
}

TEST(Imu, YawRateOnlyWorksIn2d) {
  const StateIndex idx = StateIndex::filter2d();
  Vector x = Vector::Zero(idx.size);
  x(idx.yaw_rate) = 0.3;
  const Imu imu(true, false, false);
  EXPECT_TRUE(imu.supports(idx));
  Vector h;
  Matrix H;
  ASSERT_TRUE(imu.evaluate(x, idx, h, H));
  EXPECT_NEAR(h(0), 0.3, 1e-15);
  EXPECT_TRUE(jacobianMatchesFiniteDifferences(imu, x, idx));
}

TEST(Imu, PitchRateAndAccelAreUnavailableIn2d) {
  const StateIndex idx = StateIndex::filter2d();
  Vector h;
  Matrix H;
  for (const Imu& imu : {Imu(true, true, false), Imu(true, false, true)}) {
    EXPECT_FALSE(imu.supports(idx));
    EXPECT_FALSE(imu.evaluate(Vector::Zero(idx.size), idx, h, H));
  }
}

TEST(Imu, BadConfigurationIsInvalid) {
  EXPECT_FALSE(Imu(false, false, false).valid());
  EXPECT_FALSE(Imu(true, true, true, -9.8).valid());
  EXPECT_FALSE(Imu(true, true, true, std::nan("")).valid());
  EXPECT_TRUE(Imu(true, true, true).valid());
}

TEST(Imu, JacobianMatchesFiniteDifferences) {
  std::mt19937 rng(6);
  const StateIndex idx = StateIndex::filter3d();
  const Imu imu(true, true, true);
  for (int trial = 0; trial < 100; ++trial) {
    EXPECT_TRUE(jacobianMatchesFiniteDifferences(imu, randomState(idx, rng), idx));
  }
}
