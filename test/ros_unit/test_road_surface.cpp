// Road surface under the vehicle from the map's ground-level polylines (GPS initialization's height and climb
// angle, road_surface.h).
#include <gtest/gtest.h>

#include <cmath>

#include "dkff_localization/ros/road_surface.h"

namespace dkff_localization {
namespace {

constexpr double kGrade = 0.05;  // 5 % uphill along +x

MapPolyline line(std::uint64_t id, const std::string& type, double y, double z0, double grade) {
  MapPolyline pl;
  pl.id = id;
  pl.type = type;
  for (double x = 0.0; x <= 100.0; x += 5.0) {
    geometry_msgs::Point p;
    p.x = x;
    p.y = y;
    p.z = z0 + grade * x;
    pl.points.push_back(p);
  }
  return pl;
}

MapSnapshot hillMap() {
  HdMap m;
  m.header.frame_id = "map";
  m.polylines.push_back(line(1, "line_thin", 1.75, 0.0, kGrade));
  m.polylines.push_back(line(2, "line_thin", -1.75, 0.0, kGrade));
  // A sign face 2 m above the road (not ground level) and a bridge deck 8 m above, level.
  m.polylines.push_back(line(3, "traffic_sign", 2.5, 2.0, kGrade));
  m.polylines.push_back(line(4, "line_thin", 0.5, 8.0, 0.0));
  return MapSnapshot(m);
}

RoadSurfaceQuery query(double x, double z_prior, double yaw) {
  RoadSurfaceQuery q;
  q.position_m = core::Vector3(x, 0.0, z_prior);
  q.z_tolerance_m = 4.0;
  q.yaw_rad = yaw;
  q.types = {"line_thin", "line_thick", "curbstone"};
  return q;
}

TEST(RoadSurface, HeightAndGradeOfTheMarkingsAroundTheVehicle) {
  const MapSnapshot map = hillMap();
  // GPS altitude 1.5 m off: the road's own height comes back, the sign and the bridge are left out.
  const auto s = roadSurfaceAt(map, query(42.0, 2.1 + 1.5, 0.0));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->polylines, 2);
  EXPECT_NEAR(s->z_m, kGrade * 42.0, 1e-9);
  EXPECT_NEAR(std::sqrt(s->z_variance_m2), 0.1, 1e-6);  // both lines agree: the floor
  ASSERT_TRUE(s->has_alpha);
  EXPECT_NEAR(s->alpha_rad, std::atan(kGrade), 1e-9);
  // Driving the other way the same road goes down.
  const auto back = roadSurfaceAt(map, query(42.0, 2.1, M_PI));
  ASSERT_TRUE(back && back->has_alpha);
  EXPECT_NEAR(back->alpha_rad, -std::atan(kGrade), 1e-9);
}

TEST(RoadSurface, CrossingTheLinesGivesNoGradeAndNothingNearbyGivesNone) {
  const MapSnapshot map = hillMap();
  const auto across = roadSurfaceAt(map, query(42.0, 2.1, M_PI / 2));  // heading across the markings
  ASSERT_TRUE(across);
  EXPECT_FALSE(across->has_alpha);
  EXPECT_NEAR(across->z_m, kGrade * 42.0, 1e-9);
  EXPECT_FALSE(roadSurfaceAt(map, query(300.0, 0.0, 0.0)));  // 200 m past the map's end
  RoadSurfaceQuery bad = query(42.0, 2.1, 0.0);
  bad.position_m.x() = std::nan("");
  EXPECT_FALSE(roadSurfaceAt(map, bad));
}

}  // namespace
}  // namespace dkff_localization

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
