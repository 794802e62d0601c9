#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dkff_localization/core/measurements/vehicle_pose.h"
#include "jacobian_check.h"

using namespace dkff_localization::core;
using dkff_test::matricesClose;
using dkff_test::numericJacobian;
using dkff_test::randomState;

namespace {
const auto kPlainDiff = [](const Vector& a, const Vector& b) -> Vector { return a - b; };
}

TEST(VehiclePose, RotationIsYawThenRosPitchOfMinusAlpha) {
  const StateIndex idx = StateIndex::filter3d();
  Vector x = Vector::Zero(idx.size);
  x(idx.yaw) = 0.7, x(idx.alpha) = 0.1;
  const VehiclePose pose = VehiclePose::fromState(x, idx);
  const Matrix3 expected =
      (Eigen::AngleAxisd(0.7, Vector3::UnitZ()) * Eigen::AngleAxisd(-0.1, Vector3::UnitY()))
          .toRotationMatrix();
  EXPECT_TRUE(pose.R.isApprox(expected, 1e-12));
  // Nose up: the forward axis points upwards in the map.
  EXPECT_NEAR((pose.R * Vector3::UnitX()).z(), std::sin(0.1), 1e-12);
}

TEST(VehiclePose, Filter2dIsLevelAtZeroHeight) {
  const StateIndex idx = StateIndex::filter2d();
  Vector x = Vector::Zero(idx.size);
  x(idx.x) = 3, x(idx.y) = -4, x(idx.yaw) = M_PI / 2;
  const VehiclePose pose = VehiclePose::fromState(x, idx);
  EXPECT_TRUE(pose.toMap(Vector3(1, 0, 2)).isApprox(Vector3(3, -3, 2), 1e-12));
  EXPECT_TRUE(pose.dR_dalpha.isZero());
  EXPECT_TRUE(pose.mapTBase().isApprox(Eigen::Translation3d(3, -4, 0) *
                                       Eigen::AngleAxisd(M_PI / 2, Vector3::UnitZ())));
}

TEST(VehiclePose, ToBaseInvertsToMap) {
  std::mt19937 rng(1);
  const StateIndex idx = StateIndex::filter3d();
  const VehiclePose pose = VehiclePose::fromState(randomState(idx, rng), idx);
  const Vector3 q(2.0, -0.5, 1.2);
  EXPECT_TRUE(pose.toBase(pose.toMap(q)).isApprox(q, 1e-12));
}

TEST(VehiclePose, JacobiansMatchFiniteDifferencesInBothLayouts) {
  std::mt19937 rng(2);
  for (const StateIndex& idx : {StateIndex::filter3d(), StateIndex::filter2d()}) {
    for (int trial = 0; trial < 50; ++trial) {
      const Vector x = randomState(idx, rng);
      const Vector3 q = 5.0 * Vector3::Random(), X = 50.0 * Vector3::Random();
      const VehiclePose pose = VehiclePose::fromState(x, idx);
      Matrix J_map = Matrix::Zero(3, idx.size), J_base = Matrix::Zero(3, idx.size);
      pose.toMapJacobian(q, J_map);
      pose.toBaseJacobian(X, J_base);
      const auto to_map = [&](const Vector& xs) -> Vector {
        return VehiclePose::fromState(xs, idx).toMap(q);
      };
      const auto to_base = [&](const Vector& xs) -> Vector {
        return VehiclePose::fromState(xs, idx).toBase(X);
      };
      EXPECT_TRUE(matricesClose(J_map, numericJacobian(to_map, x, kPlainDiff), 1e-6));
      EXPECT_TRUE(matricesClose(J_base, numericJacobian(to_base, x, kPlainDiff), 1e-6));
    }
  }
}

TEST(VehiclePose, RejectsStatesOfTheWrongSizeOrNotFinite) {
  const StateIndex idx = StateIndex::filter3d();
  EXPECT_TRUE(isUsableState(Vector::Zero(13), idx));
  EXPECT_FALSE(isUsableState(Vector::Zero(7), idx));
  Vector x = Vector::Zero(13);
  x(4) = std::nan("");
  EXPECT_FALSE(isUsableState(x, idx));
  StateIndex no_pose;  // a layout without a horizontal pose
  no_pose.size = 3;
  EXPECT_FALSE(isUsableState(Vector::Zero(3), no_pose));
  // Vehicle states followed by time offsets and calibrations: any size, as long as x matches the layout.
  StateIndex augmented = idx;
  augmented.size = 19;
  EXPECT_TRUE(isUsableState(Vector::Zero(19), augmented));
  augmented.size = 70;
  EXPECT_TRUE(isUsableState(Vector::Zero(70), augmented));
  EXPECT_FALSE(isUsableState(Vector::Zero(69), augmented));
}
