// Parameters of the vehicle motion models Filter3D and Filter2D: the vehicle profile and the continuous
// process-noise spectral densities (units in the names). See docs/MODEL.md for the equations.
#pragma once

#include <string>

namespace dkff_localization {
namespace core {

/// `car`: the bicycle constraint ties the yaw rate to the steering angle, yaw_rate = v tan(phi) / (L
/// cos(alpha)) (eq 1), up to a slip deviation that relaxes to zero. `skid`: a skid-steer robot (e.g. a
/// Jackal) that turns on the spot; its yaw rate is a random walk and phi is kept in the state but decoupled
/// (a random walk itself).
enum class VehicleProfile { kCar, kSkid };

/// "car" / "skid"; returns false (and leaves `profile` alone) for any other name.
bool vehicleProfileFromString(const std::string& name, VehicleProfile& profile);
const char* toString(VehicleProfile profile);

struct MotionParams {
  VehicleProfile profile = VehicleProfile::kCar;
  double wheelbase_m = 2.7;  ///< [m] L, distance between the axles (car profile)

  // Translation. The map velocity is the body velocity (forward u, lateral, vertical) rotated by the
  // attitude.
  double accel_psd_m2_s3 = 1.0;            ///< [m^2/s^3] white forward acceleration du/dt
  double side_slip_psd_m2_s3 = 0.01;       ///< [m^2/s^3] white body-lateral and body-vertical acceleration
  double side_slip_time_constant_s = 0.5;  ///< [s] body-lateral/vertical velocity relaxes to 0 with this time

  // Heading.
  double yaw_accel_psd_rad2_s3 = 0.1;  ///< [rad^2/s^3] skid: white yaw acceleration (yaw rate random walk)
  /// [rad^2/s^3] car: drives the yaw-rate deviation from the bicycle rate; with the time constant below its
  /// stationary stddev is sqrt(psd tau / 2) = 0.16 rad/s (steering latency, gain and understeer errors of a
  /// real car in urban turns, docs/MODEL.md "Default noise").
  double yaw_slip_psd_rad2_s3 = 0.05;
  double yaw_slip_time_constant_s = 1.0;  ///< [s] car: the deviation relaxes to 0 with this time constant
  double steering_rate_psd_rad2_s = 0.1;  ///< [rad^2/s] white steering rate dphi/dt (phi is a random walk)

  // Vertical (Filter3D only): dalpha/dt = alpha_rate = c0 v + deviation (eq 4), dc0/dt = c1 v, dc1/dt = noise
  // (eq 3).
  double pitch_accel_psd_rad2_s3 = 1e-4;  ///< [rad^2/s^3] drives the pitch-rate deviation from c0 v
  double pitch_time_constant_s = 0.5;  ///< [s] the pitch-rate deviation relaxes to 0 with this time constant
  double c1_psd_1_m4_s = 1e-10;        ///< [1/(m^4 s)] white dc1/dt (eq 3)

  // Discretization and canonical ranges.
  double max_step_s = 0.05;          ///< [s] longer predictions are integrated in sub-steps of at most this
  int max_substeps = 2000;           ///< cap on the sub-steps of one prediction (very long dt: longer steps)
  double max_climb_angle_rad = 0.6;  ///< [rad] |alpha| is clamped to this by normalize()
  double max_steering_angle_rad = 1.2;  ///< [rad] |phi| is clamped to this by normalize() (tan(phi) finite)

  /// Empty when every value is usable, else a message naming the first bad field.
  std::string validate() const;
};

}  // namespace core
}  // namespace dkff_localization
