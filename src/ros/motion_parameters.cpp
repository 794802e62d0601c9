// The `motion` parameter struct -> core::MotionParams (process-noise spectral densities, docs/MODEL.md).
#include "dkff_localization/ros/parameters.h"

namespace dkff_localization {

core::MotionParams loadMotionParams(const ParamReader& r) {
  core::MotionParams m;
  m.wheelbase_m = r.getPositive("wheelbase", m.wheelbase_m);
  m.accel_psd_m2_s3 = r.getPositive("accel_psd", m.accel_psd_m2_s3);
  m.side_slip_psd_m2_s3 = r.getPositive("side_slip_psd", m.side_slip_psd_m2_s3);
  m.side_slip_time_constant_s = r.getPositive("side_slip_time_constant", m.side_slip_time_constant_s);
  m.yaw_accel_psd_rad2_s3 = r.getPositive("yaw_accel_psd", m.yaw_accel_psd_rad2_s3);
  m.yaw_slip_psd_rad2_s3 = r.getPositive("yaw_slip_psd", m.yaw_slip_psd_rad2_s3);
  m.yaw_slip_time_constant_s = r.getPositive("yaw_slip_time_constant", m.yaw_slip_time_constant_s);
  m.steering_rate_psd_rad2_s = r.getPositive("steering_rate_psd", m.steering_rate_psd_rad2_s);
  m.pitch_accel_psd_rad2_s3 = r.getPositive("pitch_accel_psd", m.pitch_accel_psd_rad2_s3);
  m.pitch_time_constant_s = r.getPositive("pitch_time_constant", m.pitch_time_constant_s);
  m.c1_psd_1_m4_s = r.getPositive("c1_psd", m.c1_psd_1_m4_s);
  m.max_step_s = r.getInRange("max_step", m.max_step_s, 1e-4, 1.0);
  m.max_climb_angle_rad = r.getInRange("max_climb_angle", m.max_climb_angle_rad, 0.01, 1.5);
  m.max_steering_angle_rad = r.getInRange("max_steering_angle", m.max_steering_angle_rad, 0.01, 1.5);
  const std::string problem = m.validate();
  if (!problem.empty()) throw ParameterError(r.path("").substr(0, r.path("").size() - 1), problem);
  return m;
}

}  // namespace dkff_localization
