// The calibration seeds (core/calibration.h): an odometry input's speed scale factor and an IMU input's
// yaw-rate bias from a file of ~save_time_offsets replace the priors of their online estimates. Which types
// take a seed, and how, is their registry entry's traits.seed (input_registry.cpp), as are the keys.
#include <cmath>

#include "dkff_localization/ros/input_registry.h"
#include "dkff_localization/ros/parameters.h"

namespace dkff_localization {

void applyCalibrationSeeds(const ParamReader& seeds, std::vector<InputParams>& inputs) {
  for (InputParams& in : inputs) {
    if (!seeds.has(in.name)) continue;
    const auto& seed = inputType(in.type).traits.seed;
    if (!seed) {
      std::string types;
      for (const auto& info : inputTypes()) {
        if (info.traits.seed) types += (types.empty() ? "" : ", ") + info.name;
      }
      seeds.fail(in.name, "calibration seeds are for inputs of type " + types + " (an online calibration)");
    }
    seed(seeds, in);
  }
}

}  // namespace dkff_localization
