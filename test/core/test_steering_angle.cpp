#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dkff_localization/core/measurements/steering_angle.h"
#include "jacobian_check.h"

using namespace dkff_localization::core;
using dkff_test::jacobianMatchesFiniteDifferences;
using dkff_test::randomState;

TEST(SteeringAngle, MeasuresPhiInBothLayouts) {
  std::mt19937 rng(7);
  const SteeringAngle steering;
  for (const StateIndex& idx : {StateIndex::filter3d(), StateIndex::filter2d()}) {
    const Vector x = randomState(idx, rng);
    Vector h;
    Matrix H;
    ASSERT_TRUE(steering.evaluate(x, idx, h, H));
    EXPECT_DOUBLE_EQ(h(0), x(idx.phi));
    EXPECT_TRUE(jacobianMatchesFiniteDifferences(steering, x, idx));
  }
}

TEST(SteeringAngle, RejectsNonFiniteState) {
  const SteeringAngle steering;
  Vector x = Vector::Zero(7);
  x(6) = std::nan("");
  Vector h;
  Matrix H;
  EXPECT_FALSE(steering.evaluate(x, StateIndex::filter2d(), h, H));
}
