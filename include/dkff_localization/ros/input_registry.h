// The input types in one table (src/ros/input_registry.cpp): per type its name, message, parameter keys
// (param_schema.h), type-specific defaults, rules between keys, message channel (input_channel.h) and what
// the generic code asks of it (InputTraits). loadLocalizerParams, LocalizerCore, the node's subscriptions,
// the bag replay and the documentation generator (dkff_param_schema) read it; no other code switches on the
// type. docs/ARCHITECTURE.md, "Adding a sensor type" shows how a type is added.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dkff_localization/core/calibration.h"
#include "dkff_localization/core/measurement_model.h"
#include "dkff_localization/ros/param_schema.h"
#include "dkff_localization/ros/parameters.h"

namespace dkff_localization {

class InputChannel;  // input_channel.h

/// What LocalizerCore and the loader ask of a type beyond its keys and its channel. The defaults are those
/// of a plain sensor: its header frame is a sensor frame, nothing else.
struct InputTraits {
  /// header.frame_id is the sensor's frame (a lever arm from TF): checked on arrival (a world frame is
  /// refused). False for odometry (its header is the odom frame), a pose (a world frame), and messages
  /// without a lever arm (steering, road height).
  bool sensor_frame = true;
  /// Detections of map elements: held while the estimate is too uncertain to associate them
  /// (association_guard.h); fused ones keep the filter from re-initializing from GPS.
  bool map_relative = false;
  /// Its fixes build the GPS track that initializes (initialization.mode gps) and re-initializes the filter.
  bool gps_track = false;
  /// vehicle_profile auto: an input of this type makes the vehicle a car (a steered front axle).
  bool steering = false;
  /// May be initialization.heading_from_imu (its first orientation gives the initial yaw).
  bool heading_source = false;
  /// The row of the yaw rate in the z of its first measurement, -1 when it fuses none; it carries the
  /// GPS-track heading to the track's end (initialization, re-initialization). Null: never a yaw rate.
  std::function<int(const InputParams&)> yaw_rate_row;
  /// Its online calibration states (calibration.h) in state order; null or empty: none.
  std::function<std::vector<core::CalibrationConfig>(const InputParams&)> calibrations;
  /// Wraps a measurement for them (`first`: the state index of the first, `count`: how many).
  std::function<void(const InputParams&, int first, int count, core::Measurement&)> wrap_calibration;
  /// The states are a position bias per axis (LocalizerCore::positionBias), not one number (calibration()).
  bool position_bias = false;
  /// Its entry of ~calibration_seeds replaces the prior of its calibration; null: the type takes no seed.
  std::function<void(const ParamReader& seeds, InputParams&)> seed;
  /// The input the loader adds for one of this type (gps: velocity_topic, odometry: road_height_from_map),
  /// appended after the configured ones in the order of inputTypes(); null or nullopt: none.
  std::function<std::optional<InputParams>(const InputParams&, const LocalizerParams&)> derived;
};

struct InputTypeInfo {
  InputType type = InputType::kGps;
  std::string name;     ///< the `type` value of an `inputs` entry
  std::string message;  ///< the subscribed message type (documentation)
  std::string fused;    ///< what is fused (documentation)
  ParamTable<InputParams> keys;  ///< the type's own keys, after the common ones (param_tables.h)
  /// Defaults that differ from InputParams' initializers for this type (before any key is read).
  std::function<void(InputParams&)> preset;
  /// Rules between keys, after they are read: ParameterError naming the key.
  std::function<void(const ParamReader&, const LoadContext&, InputParams&)> check;
  /// Its message class and LocalizerCore entry point: the node's subscription, the bag replay, deliverMessage.
  std::shared_ptr<const InputChannel> channel;
  InputTraits traits;
  bool configurable = true;  ///< false: added by the loader (gps_velocity, from a gps input's velocity_topic)
};

/// Every type, configurable ones first in the order of docs/NODE.md.
const std::vector<InputTypeInfo>& inputTypes();
/// The entry of `type` (every InputType has one).
const InputTypeInfo& inputType(InputType type);
/// The names a user may give as `type`.
std::vector<std::string> configurableInputTypeNames();

/// An input's defaults before any key is read: InputParams{} with `type` and its preset.
InputParams inputDefaults(InputType type);

}  // namespace dkff_localization
