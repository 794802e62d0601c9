#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dkff_localization/core/measurements/absolute_pose.h"
#include "jacobian_check.h"

using namespace dkff_localization::core;
using dkff_test::jacobianMatchesFiniteDifferences;
using dkff_test::randomState;

namespace {

PoseAxes axes(bool x, bool y, bool z, bool yaw, bool pitch) {
  PoseAxes a;
  a.x = x, a.y = y, a.z = z, a.yaw = yaw, a.pitch = pitch;
  return a;
}

}  // namespace

TEST(AbsolutePose, MeasuresTheSelectedPoseStatesWithRosPitchSign) {
  const StateIndex idx = StateIndex::filter3d();
  Vector x = Vector::Zero(idx.size);
  x(idx.x) = 1, x(idx.y) = 2, x(idx.z) = 3, x(idx.yaw) = 0.4, x(idx.alpha) = 0.05;
  const AbsolutePose all(axes(true, true, true, true, true));
  Vector h;
  Matrix H;
  ASSERT_TRUE(all.evaluate(x, idx, h, H));
  ASSERT_EQ(h.size(), 5);
  EXPECT_NEAR(h(0), 1, 1e-12);
  EXPECT_NEAR(h(1), 2, 1e-12);
  EXPECT_NEAR(h(2), 3, 1e-12);
  EXPECT_NEAR(h(3), 0.4, 1e-12);
  EXPECT_NEAR(h(4), -0.05, 1e-12);  // uphill = nose up = negative ROS pitch

  const AbsolutePose yaw_only(axes(false, false, false, true, false));
  ASSERT_TRUE(yaw_only.evaluate(x, idx, h, H));
  ASSERT_EQ(h.size(), 1);
  EXPECT_NEAR(h(0), 0.4, 1e-12);
  EXPECT_EQ(H(0, idx.yaw), 1.0);
  EXPECT_EQ(H.cwiseAbs().sum(), 1.0);
}

TEST(AbsolutePose, YawAndPitchResidualsWrap) {
  const AbsolutePose pose(axes(true, false, false, true, true));
  Vector z(3), h(3);
  z << 5.0, M_PI - 0.01, -M_PI + 0.02;
  h << 5.5, -M_PI + 0.01, M_PI - 0.02;
  const Vector r = pose.residual(z, h);
  EXPECT_NEAR(r(0), -0.5, 1e-12);  // positions are not wrapped
  EXPECT_NEAR(r(1), -0.02, 1e-12);
  EXPECT_NEAR(r(2), 0.04, 1e-12);
}

TEST(AbsolutePose, HeightAndPitchNeedThe3dLayout) {
  const StateIndex s2 = StateIndex::filter2d();
  Vector h;
  Matrix H;
  EXPECT_FALSE(AbsolutePose(axes(true, true, true, true, false)).supports(s2));
  EXPECT_FALSE(AbsolutePose(axes(false, false, false, true, true)).evaluate(Vector::Zero(7), s2, h, H));
  const AbsolutePose planar(axes(true, true, false, true, false));
  EXPECT_TRUE(planar.supports(s2));
  EXPECT_TRUE(planar.evaluate(Vector::Zero(7), s2, h, H));
  EXPECT_FALSE(AbsolutePose(PoseAxes()).valid());
  Vector bad = Vector::Zero(7);
  bad(0) = std::nan("");
  EXPECT_FALSE(planar.evaluate(bad, s2, h, H));
}

TEST(AbsolutePose, JacobianMatchesFiniteDifferences) {
  std::mt19937 rng(21);
  const AbsolutePose all(axes(true, true, true, true, true)), planar(axes(true, true, false, true, false));
  for (int trial = 0; trial < 100; ++trial) {
    const StateIndex s3 = StateIndex::filter3d(), s2 = StateIndex::filter2d();
    EXPECT_TRUE(jacobianMatchesFiniteDifferences(all, randomState(s3, rng), s3));
    EXPECT_TRUE(jacobianMatchesFiniteDifferences(planar, randomState(s2, rng), s2));
  }
}
