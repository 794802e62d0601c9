// The calibration seeds (core/calibration.h): an odometry input's speed scale factor and an IMU input's
// yaw-rate bias from a file of ~save_time_offsets replace the priors of their online estimates. The per-input
// calibration keys are in the input registry (input_registry.cpp).
#include <cmath>

#include "dkff_localization/ros/parameters.h"

namespace dkff_localization {

void applyCalibrationSeeds(const ParamReader& seeds, std::vector<InputParams>& inputs) {
  for (InputParams& in : inputs) {
    if (!seeds.has(in.name)) continue;
    if (in.type == InputType::kOdometry) {
      const double factor = seeds.getInRange(in.name, 1.0 + in.scale_estimation.prior, 0.55, 1.45);
      in.scale_estimation.prior = factor - 1.0;
    } else if (in.type == InputType::kImu) {
      in.gyro_bias_estimation.prior = seeds.getInRange(in.name, in.gyro_bias_estimation.prior, -1.0, 1.0);
    } else {
      seeds.fail(in.name, "calibration seeds are for odometry (scale factor) and imu (gyro bias) inputs");
    }
  }
}

}  // namespace dkff_localization
