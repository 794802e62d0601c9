// LocalizerCore's augmented state: the inputs' online time offsets (core/time_offset.h, docs/MODEL.md) and
// calibrations (core/calibration.h; which ones a type has, and the rows they apply to, are its registry
// entry's traits: odometry speed scale, IMU yaw-rate bias, GPS position bias), appended after the vehicle
// states in input order.
#include <algorithm>
#include <cmath>
#include <string>

#include "dkff_localization/ros/input_registry.h"
#include "dkff_localization/ros/localizer_core.h"

namespace dkff_localization {

namespace {

std::vector<core::CalibrationConfig> calibrationsOf(const InputParams& in) {
  const auto& of = inputType(in.type).traits.calibrations;
  return of ? of(in) : std::vector<core::CalibrationConfig>{};
}

}  // namespace

int numCalibrationStates(const InputParams& in) { return static_cast<int>(calibrationsOf(in).size()); }

std::shared_ptr<const core::AugmentedMotionModel> LocalizerCore::makeAugmentedModel(const LocalizerParams& p) {
  std::vector<core::TimeOffsetConfig> offsets;
  std::vector<core::CalibrationConfig> calibrations;
  for (const auto& in : p.inputs) {
    if (in.estimate_time_offset) offsets.push_back(in.time_offset_estimation);
    const std::vector<core::CalibrationConfig> own = calibrationsOf(in);
    calibrations.insert(calibrations.end(), own.begin(), own.end());
  }
  if (offsets.empty() && calibrations.empty()) return nullptr;
  return std::make_shared<core::AugmentedMotionModel>(makeVehicleModel(p), offsets, calibrations);
}

void LocalizerCore::wrapForAugmentedState(const InputSlot& slot, core::Measurement& m) const {
  if (!time_offsets_) return;
  core::wrapForTimeOffsets(m, time_offsets_, slot.offset_state);
  if (slot.calibration_state < 0 || !slot.info->traits.wrap_calibration) return;
  slot.info->traits.wrap_calibration(slot.params, slot.calibration_state, slot.num_calibration_states, m);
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
  if (slot.calibration_state < 0 || slot.info->traits.position_bias) return false;
  const core::CalibrationConfig c = calibrationsOf(slot.params).front();
  value = c.prior;
  stddev = c.prior_stddev;
  if (initialized()) {
    const int k = slot.calibration_state;
    value = dkff_->state()(k);
    stddev = std::sqrt(std::max(dkff_->covariance()(k, k), 0.0));
  }
  if (c.kind == core::CalibrationKind::kSpeedScale) value += 1.0;  // the factor: measured / true speed
  return true;
}

bool LocalizerCore::positionBias(std::size_t input, core::Vector3& bias_m, core::Vector3& stddev_m) const {
  const InputSlot& slot = inputs_.at(input);
  if (slot.calibration_state < 0 || !slot.info->traits.position_bias) return false;
  const std::vector<core::CalibrationConfig> c = calibrationsOf(slot.params);
  bias_m.setZero();
  stddev_m.setZero();
  for (int j = 0; j < slot.num_calibration_states && j < 3; ++j) {
    bias_m(j) = c[j].prior;
    stddev_m(j) = c[j].prior_stddev;
    if (!initialized()) continue;
    const int k = slot.calibration_state + j;
    bias_m(j) = dkff_->state()(k);
    stddev_m(j) = std::sqrt(std::max(dkff_->covariance()(k, k), 0.0));
  }
  return true;
}

}  // namespace dkff_localization
