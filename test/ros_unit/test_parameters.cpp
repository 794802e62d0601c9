// Parameter loading and validation: defaults, and bad values failing with a message that names the key.
#include <gtest/gtest.h>

#include <string>

#include "dkff_localization/ros/parameters.h"

namespace dkff_localization {
namespace {

using XmlRpc::XmlRpcValue;

XmlRpcValue input(const std::string& name, const std::string& type, const std::string& topic) {
  XmlRpcValue v;
  v["name"] = name;
  v["type"] = type;
  v["topic"] = topic;
  return v;
}

XmlRpcValue minimalTree() {
  XmlRpcValue tree;
  tree["inputs"].setSize(3);
  tree["inputs"][0] = input("gps", "gps", "gps/fix");
  tree["inputs"][1] = input("odom", "odometry", "wheel/odom");
  tree["inputs"][2] = input("imu", "imu", "imu/data");
  return tree;
}

/// The ParameterError message of loading `tree` ("" when it loads).
std::string errorOf(const XmlRpcValue& tree) {
  try {
    loadLocalizerParams(tree, nullptr);
  } catch (const ParameterError& e) {
    return e.what();
  }
  return "";
}

TEST(Parameters, DefaultsOfAMinimalConfig) {
  std::vector<std::string> unused;
  const LocalizerParams p = loadLocalizerParams(minimalTree(), &unused);
  EXPECT_TRUE(unused.empty());
  EXPECT_EQ(p.model, "3d");
  EXPECT_DOUBLE_EQ(p.frequency_hz, 30.0);
  EXPECT_EQ(p.map_frame, "map");
  EXPECT_EQ(p.odom_frame, "odom");
  EXPECT_EQ(p.base_frame, "base_link");
  ASSERT_EQ(p.inputs.size(), 3u);
  EXPECT_EQ(p.inputs[0].type, InputType::kGps);
  EXPECT_TRUE(p.inputs[0].use_altitude);       // 3d default
  EXPECT_TRUE(p.inputs[2].use_pitch_rate);     // 3d default
  EXPECT_EQ(p.inputs[1].filter.name, "odom");
  EXPECT_DOUBLE_EQ(p.inputs[1].filter.gate_probability, 0.999);
  EXPECT_EQ(p.inputs[1].filter.max_iterations, 1);
  EXPECT_FALSE(p.carProfile());                // auto without steering -> skid
  EXPECT_EQ(p.motion.profile, core::VehicleProfile::kSkid);
}

TEST(Parameters, IntegersAreAcceptedAsNumbers) {
  XmlRpcValue tree = minimalTree();
  tree["frequency"] = 50;  // YAML `50`
  EXPECT_DOUBLE_EQ(loadLocalizerParams(tree, nullptr).frequency_hz, 50.0);
}

TEST(Parameters, SteeringInputSelectsTheCarProfile) {
  XmlRpcValue tree = minimalTree();
  tree["inputs"].setSize(4);
  tree["inputs"][3] = input("steer", "steering", "vehicle/steering_angle");
  const LocalizerParams p = loadLocalizerParams(tree, nullptr);
  EXPECT_TRUE(p.carProfile());
  EXPECT_EQ(p.motion.profile, core::VehicleProfile::kCar);
  tree["vehicle_profile"] = "skid";
  EXPECT_FALSE(loadLocalizerParams(tree, nullptr).carProfile());
}

TEST(Parameters, CameraLinesIterateTheirLinearizationByDefault) {
  XmlRpcValue tree = minimalTree();
  tree["inputs"][2] = input("lines", "camera_lines", "camera/lane_lines");
  tree["inputs"][2]["camera_info_topic"] = "camera/camera_info";
  EXPECT_EQ(loadLocalizerParams(tree, nullptr).inputs[2].filter.max_iterations, 3);
  tree["inputs"][2]["max_iterations"] = 1;
  EXPECT_EQ(loadLocalizerParams(tree, nullptr).inputs[2].filter.max_iterations, 1);
}

TEST(Parameters, MisspelledKeysAreReported) {
  XmlRpcValue tree = minimalTree();
  tree["frequencyy"] = 10.0;
  tree["inputs"][0]["gate_probabilty"] = 0.9;
  std::vector<std::string> unused;
  loadLocalizerParams(tree, &unused);
  ASSERT_EQ(unused.size(), 2u);
  EXPECT_NE(std::find(unused.begin(), unused.end(), "~frequencyy"), unused.end());
  EXPECT_NE(std::find(unused.begin(), unused.end(), "~inputs[0].gate_probabilty"), unused.end());
}

struct BadCase {
  const char* what;
  std::function<void(XmlRpcValue&)> edit;
  const char* key;  ///< must appear in the message
};

TEST(Parameters, BadValuesFailNamingTheKey) {
  const std::vector<BadCase> cases = {
      {"no inputs", [](XmlRpcValue& t) { t = XmlRpcValue(); t["model"] = "3d"; }, "~inputs"},
      {"empty inputs", [](XmlRpcValue& t) { XmlRpcValue empty; empty.setSize(0); t["inputs"] = empty; }, "~inputs"},
      {"negative frequency", [](XmlRpcValue& t) { t["frequency"] = -1.0; }, "~frequency"},
      {"string frequency", [](XmlRpcValue& t) { t["frequency"] = "fast"; }, "~frequency"},
      {"unknown model", [](XmlRpcValue& t) { t["model"] = "4d"; }, "~model"},
      {"unknown profile", [](XmlRpcValue& t) { t["vehicle_profile"] = "tank"; }, "~vehicle_profile"},
      {"same frames", [](XmlRpcValue& t) { t["odom_frame"] = "map"; }, "~odom_frame"},
      {"negative window", [](XmlRpcValue& t) { t["out_of_order_window"] = -0.1; }, "~out_of_order_window"},
      {"tf timeout > window", [](XmlRpcValue& t) { t["transform_timeout"] = 2.0; }, "~transform_timeout"},
      {"zero wheelbase", [](XmlRpcValue& t) { t["motion"]["wheelbase"] = 0.0; }, "~motion.wheelbase"},
      {"negative psd", [](XmlRpcValue& t) { t["motion"]["accel_psd"] = -1.0; }, "~motion.accel_psd"},
      {"gate probability 1", [](XmlRpcValue& t) { t["inputs"][0]["gate_probability"] = 1.0; },
       "~inputs[0].gate_probability"},
      {"missing topic", [](XmlRpcValue& t) { t["inputs"][1] = XmlRpcValue(); t["inputs"][1]["name"] = "o";
                                             t["inputs"][1]["type"] = "odometry"; }, "~inputs[1].topic"},
      {"missing name", [](XmlRpcValue& t) { t["inputs"][1]["name"] = ""; }, "~inputs[1].name"},
      {"unknown type", [](XmlRpcValue& t) { t["inputs"][2]["type"] = "sonar"; }, "~inputs[2].type"},
      {"duplicate name", [](XmlRpcValue& t) { t["inputs"][2]["name"] = "gps"; }, "~inputs[2].name"},
      {"input not a map", [](XmlRpcValue& t) { t["inputs"][2] = "imu"; }, "~inputs[2]"},
      {"odometry uses nothing", [](XmlRpcValue& t) {
         t["inputs"][1]["use_speed"] = false; t["inputs"][1]["use_yaw_rate"] = false; }, "~inputs[1].use_speed"},
      {"bool as string", [](XmlRpcValue& t) { t["inputs"][1]["use_speed"] = "yes"; }, "~inputs[1].use_speed"},
      {"camera without camera_info", [](XmlRpcValue& t) { t["inputs"][2] = input("c", "camera_lines", "l"); },
       "~inputs[2].camera_info_topic"},
      {"altitude in 2d", [](XmlRpcValue& t) { t["model"] = "2d"; t["inputs"][0]["use_altitude"] = true; },
       "~inputs[0].use_altitude"},
      {"road height in 2d", [](XmlRpcValue& t) { t["model"] = "2d"; t["inputs"][2] = input("r", "road_height", "r"); },
       "~inputs[2].type"},
      {"gps mode without gps", [](XmlRpcValue& t) { t["inputs"][0] = input("w", "odometry", "w2"); },
       "~initialization.mode"},
      {"bad pose", [](XmlRpcValue& t) { t["initialization"]["pose"].setSize(2); t["initialization"]["pose"][0] = 0.0;
                                        t["initialization"]["pose"][1] = 0.0; }, "~initialization.pose"},
      {"heading from a non-imu", [](XmlRpcValue& t) { t["initialization"]["heading_from_imu"] = "gps"; },
       "~initialization.heading_from_imu"},
      {"refresh >= radius", [](XmlRpcValue& t) { t["map"]["refresh_distance"] = 500.0; }, "~map.refresh_distance"},
      {"unknown map source", [](XmlRpcValue& t) { t["map"]["source"] = "file"; }, "~map.source"},
      {"latitude out of range", [](XmlRpcValue& t) { t["gps_origin"]["latitude"] = 91.0;
                                                     t["gps_origin"]["longitude"] = 8.0; }, "~gps_origin.latitude"},
      {"origin without longitude", [](XmlRpcValue& t) { t["gps_origin"]["latitude"] = 49.0; },
       "~gps_origin.longitude"},
  };
  for (const auto& c : cases) {
    XmlRpcValue tree = minimalTree();
    c.edit(tree);
    const std::string error = errorOf(tree);
    EXPECT_NE(error.find(c.key), std::string::npos) << c.what << ": got '" << error << "'";
  }
}

TEST(Parameters, GpsOriginIsOptional) {
  XmlRpcValue tree = minimalTree();
  EXPECT_TRUE(loadLocalizerParams(tree, nullptr).gps_origin.projection.empty());
  tree["gps_origin"]["latitude"] = 49.0;
  tree["gps_origin"]["longitude"] = 8.4;
  const LocalizerParams p = loadLocalizerParams(tree, nullptr);
  EXPECT_EQ(p.gps_origin.projection, "utm");
  EXPECT_DOUBLE_EQ(p.gps_origin.latitude_deg, 49.0);
}

}  // namespace
}  // namespace dkff_localization

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
