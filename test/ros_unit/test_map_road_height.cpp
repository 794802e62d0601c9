// An odometry input's road_height_from_map (map_road_height_input.cpp): a local filter of its own that holds
// the height at the map's road surface, once per road_height_spacing of travel; and detections without a map
// candidate are counted (no_map_candidate), not dropped silently.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "dkff_localization/ros/localizer_core.h"

namespace dkff_localization {
namespace {

constexpr double kGrade = 0.05;  // the road climbs 5 % along +x

MapPolyline marking(std::uint64_t id, double y) {
  MapPolyline pl;
  pl.id = id;
  pl.type = "line_thin";
  for (double x = -20.0; x <= 200.0; x += 5.0) {
    geometry_msgs::Point p;
    p.x = x, p.y = y, p.z = kGrade * x;
    pl.points.push_back(p);
  }
  return pl;
}

HdMap hill() {
  HdMap m;
  m.header.frame_id = "map";
  m.polylines.push_back(marking(1, 1.75));
  m.polylines.push_back(marking(2, -1.75));
  return m;
}

XmlRpc::XmlRpcValue config(bool from_map) {
  XmlRpc::XmlRpcValue tree;
  tree["model"] = "3d";
  tree["initialization"]["mode"] = "pose";
  tree["initialization"]["pose"].setSize(4);
  for (int i = 0; i < 4; ++i) tree["initialization"]["pose"][i] = 0.0;
  tree["initialization"]["pose"][2] = 0.8;  // 0.8 m above the road
  tree["initialization"]["position_stddev"] = 1.0;
  tree["inputs"].setSize(2);
  tree["inputs"][0]["name"] = "wheels";
  tree["inputs"][0]["type"] = "odometry";
  tree["inputs"][0]["topic"] = "wheel/odom";
  tree["inputs"][0]["road_height_from_map"] = from_map;
  tree["inputs"][1]["name"] = "lidar";
  tree["inputs"][1]["type"] = "points3d";
  tree["inputs"][1]["topic"] = "lidar/points";
  return tree;
}

nav_msgs::Odometry odom(double t_s, double speed_mps) {
  nav_msgs::Odometry o;
  o.header.stamp.fromSec(t_s);
  o.header.frame_id = "odom";
  o.child_frame_id = "base_link";
  o.twist.twist.linear.x = speed_mps;
  o.twist.covariance[0] = o.twist.covariance[7] = o.twist.covariance[35] = 0.01;
  return o;
}

struct Drive {
  double z_m = 0.0, z_stddev_m = 0.0, true_z_m = 0.0;
};

/// 8 s at 5 m/s up the hill (40 m): the estimated height against the road's.
Drive drive(LocalizerCore& core, bool with_map) {
  if (with_map) core.setMap(hill());
  double t = 1.0;
  for (int k = 0; k < 160; ++k, t += 0.05) {
    core.addOdometry(0, odom(t, 5.0), t);
    if (core.numInputs() > 2) core.addMapRoadHeight(2, odom(t, 5.0), t);
    core.update(t);
  }
  core::Vector x;
  core::Matrix P;
  EXPECT_TRUE(core.estimate(t, x, P));
  const core::StateIndex& idx = core.stateIndex();
  return {x(idx.z), std::sqrt(P(idx.z, idx.z)), kGrade * x(idx.x)};
}

TEST(MapRoadHeight, TheLoaderAddsALocalFilterThatHoldsTheHeightOnTheRoad) {
  LocalizerCore core(loadLocalizerParams(config(true), nullptr), std::make_shared<tf2::BufferCore>());
  ASSERT_EQ(core.numInputs(), 3u);  // wheels, lidar, and wheels_road_height from road_height_from_map
  EXPECT_EQ(core.params().inputs[2].name, "wheels_road_height");
  EXPECT_EQ(core.params().inputs[2].topic, "wheel/odom");
  const Drive d = drive(core, true);
  EXPECT_NEAR(d.z_m, d.true_z_m, 0.1);
  EXPECT_LT(d.z_stddev_m, 0.2);  // 0.1 m per map height; the climb angle's uncertainty grows it in between
  EXPECT_LT(std::abs(d.z_m - d.true_z_m), 3.0 * d.z_stddev_m);
  // Once per 5 m of travel (39 m after the first message), not at 20 Hz.
  const auto status = core.filterStatus(ros::Time(10.0));
  EXPECT_EQ(status.filters[2].type, "map_road_height");
  EXPECT_GE(status.filters[2].used, 7u);
  EXPECT_LE(status.filters[2].used, 9u);
}

TEST(MapRoadHeight, WithoutItOrWithoutAMapTheHeightIsNotHeld) {
  LocalizerCore plain(loadLocalizerParams(config(false), nullptr), std::make_shared<tf2::BufferCore>());
  ASSERT_EQ(plain.numInputs(), 2u);
  const Drive d = drive(plain, true);
  EXPECT_GT(std::abs(d.z_m - d.true_z_m), 0.5);  // the start's 0.8 m error and the climb stay
  EXPECT_GT(d.z_stddev_m, 0.5);
  LocalizerCore no_map(loadLocalizerParams(config(true), nullptr), std::make_shared<tf2::BufferCore>());
  drive(no_map, false);
  EXPECT_EQ(no_map.filterStats(2).used, 0u);
  EXPECT_GT(no_map.inputStats(2).not_ready, 0u);  // counted as skipped: no map yet
}

TEST(MapRoadHeight, The2dModelRefusesIt) {
  XmlRpc::XmlRpcValue tree = config(true);
  tree["model"] = "2d";
  EXPECT_THROW(loadLocalizerParams(tree, nullptr), ParameterError);
}

TEST(NoMapCandidate, ADetectionWithNothingOfTheMapInRangeIsCounted) {
  LocalizerCore core(loadLocalizerParams(config(false), nullptr), std::make_shared<tf2::BufferCore>());
  core.setMap(hill());  // polylines only: no landmark for a point detection to match
  core.addOdometry(0, odom(1.0, 0.0), 1.0);
  core.update(1.0);
  ASSERT_TRUE(core.initialized());
  PointDetectionArray a;
  a.header.stamp.fromSec(1.05);
  a.header.frame_id = "base_link";
  a.detections.resize(2);
  for (auto& d : a.detections) {
    d.position.x = 10.0;
    d.covariance = {0.1, 0, 0, 0, 0.1, 0, 0, 0, 0.1};
  }
  core.addPointDetections(1, a, 1.05);
  core.update(1.1);
  EXPECT_EQ(core.inputStats(1).no_map_candidate, 2u);
  EXPECT_EQ(core.filterStatus(ros::Time(1.1)).filters[1].no_map_candidate, 2u);
  EXPECT_EQ(core.filterStats(1).used, 0u);
}

}  // namespace
}  // namespace dkff_localization

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
