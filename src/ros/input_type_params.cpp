// The per-type keys of the inputs pose, twist (and odometry), gnss_heading, the imu orientation and the gps
// velocity; loadInputParams (parameters.cpp) calls them by type. Every key is in config/default.yaml.
#include <cmath>
#include <set>

#include "dkff_localization/ros/parameters.h"

namespace dkff_localization {

namespace {

/// [rad] within one turn either way: a larger offset is a unit mistake (degrees).
double yawOffset(const ParamReader& r) { return r.getInRange("yaw_offset", 0.0, -2.0 * M_PI, 2.0 * M_PI); }

double orientationVariance(const ParamReader& r, const InputParams& p) {
  return r.getPositive("orientation_variance", p.orientation_variance_rad2);
}

}  // namespace

void loadPoseInputParams(const ParamReader& r, bool model_3d, InputParams& p) {
  p.use_x = r.getBool("use_x", true);
  p.use_y = r.getBool("use_y", true);
  p.use_z = r.getBool("use_z", model_3d);
  p.use_yaw = r.getBool("use_yaw", true);
  p.use_pitch = r.getBool("use_pitch", model_3d);
  if (!model_3d && p.use_z) r.fail("use_z", "the 2d model has no height");
  if (!model_3d && p.use_pitch) r.fail("use_pitch", "the 2d model has no climb angle");
  if (!p.use_x && !p.use_y && !p.use_z && !p.use_yaw && !p.use_pitch) {
    r.fail("use_x", "a pose input must use at least one of x, y, z, yaw, pitch");
  }
  p.differential = r.getBool("differential", false);
  // Unknown (zero) variances of the message: position and orientation.
  p.position_variance_m2 = r.getPositive("position_variance", 1.0);
  p.orientation_variance_rad2 = orientationVariance(r, p);
}

void loadTwistInputParams(const ParamReader& r, InputParams& p) {
  p.use_speed = r.getBool("use_speed", p.use_speed);
  p.use_yaw_rate = r.getBool("use_yaw_rate", p.use_yaw_rate);
  p.use_lateral_velocity = r.getBool("use_lateral_velocity", p.use_lateral_velocity);
  if (!p.use_speed && !p.use_yaw_rate && !p.use_lateral_velocity) {
    r.fail("use_speed", std::string(p.type == InputType::kTwist ? "a twist" : "an odometry") +
                            " input must use at least one of speed, yaw rate, lateral velocity");
  }
  p.speed_variance = r.getPositive("speed_variance", p.speed_variance);
  p.yaw_rate_variance = r.getPositive("yaw_rate_variance", p.yaw_rate_variance);
  p.lateral_velocity_variance = r.getPositive("lateral_velocity_variance", p.lateral_velocity_variance);
}

void loadImuOrientationParams(const ParamReader& r, bool model_3d, InputParams& p) {
  p.use_orientation_yaw = r.getBool("use_orientation_yaw", false);
  p.use_orientation_pitch = r.getBool("use_orientation_pitch", false);
  if (!model_3d && p.use_orientation_pitch) r.fail("use_orientation_pitch", "the 2d model has no climb angle");
  p.yaw_offset_rad = yawOffset(r);
  p.orientation_variance_rad2 = orientationVariance(r, p);
}

void loadGnssHeadingParams(const ParamReader& r, InputParams& p) {
  p.use_orientation_yaw = true;
  p.use_orientation_pitch = false;
  p.yaw_offset_rad = yawOffset(r);
  p.orientation_variance_rad2 = orientationVariance(r, p);
}

void loadGpsVelocityParams(const ParamReader& r, InputParams& p) {
  p.velocity_topic = r.getString("velocity_topic", "");
  p.velocity_variance = r.getPositive("velocity_variance", p.velocity_variance);
}

void addGpsVelocityInputs(const ParamReader& root, std::vector<InputParams>& inputs, bool model_3d) {
  std::set<std::string> names;
  for (const auto& in : inputs) names.insert(in.name);
  const std::size_t configured = inputs.size();
  for (std::size_t i = 0; i < configured; ++i) {
    if (inputs[i].type != InputType::kGps || inputs[i].velocity_topic.empty()) continue;
    // A local filter of its own (the velocity has its own rate, stamps and faults), with the fix's filter
    // options and fixed time offset (the same receiver); an online offset is estimated for the fixes only.
    InputParams v = inputs[i];
    v.type = InputType::kGpsVelocity;
    v.name = inputs[i].name + "_velocity";
    v.filter.name = v.name;
    v.topic = inputs[i].velocity_topic;
    v.velocity_topic.clear();
    v.estimate_time_offset = false;
    v.use_vertical_velocity = model_3d;
    if (!names.insert(v.name).second) {
      root.fail("inputs", "the velocity of gps input '" + inputs[i].name + "' is named '" + v.name +
                              "', which is already an input's name");
    }
    inputs.push_back(v);
  }
}

}  // namespace dkff_localization
