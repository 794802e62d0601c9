// HD map snapshot (elements by id and by distance) and the region bookkeeping of the map cache.
#include <gtest/gtest.h>

#include <cmath>

#include "dkff_localization/ros/map_cache.h"

namespace dkff_localization {
namespace {

geometry_msgs::Point point(double x, double y, double z = 0.0) {
  geometry_msgs::Point p;
  p.x = x;
  p.y = y;
  p.z = z;
  return p;
}

HdMap testMap() {
  HdMap m;
  m.header.frame_id = "map";
  m.projection = "utm";
  m.origin_latitude = 49.0;
  m.origin_longitude = 8.4;
  for (int i = 0; i < 5; ++i) {
    MapLandmark l;
    l.id = 100 + i;
    l.type = i % 2 ? "pole" : "traffic_sign";
    l.position = point(10.0 * i, 0.0, 2.0);
    m.landmarks.push_back(l);
  }
  MapPolyline a;  // along x at y = 2, from x = 0 to 100: its middle is near (50, 0) though no vertex is
  a.id = 1;
  a.type = "line_thin";
  a.points = {point(0, 2), point(100, 2)};
  MapPolyline b;
  b.id = 2;
  b.type = "curbstone";
  b.points = {point(0, 50), point(100, 50)};
  m.polylines = {a, b};
  return m;
}

TEST(MapSnapshot, ElementsByIdAndByDistance) {
  const MapSnapshot map(testMap());
  EXPECT_EQ(map.numLandmarks(), 5u);
  EXPECT_EQ(map.numPolylines(), 2u);
  EXPECT_EQ(map.origin().projection, "utm");
  ASSERT_NE(map.landmark(102), nullptr);
  EXPECT_DOUBLE_EQ(map.landmark(102)->position_m.x(), 20.0);
  EXPECT_EQ(map.landmark(999), nullptr);
  EXPECT_EQ(map.polyline(2)->type, "curbstone");

  EXPECT_EQ(map.landmarksNear(core::Vector3(20, 0, 2), 10.5).size(), 3u);  // 10, 20, 30
  // A segment counts by its distance, not by its vertices.
  const auto near = map.polylinesNear(core::Vector3(50, 0, 0), 5.0);
  ASSERT_EQ(near.size(), 1u);
  EXPECT_EQ(near[0]->id, 1u);
  EXPECT_EQ(map.polylinesNear(core::Vector3(50, 30, 0), 25.0).size(), 1u);  // 28 m and 20 m away
  EXPECT_EQ(map.polylinesNear(core::Vector3(50, 30, 0), 29.0).size(), 2u);
  EXPECT_EQ(map.polylinesNear(core::Vector3(50, 30, 0), 29.0, {"curbstone"}).size(), 1u);
  EXPECT_TRUE(map.polylinesNear(core::Vector3(500, 500, 0), 50.0).empty());
}

TEST(MapSnapshot, SkipsUnusableElements) {
  HdMap m = testMap();
  m.landmarks[0].id = 0;                        // id 0 means "unknown" in detections
  m.landmarks[1].position.x = std::nan("");
  m.landmarks[2].id = 103;                      // duplicate of landmarks[3]
  m.polylines[0].points.resize(1);              // a single point is no line
  const MapSnapshot map(m);
  EXPECT_EQ(map.numLandmarks(), 2u);
  EXPECT_EQ(map.numPolylines(), 1u);
  EXPECT_EQ(map.skipped(), 4u);
}

TEST(MapCache, RegionsAreRefreshedAfterMovingTheRefreshDistance) {
  MapCache cache;
  EXPECT_EQ(cache.get(), nullptr);
  EXPECT_TRUE(cache.needsRegion(core::Vector3::Zero(), 100.0));  // nothing loaded yet
  cache.set(std::make_shared<MapSnapshot>(testMap()), core::Vector3(1000, 0, 0));
  ASSERT_NE(cache.get(), nullptr);
  EXPECT_FALSE(cache.needsRegion(core::Vector3(1099, 0, 50), 100.0));  // horizontal distance counts
  EXPECT_TRUE(cache.needsRegion(core::Vector3(1000, 100, 0), 100.0));
  cache.clear();
  EXPECT_EQ(cache.get(), nullptr);
}

}  // namespace
}  // namespace dkff_localization

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
