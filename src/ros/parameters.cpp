#include "dkff_localization/ros/parameters.h"

#include <set>

#include "dkff_localization/ros/input_registry.h"
#include "dkff_localization/ros/param_tables.h"

namespace dkff_localization {

namespace {

InputType parseType(const ParamReader& r) {
  const std::string t = r.getOneOf("type", "", configurableInputTypeNames());
  for (const auto& info : inputTypes()) {
    if (info.configurable && info.name == t) return info.type;
  }
  r.fail("type", "unknown input type");
}

void loadInitialization(const ParamReader& r, InitializationParams& p) {
  readFields(initializationParams(), r, LoadContext{}, p);
  if (p.pose.size() != 4) r.fail("pose", "must be [x, y, z, yaw] (4 numbers)");
}

void loadMap(const ParamReader& r, MapParams& p) {
  readFields(mapParams(), r, LoadContext{}, p);
  if (p.refresh_distance_m >= p.region_radius_m) {
    r.fail("refresh_distance", "must be smaller than region_radius, or the vehicle leaves the region first");
  }
}

void loadGpsOrigin(const ParamReader& r, GeodeticOrigin& o) {
  if (!r.has("projection") && !r.has("latitude") && !r.has("longitude")) return;  // not set: map's origin
  o.projection = "utm";  // the block's default projection
  readFields(gpsOriginParams(), r, LoadContext{}, o);
  GeodeticConverter check;
  std::string error;
  if (!check.configure(o, &error)) r.fail("latitude", error);
}

/// The inputs that configured ones add (their type's traits.derived: a gps input's velocity_topic, an
/// odometry input's road_height_from_map), appended in the order of the registry's types.
void addDerivedInputs(const ParamReader& root, LocalizerParams& p) {
  std::set<std::string> names;
  for (const auto& in : p.inputs) names.insert(in.name);
  const std::size_t configured = p.inputs.size();
  for (const auto& info : inputTypes()) {
    if (!info.traits.derived) continue;
    for (std::size_t i = 0; i < configured; ++i) {
      if (p.inputs[i].type != info.type) continue;
      std::optional<InputParams> added = info.traits.derived(p.inputs[i], p);
      if (!added) continue;
      if (!names.insert(added->name).second) {
        root.fail("inputs", "the " + inputType(added->type).name + " input of " + info.name + " input '" +
                                p.inputs[i].name + "' is named '" + added->name +
                                "', which is already an input's name");
      }
      p.inputs.push_back(std::move(*added));
    }
  }
}

}  // namespace

InputParams loadInputParams(const ParamReader& r, bool model_3d) {
  const LoadContext ctx{model_3d};
  const std::string name = r.requireString("name");
  const InputTypeInfo& info = inputType(parseType(r));
  InputParams p = inputDefaults(info.type);
  p.name = name;
  p.filter.name = name;
  readFields(commonInputParams(), r, ctx, p);
  const core::TimeOffsetConfig& offset = p.time_offset_estimation;
  if (offset.bound_s < offset.prior_stddev_s) r.fail("time_offset_bound", "must be >= time_offset_stddev");
  readFields(info.keys, r, ctx, p);
  info.check(r, ctx, p);
  return p;
}

bool LocalizerParams::carProfile() const {
  if (vehicle_profile == "car") return true;
  if (vehicle_profile == "skid") return false;
  for (const auto& in : inputs) {
    if (inputType(in.type).traits.steering) return true;
  }
  return false;
}

LocalizerParams loadLocalizerParams(const XmlRpc::XmlRpcValue& tree, std::vector<std::string>* unused_keys) {
  ParamReader r(tree, "~");
  LocalizerParams p;
  readFields(topLevelParams(), r, LoadContext{}, p);
  if (p.map_frame.empty()) r.fail("map_frame", "must not be empty");
  if (p.base_frame.empty()) r.fail("base_frame", "must not be empty");
  if (p.base_frame == p.map_frame || p.odom_frame == p.map_frame || p.odom_frame == p.base_frame) {
    r.fail("odom_frame", "map_frame, odom_frame and base_frame must be different");
  }
  // ~local_filters goes out with an output tick, so a higher rate could not be kept.
  if (p.local_filters_frequency_hz > p.frequency_hz) {
    r.fail("local_filters_frequency", "must not exceed frequency (the status goes out with an output tick)");
  }
  if (p.transform_timeout_s > p.dkff.out_of_order_window_s) {
    r.fail("transform_timeout", "must not exceed out_of_order_window (a delayed message would be too old)");
  }

  std::vector<std::string> unused;
  auto collect = [&unused](const ParamReader& child) {
    const auto u = child.unusedKeys();
    unused.insert(unused.end(), u.begin(), u.end());
  };

  const ParamReader motion = r.child("motion");
  p.motion = loadMotionParams(motion);
  collect(motion);
  const ParamReader init = r.child("initialization");
  loadInitialization(init, p.initialization);
  collect(init);
  const ParamReader map = r.child("map");
  loadMap(map, p.map);
  collect(map);
  const ParamReader origin = r.child("gps_origin");
  loadGpsOrigin(origin, p.gps_origin);
  collect(origin);
  const ParamReader robustness = r.child("robustness");
  p.robustness = loadRobustnessParams(robustness);
  collect(robustness);

  if (!r.has("inputs")) r.fail("inputs", "required list of inputs is missing (see config/default.yaml)");
  std::set<std::string> names;
  for (const auto& entry : r.childList("inputs")) {
    p.inputs.push_back(loadInputParams(entry, p.is3d()));
    if (!names.insert(p.inputs.back().name).second) {
      entry.fail("name", "duplicate input name '" + p.inputs.back().name + "'");
    }
    collect(entry);
  }
  if (p.inputs.empty()) r.fail("inputs", "must list at least one input");
  addDerivedInputs(r, p);
  // A saved seeds file (issue 8, time_offset_params.cpp) replaces the inputs' time_offset.
  const ParamReader seeds = r.child("time_offset_seeds");
  applyTimeOffsetSeeds(seeds, p.inputs);
  collect(seeds);
  const ParamReader calibration_seeds = r.child("calibration_seeds");
  applyCalibrationSeeds(calibration_seeds, p.inputs);
  collect(calibration_seeds);

  const std::string& imu_name = p.initialization.heading_from_imu;
  if (!imu_name.empty()) {
    bool found = false;
    for (const auto& in : p.inputs) {
      found = found || (in.name == imu_name && inputType(in.type).traits.heading_source);
    }
    if (!found) init.fail("heading_from_imu", "'" + imu_name + "' is not the name of an imu input");
  }
  if (p.initialization.mode == "gps") {
    bool gps = false;
    for (const auto& in : p.inputs) gps = gps || inputType(in.type).traits.gps_track;
    if (!gps) init.fail("mode", "'gps' needs a gps input; use 'pose' for GPS-free operation");
  }
  p.motion.profile = p.carProfile() ? core::VehicleProfile::kCar : core::VehicleProfile::kSkid;

  collect(r);
  if (unused_keys) *unused_keys = unused;
  return p;
}

}  // namespace dkff_localization
