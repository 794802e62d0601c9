// The input types in one table (src/ros/input_registry.cpp): per type its name, message, parameter keys
// (param_schema.h), type-specific defaults, rules between keys and message channel (input_channel.h).
// loadInputParams, the node's subscriptions, the bag replay and the documentation generator
// (dkff_param_schema) read it; docs/ARCHITECTURE.md, "Adding a sensor type" shows how a type is added.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dkff_localization/ros/param_schema.h"
#include "dkff_localization/ros/parameters.h"

namespace dkff_localization {

class InputChannel;  // input_channel.h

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
