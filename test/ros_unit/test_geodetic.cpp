// WGS84 -> map frame. Expected values computed with lanelet2 1.2.3's UtmProjector / LocalCartesianProjector
// (Origin(49.0, 8.4)), the reference the map server and the real map use.
#include <gtest/gtest.h>

#include <cmath>

#include "dkff_localization/ros/geodetic.h"

namespace dkff_localization {
namespace {

TEST(Geodetic, UtmMatchesLanelet2UtmProjector) {
  GeodeticConverter g;
  ASSERT_TRUE(g.configure({"utm", 49.0, 8.4, 0.0}));
  core::Vector3 p;
  ASSERT_TRUE(g.toMap(49.0, 8.4, 0.0, p));
  EXPECT_NEAR(p.norm(), 0.0, 1e-9);
  ASSERT_TRUE(g.toMap(49.01, 8.42, 5.0, p));
  EXPECT_NEAR(p.x(), 1471.3335413370514, 1e-6);
  EXPECT_NEAR(p.y(), 1100.2766642877832, 1e-6);
  EXPECT_NEAR(p.z(), 5.0, 1e-9);
  ASSERT_TRUE(g.toMap(48.99, 8.38, -2.0, p));
  EXPECT_NEAR(p.x(), -1471.917221476906, 1e-6);
  EXPECT_NEAR(p.y(), -1099.8882154617459, 1e-6);
}

TEST(Geodetic, UtmAltitudeIsRelativeToTheOrigin) {
  GeodeticConverter g;
  ASSERT_TRUE(g.configure({"utm", 49.0, 8.4, 110.0}));
  core::Vector3 p;
  ASSERT_TRUE(g.toMap(49.0, 8.4, 112.5, p));
  EXPECT_NEAR(p.z(), 2.5, 1e-9);
}

TEST(Geodetic, LocalCartesianMatchesLanelet2) {
  GeodeticConverter g;
  ASSERT_TRUE(g.configure({"local_cartesian", 49.0, 8.4, 100.0}));
  core::Vector3 p;
  ASSERT_TRUE(g.toMap(49.01, 8.42, 105.0, p));
  EXPECT_NEAR(p.x(), 1463.1668811874722, 1e-6);
  EXPECT_NEAR(p.y(), 1112.3093998191855, 1e-6);
  EXPECT_NEAR(p.z(), 4.735411164872062, 1e-6);
}

TEST(Geodetic, MeridianConvergenceRotatesEnuIntoTheUtmGrid) {
  GeodeticConverter g;
  ASSERT_TRUE(g.configure({"utm", 49.0, 8.4, 0.0}));
  core::Matrix3 R;
  ASSERT_TRUE(g.enuToMapRotation(49.0, 8.4, R));
  // True north in the grid, by finite differences of the projection.
  core::Vector3 a, b;
  ASSERT_TRUE(g.toMap(49.0, 8.4, 0.0, a));
  ASSERT_TRUE(g.toMap(49.0001, 8.4, 0.0, b));
  const core::Vector3 north_grid = (b - a).normalized();
  EXPECT_NEAR((R * core::Vector3::UnitY() - north_grid).norm(), 0.0, 1e-5);
  EXPECT_GT(std::abs(north_grid.x()), 1e-3);  // 8.4 E is west of zone 32's central meridian (9 E)
}

TEST(Geodetic, RejectsBadInput) {
  GeodeticConverter g;
  core::Vector3 p;
  EXPECT_FALSE(g.toMap(49.0, 8.4, 0.0, p));  // unconfigured
  std::string error;
  EXPECT_FALSE(g.configure({"mercator", 49.0, 8.4, 0.0}, &error));
  EXPECT_NE(error.find("mercator"), std::string::npos);
  EXPECT_FALSE(g.configure({"utm", 95.0, 8.4, 0.0}));
  EXPECT_FALSE(g.configure({"utm", 89.0, 8.4, 0.0}));  // polar: no UTM zone
  ASSERT_TRUE(g.configure({"utm", 49.0, 8.4, 0.0}));
  EXPECT_FALSE(g.toMap(std::nan(""), 8.4, 0.0, p));
  EXPECT_FALSE(g.toMap(49.0, 8.4, INFINITY, p));
  EXPECT_FALSE(g.toMap(-10.0, 8.4, 0.0, p));  // other hemisphere
}

}  // namespace
}  // namespace dkff_localization

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
