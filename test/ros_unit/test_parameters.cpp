// Parameter loading and validation: defaults, and bad values failing with a message that names the key.
#include <gtest/gtest.h>

#include <string>
#include <vector>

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
      {"status faster than output", [](XmlRpcValue& t) { t["local_filters_frequency"] = 60.0; },
       "~local_filters_frequency"},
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

TEST(Parameters, ErrorsNameTheUnitAndTheAllowedRange) {
  XmlRpcValue tree = minimalTree();
  tree["frequency"] = -5.0;
  EXPECT_EQ(errorOf(tree), "~frequency: must be in [0.1, 1000] Hz, got -5 Hz");
  tree = minimalTree();
  tree["motion"]["wheelbase"] = 0.0;
  EXPECT_EQ(errorOf(tree), "~motion.wheelbase: must be > 0 m, got 0 m");
  tree = minimalTree();
  tree["inputs"][0]["gate_probability"] = 1.0;
  EXPECT_EQ(errorOf(tree), "~inputs[0].gate_probability: must be in [0, 1), got 1");
  tree = minimalTree();
  tree["inputs"][2]["yaw_offset"] = 90.0;  // degrees
  EXPECT_EQ(errorOf(tree), "~inputs[2].yaw_offset: must be in [-2 pi, 2 pi] rad, got 90 rad");
  tree = minimalTree();
  tree["inputs"][1]["queue_size"] = 0;
  EXPECT_EQ(errorOf(tree), "~inputs[1].queue_size: must be >= 1 msgs, got 0 msgs");
}

TEST(Parameters, TypeSpecificDefaultsComeFromTheRegistry) {
  XmlRpcValue tree = minimalTree();
  tree["inputs"][2] = input("pose", "pose", "pose");
  const LocalizerParams p = loadLocalizerParams(tree, nullptr);
  EXPECT_DOUBLE_EQ(p.inputs[0].position_variance_m2, 25.0);  // gps: a fix without covariance
  EXPECT_DOUBLE_EQ(p.inputs[2].position_variance_m2, 1.0);   // pose: a pose without variance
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

/// A tree of `inputs` that starts at a configured pose.
XmlRpcValue tree(const std::vector<XmlRpcValue>& inputs, const std::string& model = "3d") {
  XmlRpcValue t;
  t["model"] = model;
  t["initialization"]["mode"] = "pose";
  t["inputs"].setSize(static_cast<int>(inputs.size()));
  for (std::size_t i = 0; i < inputs.size(); ++i) t["inputs"][static_cast<int>(i)] = inputs[i];
  return t;
}

TEST(InputTypeParameters, DefaultsIn3dAnd2d) {
  const LocalizerParams p3 =
      loadLocalizerParams(tree({input("p", "pose", "p"), input("t", "twist", "t")}), nullptr);
  const InputParams& pose = p3.inputs[0];
  EXPECT_EQ(pose.type, InputType::kPose);
  EXPECT_TRUE(pose.use_x && pose.use_y && pose.use_z && pose.use_yaw && pose.use_pitch);
  EXPECT_FALSE(pose.differential);
  EXPECT_EQ(p3.inputs[1].type, InputType::kTwist);
  EXPECT_TRUE(p3.inputs[1].use_speed && p3.inputs[1].use_yaw_rate && !p3.inputs[1].use_lateral_velocity);
  const LocalizerParams p2 = loadLocalizerParams(tree({input("p", "pose", "p")}, "2d"), nullptr);
  EXPECT_FALSE(p2.inputs[0].use_z || p2.inputs[0].use_pitch);
  EXPECT_STREQ(inputTypeName(InputType::kGnssHeading), "gnss_heading");
}

TEST(InputTypeParameters, BadValuesNameTheKey) {
  XmlRpcValue z2d = input("p", "pose", "p");
  z2d["use_z"] = true;
  EXPECT_NE(errorOf(tree({z2d}, "2d")).find("~inputs[0].use_z"), std::string::npos);
  XmlRpcValue none = input("p", "pose", "p");
  none["use_x"] = none["use_y"] = none["use_z"] = none["use_yaw"] = none["use_pitch"] = false;
  EXPECT_NE(errorOf(tree({none})).find("~inputs[0].use_x"), std::string::npos);
  XmlRpcValue degrees = input("h", "gnss_heading", "h");
  degrees["yaw_offset"] = 90.0;
  EXPECT_NE(errorOf(tree({degrees})).find("~inputs[0].yaw_offset"), std::string::npos);
  XmlRpcValue pitch2d = input("i", "imu", "i");
  pitch2d["use_pitch_rate"] = false;
  pitch2d["use_orientation_pitch"] = true;
  EXPECT_NE(errorOf(tree({pitch2d}, "2d")).find("use_orientation_pitch"), std::string::npos);
  XmlRpcValue twist = input("t", "twist", "t");
  twist["use_speed"] = twist["use_yaw_rate"] = false;
  EXPECT_NE(errorOf(tree({twist})).find("a twist input"), std::string::npos);
}

TEST(InputTypeParameters, ImuMayUseTheOrientationAlone) {
  XmlRpcValue i = input("i", "imu", "i");
  i["use_yaw_rate"] = i["use_pitch_rate"] = false;
  EXPECT_NE(errorOf(tree({i})), "");
  i["use_orientation_yaw"] = true;
  i["yaw_offset"] = 0.05;
  const LocalizerParams p = loadLocalizerParams(tree({i}), nullptr);
  EXPECT_TRUE(p.inputs[0].use_orientation_yaw);
  EXPECT_DOUBLE_EQ(p.inputs[0].yaw_offset_rad, 0.05);
}

TEST(InputTypeParameters, GpsVelocityTopicAddsAVelocityInput) {
  XmlRpcValue g = input("gnss", "gps", "gnss/fix");
  g["velocity_topic"] = "gnss/vel";
  g["gate_probability"] = 0.99;
  XmlRpcValue t = tree({g, input("o", "odometry", "o")});
  t["initialization"]["mode"] = "gps";
  const LocalizerParams p = loadLocalizerParams(t, nullptr);
  ASSERT_EQ(p.inputs.size(), 3u);
  const InputParams& v = p.inputs[2];
  EXPECT_EQ(v.type, InputType::kGpsVelocity);
  EXPECT_EQ(v.name, "gnss_velocity");
  EXPECT_EQ(v.filter.name, "gnss_velocity");
  EXPECT_EQ(v.topic, "gnss/vel");
  EXPECT_DOUBLE_EQ(v.filter.gate_probability, 0.99);
  EXPECT_TRUE(v.use_vertical_velocity);
  XmlRpcValue clash = tree({g, input("gnss_velocity", "odometry", "o")});
  clash["initialization"]["mode"] = "gps";
  EXPECT_NE(errorOf(clash).find("already an input's name"), std::string::npos);
}

}  // namespace
}  // namespace dkff_localization

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
