#include <gtest/gtest.h>

#include <cmath>

#include "dkff_localization/core/types.h"

using dkff_localization::core::StateIndex;
using dkff_localization::core::wrapAngle;

TEST(WrapAngle, MapsIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(wrapAngle(M_PI), M_PI);
  EXPECT_DOUBLE_EQ(wrapAngle(-M_PI), M_PI);
  EXPECT_NEAR(wrapAngle(3 * M_PI + 0.1), -M_PI + 0.1, 1e-12);
  EXPECT_NEAR(wrapAngle(-0.3), -0.3, 1e-15);
}

TEST(StateIndex, LayoutsMatchThePaper) {
  const StateIndex s3 = StateIndex::filter3d();
  EXPECT_EQ(s3.size, 13);
  EXPECT_EQ(s3.c1, 12);
  const StateIndex s2 = StateIndex::filter2d();
  EXPECT_EQ(s2.size, 7);
  EXPECT_FALSE(StateIndex::has(s2.z));
  EXPECT_EQ(s2.phi, 6);
}
