// LocalizerCore's augmented state: the inputs' online time offsets (core/time_offset.h, docs/MODEL.md) and
// calibrations (core/calibration.h): odometry speed scale errors and IMU yaw-rate biases, appended after the
// vehicle states in input order.
#include <algorithm>
#include <cmath>
#include <string>

#include "dkff_localization/ros/localizer_core.h"

namespace dkff_localization {

int numCalibrationStates(const InputParams& in) {
  if (in.type == InputType::kOdometry && in.estimate_scale) return 1;
  if (in.type == InputType::kImu && in.estimate_gyro_bias) return 1;
  if (in.type == InputType::kGps && in.estimate_bias) return in.use_altitude ? 3 : 2;
  return 0;
}

std::shared_ptr<const core::AugmentedMotionModel> LocalizerCore::makeAugmentedModel(const LocalizerParams& p) {
  std::vector<core::TimeOffsetConfig> offsets;
  std::vector<core::CalibrationConfig> calibrations;
  for (const auto& in : p.inputs) {
    if (in.estimate_time_offset) offsets.push_back(in.time_offset_estimation);
    const int k = numCalibrationStates(in);
    for (int j = 0; j < k; ++j) {
      if (in.type == InputType::kOdometry) calibrations.push_back(in.scale_estimation);
      if (in.type == InputType::kImu) calibrations.push_back(in.gyro_bias_estimation);
      if (in.type == InputType::kGps) calibrations.push_back(in.position_bias_estimation);
    }
  }
  if (offsets.empty() && calibrations.empty()) return nullptr;
  return std::make_shared<core::AugmentedMotionModel>(makeVehicleModel(p), offsets, calibrations);
}

void LocalizerCore::wrapForAugmentedState(const InputSlot& slot, core::Measurement& m) const {
  if (!time_offsets_) return;
  // An imu input's orientation (imu_orientation_input.cpp) is a measurement of its own: no bias on it.
  const bool imu_rates = !m.candidates.empty() && std::string(m.candidates.front()->name()) == "imu";
  core::wrapForTimeOffsets(m, time_offsets_, slot.offset_state);
  if (slot.calibration_state < 0) return;
  const InputParams& p = slot.params;
  // The rows the calibration applies to, in the converters' z layouts: OdometryTwist (speed, yaw rate,
  // lateral speed; the scale applies to both velocities), Imu (yaw rate, pitch rate, accel), GpsPosition
  // (east, north[, up]: one bias state each).
  if (p.type == InputType::kGps) {
    for (int j = 0; j < slot.num_calibration_states && j < m.z.size(); ++j) {
      core::wrapForCalibration(m, core::CalibrationKind::kBias, slot.calibration_state + j, 1u << j);
    }
    return;
  }
  std::uint32_t rows = 0;
  core::CalibrationKind kind = core::CalibrationKind::kSpeedScale;
  if (p.type == InputType::kOdometry && p.estimate_scale) {
    if (p.use_speed) rows |= 1u;
    if (p.use_lateral_velocity) rows |= 1u << ((p.use_speed ? 1 : 0) + (p.use_yaw_rate ? 1 : 0));
  } else if (p.type == InputType::kImu && p.estimate_gyro_bias && p.use_yaw_rate && imu_rates) {
    kind = core::CalibrationKind::kBias;
    rows = 1u;
  }
  if (rows != 0 && static_cast<int>(rows >> m.z.size()) == 0) {
    core::wrapForCalibration(m, kind, slot.calibration_state, rows);
  }
}

void LocalizerCore::timeOffset(std::size_t input, double& offset_s, double& stddev_s) const {
  const InputSlot& slot = inputs_.at(input);
  offset_s = slot.params.time_offset_s;
  stddev_s = 0.0;
  if (slot.offset_state < 0) return;
  if (!initialized()) {
    stddev_s = slot.params.time_offset_estimation.prior_stddev_s;
    offset_s += slot.params.time_offset_estimation.prior_s;
    return;
  }
  const int k = slot.offset_state;
  offset_s += dkff_->state()(k);
  stddev_s = std::sqrt(std::max(dkff_->covariance()(k, k), 0.0));
}

bool LocalizerCore::calibration(std::size_t input, double& value, double& stddev) const {
  const InputSlot& slot = inputs_.at(input);
  if (slot.calibration_state < 0 || slot.params.type == InputType::kGps) return false;
  const core::CalibrationConfig& c =
      slot.params.estimate_scale ? slot.params.scale_estimation : slot.params.gyro_bias_estimation;
  value = c.prior;
  stddev = c.prior_stddev;
  if (initialized()) {
    const int k = slot.calibration_state;
    value = dkff_->state()(k);
    stddev = std::sqrt(std::max(dkff_->covariance()(k, k), 0.0));
  }
  if (slot.params.estimate_scale) value += 1.0;  // the factor: measured / true speed
  return true;
}

bool LocalizerCore::positionBias(std::size_t input, core::Vector3& bias_m, core::Vector3& stddev_m) const {
  const InputSlot& slot = inputs_.at(input);
  if (slot.calibration_state < 0 || slot.params.type != InputType::kGps) return false;
  bias_m.setZero();
  stddev_m.setZero();
  for (int j = 0; j < slot.num_calibration_states && j < 3; ++j) {
    bias_m(j) = slot.params.position_bias_estimation.prior;
    stddev_m(j) = slot.params.position_bias_estimation.prior_stddev;
    if (!initialized()) continue;
    const int k = slot.calibration_state + j;
    bias_m(j) = dkff_->state()(k);
    stddev_m(j) = std::sqrt(std::max(dkff_->covariance()(k, k), 0.0));
  }
  return true;
}

}  // namespace dkff_localization
