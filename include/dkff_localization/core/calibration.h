// Online sensor calibration states of the DKFF: an odometry input's speed scale error, an IMU input's
// yaw-rate (gyro) bias and a GPS input's slowly varying position error. Like the time offsets (time_offset.h) they are states of the augmented master
// (AugmentedMotionModel: bounded random walks appended after the vehicle states), so every local filter and
// the master run the unchanged eq 19-21 on them and the DKFF stays the centralized filter of the augmented
// system. A measurement of a calibrated input is wrapped by CalibratedModel:
//   scale: z_k = (1 + s) h_k(x)   (s = scale factor - 1; an odometry input's velocity rows)
//   bias:  z_k = h_k(x) + b       (an IMU's yaw-rate row; a GPS input's east, north, up rows, one state each)
// A state is a random walk (drifting calibration) or a first-order Gauss-Markov process (a GPS error that
// decorrelates over a minute: multipath, atmosphere, satellite geometry).
// Without them, a 0.5 % odometry scale error or a 0.003 rad/s gyro bias makes the estimate overconfident:
// dead reckoning is trusted as if unbiased, so the covariance shrinks below the error it accumulates.
#pragma once

#include <cstdint>
#include <limits>
#include <string>

#include "dkff_localization/core/measurement_model.h"

namespace dkff_localization {
namespace core {

enum class CalibrationKind {
  kSpeedScale,  ///< dimensionless s: a velocity reads (1 + s) times the true one
  kBias         ///< b in the measurement's unit: the measurement reads the true value + b
};

const char* toString(CalibrationKind kind);

/// One calibration state, clamped to prior +- bound: a random walk (time_constant_s infinite) or a
/// Gauss-Markov process that relaxes to its prior with time_constant_s and stationary stddev prior_stddev.
struct CalibrationConfig {
  CalibrationKind kind = CalibrationKind::kSpeedScale;
  double prior = 0.0;          ///< initial value (e.g. the last run's estimate): s [-] or b [rad/s]
  double prior_stddev = 0.02;  ///< its standard deviation
  double bound = 0.2;          ///< |value - prior| is clamped to this (> 0)
  double process_noise = 0.0;  ///< random-walk spectral density [value^2 / s] (slow drift; 0 = constant)
  double time_constant_s = std::numeric_limits<double>::infinity();  ///< [s] Gauss-Markov correlation time

  /// Empty when usable, else a message naming the first bad field.
  std::string validate() const;
};

/// A measurement model of the augmented state whose rows `rows` (bit k = row k) are calibrated by the state
/// at `state_index`. inner evaluates on the same (augmented) state: a TimeShiftedModel, or any model
/// padded to it.
class CalibratedModel : public MeasurementModel {
 public:
  /// Throws std::invalid_argument for a null inner model, a negative state index or no rows.
  CalibratedModel(MeasurementModelPtr inner, CalibrationKind kind, int state_index, std::uint32_t rows);

  int dimension() const override { return inner_->dimension(); }
  const char* name() const override { return inner_->name(); }
  bool evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const override;
  /// The inner model's evaluateAtPrior, calibrated; a model-error covariance is scaled like h.
  bool evaluateAtPrior(const Vector& x, const Eigen::Ref<const Matrix>& M, const StateIndex& idx, Vector& h,
                       Matrix& H, Matrix& R_model) const override;
  void residualInto(const ConstVectorRef& z, const Vector& h, Vector& r) const override {
    inner_->residualInto(z, h, r);
  }
  std::uint32_t residualRowFlips(const ConstVectorRef& z, const Vector& h) const override {
    return inner_->residualRowFlips(z, h);
  }

  const MeasurementModel& inner() const { return *inner_; }
  CalibrationKind kind() const { return kind_; }
  int stateIndex() const { return state_index_; }

 private:
  /// h, H (and R_model when not null) of the inner model at x -> calibrated.
  bool calibrate(const Vector& x, Vector& h, Matrix& H, Matrix* R_model) const;

  MeasurementModelPtr inner_;
  CalibrationKind kind_;
  int state_index_;
  std::uint32_t rows_;
};

/// Wraps every candidate of m: rows `rows` calibrated by the state at state_index.
void wrapForCalibration(Measurement& m, CalibrationKind kind, int state_index, std::uint32_t rows);

}  // namespace core
}  // namespace dkff_localization
