// Per-input calibration parameters (core/calibration.h): an odometry input's speed scale error, an IMU
// input's yaw-rate bias and a GPS input's slowly varying position error, estimated online as states of the
// filter. Flat keys on the input, so that a
// misspelled one is reported like every other input key.
#include <cmath>

#include "dkff_localization/ros/parameters.h"

namespace dkff_localization {

void loadCalibrationParams(const ParamReader& r, InputParams& p) {
  if (p.type == InputType::kOdometry) {
    p.estimate_scale = r.getBool("estimate_scale", p.estimate_scale);
    core::CalibrationConfig& c = p.scale_estimation;
    c.prior_stddev = r.getPositive("scale_stddev", c.prior_stddev);
    c.bound = r.getInRange("scale_bound", c.bound, 1e-6, 0.45);
    c.process_noise = r.getNonNegative("scale_process_noise", c.process_noise);
    if (c.bound < c.prior_stddev) r.fail("scale_bound", "must be >= scale_stddev");
    if (p.estimate_scale && !p.use_speed && !p.use_lateral_velocity) {
      r.fail("estimate_scale", "needs use_speed or use_lateral_velocity (the scale applies to velocities)");
    }
  } else if (p.type == InputType::kGps) {
    p.estimate_bias = r.getBool("estimate_bias", p.estimate_bias);
    core::CalibrationConfig& c = p.position_bias_estimation;
    c.prior_stddev = r.getPositive("bias_stddev", c.prior_stddev);
    c.bound = r.getPositive("bias_bound", c.bound);
    c.time_constant_s = r.getPositive("bias_time_constant", c.time_constant_s);
    if (c.bound < c.prior_stddev) r.fail("bias_bound", "must be >= bias_stddev");
  } else if (p.type == InputType::kImu) {
    p.estimate_gyro_bias = r.getBool("estimate_gyro_bias", p.estimate_gyro_bias);
    core::CalibrationConfig& c = p.gyro_bias_estimation;
    c.prior_stddev = r.getPositive("gyro_bias_stddev", c.prior_stddev);
    c.bound = r.getPositive("gyro_bias_bound", c.bound);
    c.process_noise = r.getNonNegative("gyro_bias_process_noise", c.process_noise);
    if (c.bound < c.prior_stddev) r.fail("gyro_bias_bound", "must be >= gyro_bias_stddev");
    if (p.estimate_gyro_bias && !p.use_yaw_rate) r.fail("estimate_gyro_bias", "needs use_yaw_rate");
  }
}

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
