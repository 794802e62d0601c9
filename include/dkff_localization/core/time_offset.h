// Online estimation of per-input sensor time offsets (issue 8) as nuisance states of the DKFF.
//
// Design: the master state is augmented with one scalar offset d_j [s] per input that estimates its offset
// (TimeOffsetMotionModel: the vehicle model on the first n states, a bounded random walk on the rest). A
// measurement stamped t of such an input describes the vehicle at t + d_j; its model is linearized in time
// through the state's rate of change (TimeShiftedModel):
//   h(x(t + d)) ~= h(x(t)) + H f(x) d,   dh/d[x; d] = [H, H f(x)].
// Every local filter and the master then work on the augmented state with the unchanged DKFF equations
// (eq 19-21), so the DKFF stays exactly the centralized KF of the augmented system. The offsets are decoupled
// random walks that only the offset inputs' columns touch: for a system whose inputs have no online offset
// the model is not augmented at all, and where it is, the vehicle-state estimate of inputs without offset is
// the centralized KF's. Unlike a decoupled side estimator, the augmented covariance keeps the correlation
// between d and the position: on a straight constant-speed drive, where an along-track position error and a
// GPS offset cannot be told apart, the offset variance stays at its prior instead of collapsing.
// The offset column H f(x) is computed at the estimate, whose rates of change are never exactly those of the
// vehicle: where the column is not significant against the uncertainty that the prior gives it (a lane line
// seen from a car driving straight along it), it would only regress the residuals on the filter's own rate
// noise, so the measurement then leaves the offset alone and only counts its variance as model error
// (docs/MODEL.md, "Time offsets").
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "dkff_localization/core/calibration.h"
#include "dkff_localization/core/gating.h"
#include "dkff_localization/core/measurement_model.h"
#include "dkff_localization/core/motion_model.h"

namespace dkff_localization {
namespace core {

/// Parameters of one online offset estimate (measurement time = stamp + fixed offset + d).
struct TimeOffsetConfig {
  double prior_s = 0.0;                  ///< [s] initial d (e.g. the last run's estimate)
  double prior_stddev_s = 0.1;           ///< [s] initial standard deviation of d
  double bound_s = 0.5;                  ///< [s] |d - prior_s| is clamped to this
  double process_noise_s2_per_s = 1e-6;  ///< [s^2/s] random-walk spectral density of d (slow drift)
  /// A measurement informs d only where its rate of change g = H f(x) is significant at this chi-square
  /// probability against its uncertainty under the prior, g^T (G M G^T)^-1 g with G = dg/dx; 0: always.
  double observability_probability = 0.95;

  /// Empty when usable, else a message naming the first bad field.
  std::string validate() const;
};

/// The vehicle model augmented with nuisance states appended after the vehicle states: offsets.size()
/// time offsets, then calibrations.size() calibration states (calibration.h). Each is a bounded random walk.
class AugmentedMotionModel : public MotionModel {
 public:
  /// Throws std::invalid_argument for a null base or an invalid config.
  AugmentedMotionModel(std::shared_ptr<const MotionModel> base, std::vector<TimeOffsetConfig> offsets,
                       std::vector<CalibrationConfig> calibrations = {});

  const StateIndex& index() const override { return index_; }
  std::string name() const override { return base_->name() + "+augmented"; }
  /// The base prediction on the vehicle states; the nuisance states are random walks (F = 1, Q = q dt).
  void predict(Vector& x, double dt_s, Matrix& F, Matrix& Q) const override;
  Vector difference(const Vector& a, const Vector& b) const override;
  /// The base normalization; nuisance states clamped to prior +- bound (non-finite ones reset to the prior).
  void normalize(Vector& x) const override;

  const MotionModel& base() const { return *base_; }
  std::shared_ptr<const MotionModel> basePtr() const { return base_; }
  int baseSize() const { return base_->size(); }
  int numOffsets() const { return static_cast<int>(offsets_.size()); }
  /// State index of offset j.
  int offsetIndex(int j) const { return base_->size() + j; }
  const TimeOffsetConfig& offset(int j) const { return offsets_.at(j); }
  int numCalibrations() const { return static_cast<int>(calibrations_.size()); }
  /// State index of calibration j.
  int calibrationIndex(int j) const { return base_->size() + numOffsets() + j; }
  const CalibrationConfig& calibration(int j) const { return calibrations_.at(j); }
  /// The significance threshold of offset j's column for a dof-dimensional measurement (0: always used).
  double observabilityThreshold(int j, int dof) const;

  /// Extends a vehicle state and covariance (base size) with the nuisance states' priors (uncorrelated).
  /// Inputs already of the augmented size are returned unchanged.
  void augment(const Vector& x, const Matrix& P, Vector& x_aug, Matrix& P_aug) const;

 private:
  std::shared_ptr<const MotionModel> base_;
  std::vector<TimeOffsetConfig> offsets_;
  std::vector<CalibrationConfig> calibrations_;
  std::vector<ChiSquareGate> observability_;  ///< per offset: the quantiles of observability_probability
  StateIndex index_;  ///< the base layout with size = base size + offsets + calibrations
};

/// The former name, from when the offsets were the only nuisance states.
using TimeOffsetMotionModel = AugmentedMotionModel;

/// Rate of change f(x) = dx/dt of the vehicle state under the model (finite difference of predict over a
/// short step, angle components through difference()); with rate_jacobian, also df/dx = (F - I) / step.
Vector stateRate(const MotionModel& model, const Vector& x, Matrix* rate_jacobian = nullptr);

/// A measurement model of the augmented state. With offset_index >= 0 it is the time-shifted model above;
/// with offset_index < 0 it only pads the inner model's Jacobian with zero offset columns.
class TimeShiftedModel : public MeasurementModel {
 public:
  /// model: the augmented motion model (not null); inner: the vehicle-state measurement model (not null).
  TimeShiftedModel(MeasurementModelPtr inner, std::shared_ptr<const TimeOffsetMotionModel> model,
                   int offset_index);

  int dimension() const override { return inner_->dimension(); }
  const char* name() const override { return inner_->name(); }
  /// Without the prior's covariance the offset column is always used.
  bool evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const override;
  /// With it, the column only where g is significant (TimeOffsetConfig); elsewhere h keeps the shift g d
  /// and the offset's variance enters as model error, R_model = var(d) g g^T (a consider update: d is not
  /// updated).
  bool evaluateAtPrior(const Vector& x, const Eigen::Ref<const Matrix>& M, const StateIndex& idx, Vector& h,
                       Matrix& H, Matrix& R_model) const override;
  void residualInto(const ConstVectorRef& z, const Vector& h, Vector& r) const override {
    inner_->residualInto(z, h, r);
  }
  std::uint32_t residualRowFlips(const ConstVectorRef& z, const Vector& h) const override {
    return inner_->residualRowFlips(z, h);
  }

  const MeasurementModel& inner() const { return *inner_; }

 private:
  bool evaluateShifted(const Vector& x, const Eigen::Ref<const Matrix>* M, const StateIndex& idx, Vector& h,
                       Matrix& H, Matrix* R_model) const;

  MeasurementModelPtr inner_;
  std::shared_ptr<const TimeOffsetMotionModel> model_;
  int offset_index_;
};

/// Wraps every candidate of m for the augmented state (offset_index < 0: padding only).
void wrapForTimeOffsets(Measurement& m, const std::shared_ptr<const TimeOffsetMotionModel>& model,
                        int offset_index);

}  // namespace core
}  // namespace dkff_localization
