// The schema tables of the localizer's parameters (param_schema.h), one per struct; the keys of each input
// type are in its entry of the input registry (input_registry.h).
#pragma once

#include "dkff_localization/ros/param_schema.h"
#include "dkff_localization/ros/parameters.h"

namespace dkff_localization {

const ParamTable<LocalizerParams>& topLevelParams();   ///< ~frequency, ~model, ...
const ParamTable<core::MotionParams>& motionParams();  ///< ~motion.*
const ParamTable<InitializationParams>& initializationParams();  ///< ~initialization.*
const ParamTable<MapParams>& mapParams();              ///< ~map.*
const ParamTable<RobustnessParams>& robustnessParams();  ///< ~robustness.*
const ParamTable<GeodeticOrigin>& gpsOriginParams();   ///< ~gps_origin.* (the block is optional)
const ParamTable<InputParams>& commonInputParams();    ///< ~inputs[i].* of every type

/// Documentation rows of keys that are structure, not values (inputs, time_offset_seeds, calibration_seeds).
std::vector<ParamRow> structuralParamRows();

}  // namespace dkff_localization
