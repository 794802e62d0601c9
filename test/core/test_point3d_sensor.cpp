#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dkff_localization/core/measurements/point3d_sensor.h"
#include "dkff_localization/core/measurements/vehicle_pose.h"
#include "jacobian_check.h"

using namespace dkff_localization::core;
using dkff_test::jacobianMatchesFiniteDifferences;
using dkff_test::randomState;

namespace {

Isometry3 randomExtrinsic(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
  T.translation() = Vector3(1.5 + u(rng), 0.5 * u(rng), 1.8 + 0.3 * u(rng));
  return T;
}

}  // namespace

TEST(Point3dSensor, PointTenMetresAheadOfTheSensor) {
  const StateIndex idx = StateIndex::filter3d();
  Vector x = Vector::Zero(idx.size);
  x(idx.x) = 100, x(idx.y) = -20, x(idx.z) = 4, x(idx.yaw) = 0.7, x(idx.alpha) = 0.05;
  Isometry3 base_T_lidar = Isometry3::Identity();
  base_T_lidar.translation() = Vector3(1.5, 0, 1.8);
  const Vector3 landmark = VehiclePose::fromState(x, idx).mapTBase() * base_T_lidar * Vector3(10, 0, 0);
  const Point3dSensor model(base_T_lidar, landmark);
  Vector h;
  Matrix H;
  ASSERT_TRUE(model.evaluate(x, idx, h, H));
  EXPECT_TRUE(h.isApprox(Vector3(10, 0, 0), 1e-12)) << h.transpose();
}

TEST(Point3dSensor, AgreesWithTheInverseTransformChain) {
  std::mt19937 rng(9);
  for (const StateIndex& idx : {StateIndex::filter3d(), StateIndex::filter2d()}) {
    for (int trial = 0; trial < 20; ++trial) {
      const Vector x = randomState(idx, rng);
      const Isometry3 base_T_sensor = randomExtrinsic(rng);
      const Vector3 landmark = 60.0 * Vector3::Random();
      const Point3dSensor model(base_T_sensor, landmark);
      Vector h;
      Matrix H;
      ASSERT_TRUE(model.evaluate(x, idx, h, H));
      const Isometry3 map_T_sensor = VehiclePose::fromState(x, idx).mapTBase() * base_T_sensor;
      EXPECT_TRUE(h.isApprox(map_T_sensor.inverse() * landmark, 1e-10));
    }
  }
}

TEST(Point3dSensor, JacobianMatchesFiniteDifferencesInBothLayouts) {
  std::mt19937 rng(10);
  for (const StateIndex& idx : {StateIndex::filter3d(), StateIndex::filter2d()}) {
    for (int trial = 0; trial < 100; ++trial) {
      const Point3dSensor model(randomExtrinsic(rng), 60.0 * Vector3::Random());
      EXPECT_TRUE(jacobianMatchesFiniteDifferences(model, randomState(idx, rng), idx));
    }
  }
}

TEST(Point3dSensor, NonFiniteLandmarkIsRejected) {
  const Point3dSensor model(Isometry3::Identity(), Vector3(1, std::nan(""), 0));
  EXPECT_FALSE(model.valid());
  Vector h;
  Matrix H;
  EXPECT_FALSE(model.evaluate(Vector::Zero(13), StateIndex::filter3d(), h, H));
}

TEST(Point3dSensor, AugmentedStateOfAnySize) {
  // The association guard evaluates the candidates at the fused state, time offsets and calibrations
  // included: the vehicle columns as with the vehicle state alone, zero columns for the rest.
  const StateIndex base = StateIndex::filter3d();
  Vector x = Vector::Zero(base.size);
  x(base.x) = 100, x(base.y) = -20, x(base.yaw) = 0.7, x(base.alpha) = 0.05;
  const Point3dSensor model(Isometry3::Identity(), Vector3(110, -15, 2));
  Vector h0, h;
  Matrix H0, H;
  ASSERT_TRUE(model.evaluate(x, base, h0, H0));
  for (int size : {19, 50}) {
    StateIndex idx = base;
    idx.size = size;
    Vector xa = Vector::Constant(size, 0.2);
    xa.head(base.size) = x;
    ASSERT_TRUE(model.evaluate(xa, idx, h, H)) << size;
    EXPECT_TRUE(h.isApprox(h0));
    EXPECT_TRUE(H.leftCols(base.size).isApprox(H0));
    EXPECT_TRUE(H.rightCols(size - base.size).isZero());
  }
}
