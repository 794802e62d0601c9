#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dkff_localization/core/measurements/road_height.h"
#include "jacobian_check.h"

using namespace dkff_localization::core;
using dkff_test::jacobianMatchesFiniteDifferences;
using dkff_test::randomState;

TEST(RoadHeight, KnownValuesOfEq10) {
  const StateIndex idx = StateIndex::filter3d();
  Vector x = Vector::Zero(idx.size);
  x(idx.c0) = 1e-3;
  const RoadHeight road(10.0);
  Vector h;
  Matrix H;
  ASSERT_TRUE(road.evaluate(x, idx, h, H));
  EXPECT_NEAR(h(0), 0.05, 1e-15);
  x(idx.c0) = 0.0, x(idx.c1) = 6e-5;
  ASSERT_TRUE(road.evaluate(x, idx, h, H));
  EXPECT_NEAR(h(0), 0.01, 1e-15);
}

TEST(RoadHeight, JacobianMatchesFiniteDifferences) {
  std::mt19937 rng(8);
  const StateIndex idx = StateIndex::filter3d();
  for (double d : {2.0, 15.0, 40.0}) {
    for (int trial = 0; trial < 20; ++trial) {
      EXPECT_TRUE(jacobianMatchesFiniteDifferences(RoadHeight(d), randomState(idx, rng), idx));
    }
  }
}

TEST(RoadHeight, Filter3dOnly) {
  const RoadHeight road(10.0);
  EXPECT_FALSE(road.supports(StateIndex::filter2d()));
  Vector h;
  Matrix H;
  EXPECT_FALSE(road.evaluate(Vector::Zero(7), StateIndex::filter2d(), h, H));
}

TEST(RoadHeight, NonPositiveOrNonFiniteDistanceIsInvalid) {
  Vector h;
  Matrix H;
  for (double d : {0.0, -5.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    const RoadHeight road(d);
    EXPECT_FALSE(road.valid());
    EXPECT_FALSE(road.evaluate(Vector::Zero(13), StateIndex::filter3d(), h, H));
  }
}
