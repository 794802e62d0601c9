#include "dkff_localization/core/motion_params.h"

#include <cmath>

namespace dkff_localization {
namespace core {

bool vehicleProfileFromString(const std::string& name, VehicleProfile& profile) {
  if (name == "car") {
    profile = VehicleProfile::kCar;
    return true;
  }
  if (name == "skid") {
    profile = VehicleProfile::kSkid;
    return true;
  }
  return false;
}

const char* toString(VehicleProfile profile) { return profile == VehicleProfile::kCar ? "car" : "skid"; }

namespace {

bool nonNegativeFinite(double v) { return std::isfinite(v) && v >= 0.0; }
// A time constant may be +inf (no relaxation) but must be positive.
bool positiveOrInfinite(double v) { return !std::isnan(v) && v > 0.0; }

}  // namespace

std::string MotionParams::validate() const {
  if (!(std::isfinite(wheelbase_m) && wheelbase_m > 0.0)) return "wheelbase_m must be positive and finite";
  if (!nonNegativeFinite(accel_psd_m2_s3)) return "accel_psd_m2_s3 must be >= 0 and finite";
  if (!nonNegativeFinite(side_slip_psd_m2_s3)) return "side_slip_psd_m2_s3 must be >= 0 and finite";
  if (!positiveOrInfinite(side_slip_time_constant_s)) return "side_slip_time_constant_s must be > 0";
  if (!nonNegativeFinite(yaw_accel_psd_rad2_s3)) return "yaw_accel_psd_rad2_s3 must be >= 0 and finite";
  if (!nonNegativeFinite(yaw_slip_psd_rad2_s3)) return "yaw_slip_psd_rad2_s3 must be >= 0 and finite";
  if (!positiveOrInfinite(yaw_slip_time_constant_s)) return "yaw_slip_time_constant_s must be > 0";
  if (!nonNegativeFinite(steering_rate_psd_rad2_s)) return "steering_rate_psd_rad2_s must be >= 0 and finite";
  if (!nonNegativeFinite(pitch_accel_psd_rad2_s3)) return "pitch_accel_psd_rad2_s3 must be >= 0 and finite";
  if (!positiveOrInfinite(pitch_time_constant_s)) return "pitch_time_constant_s must be > 0";
  if (!nonNegativeFinite(c1_psd_1_m4_s)) return "c1_psd_1_m4_s must be >= 0 and finite";
  if (!(std::isfinite(max_step_s) && max_step_s > 0.0)) return "max_step_s must be positive and finite";
  if (max_substeps < 1) return "max_substeps must be >= 1";
  if (!(max_climb_angle_rad > 0.0 && max_climb_angle_rad < M_PI / 2)) {
    return "max_climb_angle_rad must be in (0, pi/2)";
  }
  if (!(max_steering_angle_rad > 0.0 && max_steering_angle_rad < M_PI / 2)) {
    return "max_steering_angle_rad must be in (0, pi/2)";
  }
  return std::string();
}

}  // namespace core
}  // namespace dkff_localization
