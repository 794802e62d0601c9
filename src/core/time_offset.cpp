#include "dkff_localization/core/time_offset.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace dkff_localization {
namespace core {

namespace {

constexpr double kRateStepS = 1e-3;  ///< [s] finite-difference step of stateRate (short: f barely changes)

bool finitePositive(double v) { return std::isfinite(v) && v > 0.0; }

/// g^T S^-1 g with S = G M G^T, the covariance of g = H f(x) under the prior (first order in x). +inf when M
/// leaves g without uncertainty, 0 for a zero g.
double rateSignificance(const Vector& g, const Matrix& G, const Eigen::Ref<const Matrix>& M) {
  if (g.isZero(0.0)) return 0.0;
  Matrix S = G * M * G.transpose();
  const double scale = S.trace() / static_cast<double>(S.rows());
  if (!(scale > 0.0) || !std::isfinite(scale)) return std::numeric_limits<double>::infinity();
  S.diagonal().array() += 1e-12 * scale;  // S may be singular (g in a subspace): keep the factor defined
  const Eigen::LLT<Matrix> llt(S);
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  return g.dot(llt.solve(g));
}

}  // namespace

std::string TimeOffsetConfig::validate() const {
  if (!std::isfinite(prior_s)) return "prior_s must be finite";
  if (!finitePositive(prior_stddev_s)) return "prior_stddev_s must be > 0";
  if (!finitePositive(bound_s)) return "bound_s must be > 0";
  if (!std::isfinite(process_noise_s2_per_s) || process_noise_s2_per_s < 0.0) {
    return "process_noise_s2_per_s must be >= 0";
  }
  if (!(observability_probability >= 0.0 && observability_probability < 1.0)) {
    return "observability_probability must be in [0, 1)";
  }
  return "";
}

AugmentedMotionModel::AugmentedMotionModel(std::shared_ptr<const MotionModel> base,
                                           std::vector<TimeOffsetConfig> offsets,
                                           std::vector<CalibrationConfig> calibrations)
    : base_(std::move(base)), offsets_(std::move(offsets)), calibrations_(std::move(calibrations)) {
  if (!base_) throw std::invalid_argument("AugmentedMotionModel needs a base motion model");
  for (std::size_t j = 0; j < offsets_.size(); ++j) {
    const std::string error = offsets_[j].validate();
    if (!error.empty()) throw std::invalid_argument("time offset " + std::to_string(j) + ": " + error);
  }
  for (std::size_t j = 0; j < calibrations_.size(); ++j) {
    const std::string error = calibrations_[j].validate();
    if (!error.empty()) throw std::invalid_argument("calibration " + std::to_string(j) + ": " + error);
  }
  for (const TimeOffsetConfig& c : offsets_) observability_.emplace_back(c.observability_probability);
  index_ = base_->index();
  index_.size = base_->size() + numOffsets() + numCalibrations();
}

double AugmentedMotionModel::observabilityThreshold(int j, int dof) const {
  const ChiSquareGate& gate = observability_.at(j);
  return gate.enabled() ? gate.threshold(dof) : 0.0;
}

void AugmentedMotionModel::predict(Vector& x, double dt_s, Matrix& F, Matrix& Q) const {
  const int n = baseSize();
  const int k = numOffsets();
  const int total = index_.size;
  Vector xb = x.head(n);
  Matrix Fb, Qb;
  base_->predict(xb, dt_s, Fb, Qb);
  x.head(n) = xb;
  F.setIdentity(total, total);
  Q.setZero(total, total);
  F.topLeftCorner(n, n) = Fb;
  Q.topLeftCorner(n, n) = Qb;
  const double dt = (std::isfinite(dt_s) && dt_s > 0.0) ? dt_s : 0.0;
  for (int j = 0; j < k; ++j) Q(n + j, n + j) = offsets_[j].process_noise_s2_per_s * dt;
  for (int j = 0; j < numCalibrations(); ++j) {
    const CalibrationConfig& c = calibrations_[j];
    const int i = calibrationIndex(j);
    Q(i, i) = c.process_noise * dt;
    if (std::isfinite(c.time_constant_s)) {
      // First-order Gauss-Markov towards the prior: exact discretization, stationary variance prior_stddev^2.
      const double lambda = std::exp(-dt / c.time_constant_s);
      x(i) = c.prior + lambda * (x(i) - c.prior);
      F(i, i) = lambda;
      Q(i, i) += c.prior_stddev * c.prior_stddev * (1.0 - lambda * lambda);
    }
  }
}

Vector AugmentedMotionModel::difference(const Vector& a, const Vector& b) const {
  const int n = baseSize();
  Vector d = a - b;
  d.head(n) = base_->difference(a.head(n), b.head(n));
  return d;
}

void AugmentedMotionModel::normalize(Vector& x) const {
  const int n = baseSize();
  Vector xb = x.head(n);
  base_->normalize(xb);
  x.head(n) = xb;
  for (int j = 0; j < numOffsets(); ++j) {
    const TimeOffsetConfig& c = offsets_[j];
    double& d = x(n + j);
    d = std::isfinite(d) ? std::clamp(d, c.prior_s - c.bound_s, c.prior_s + c.bound_s) : c.prior_s;
  }
  for (int j = 0; j < numCalibrations(); ++j) {
    const CalibrationConfig& c = calibrations_[j];
    double& v = x(calibrationIndex(j));
    v = std::isfinite(v) ? std::clamp(v, c.prior - c.bound, c.prior + c.bound) : c.prior;
  }
}

void AugmentedMotionModel::augment(const Vector& x, const Matrix& P, Vector& x_aug, Matrix& P_aug) const {
  const int n = baseSize();
  if (x.size() != n || P.rows() != n || P.cols() != n) {
    x_aug = x;
    P_aug = P;
    return;
  }
  const int k = numOffsets();
  x_aug.resize(index_.size);
  x_aug.head(n) = x;
  P_aug.setZero(index_.size, index_.size);
  P_aug.topLeftCorner(n, n) = P;
  for (int j = 0; j < k; ++j) {
    x_aug(n + j) = offsets_[j].prior_s;
    P_aug(n + j, n + j) = offsets_[j].prior_stddev_s * offsets_[j].prior_stddev_s;
  }
  for (int j = 0; j < numCalibrations(); ++j) {
    x_aug(calibrationIndex(j)) = calibrations_[j].prior;
    P_aug(calibrationIndex(j), calibrationIndex(j)) = calibrations_[j].prior_stddev * calibrations_[j].prior_stddev;
  }
}

Vector stateRate(const MotionModel& model, const Vector& x, Matrix* rate_jacobian) {
  Vector moved = x;
  Matrix F, Q;
  model.predict(moved, kRateStepS, F, Q);
  if (rate_jacobian != nullptr) {
    F.diagonal().array() -= 1.0;
    *rate_jacobian = F / kRateStepS;
  }
  return model.difference(moved, x) / kRateStepS;
}

TimeShiftedModel::TimeShiftedModel(MeasurementModelPtr inner,
                                   std::shared_ptr<const TimeOffsetMotionModel> model, int offset_index)
    : inner_(std::move(inner)), model_(std::move(model)), offset_index_(offset_index) {
  if (!inner_ || !model_) throw std::invalid_argument("TimeShiftedModel needs a model and a motion model");
  if (offset_index_ >= model_->index().size) throw std::invalid_argument("TimeShiftedModel: offset index");
}

bool TimeShiftedModel::evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const {
  return evaluateShifted(x, nullptr, idx, h, H, nullptr);
}

bool TimeShiftedModel::evaluateAtPrior(const Vector& x, const Eigen::Ref<const Matrix>& M,
                                       const StateIndex& idx, Vector& h, Matrix& H, Matrix& R_model) const {
  R_model.resize(0, 0);
  if (M.rows() != idx.size || M.cols() != idx.size) return false;
  return evaluateShifted(x, &M, idx, h, H, &R_model);
}

bool TimeShiftedModel::evaluateShifted(const Vector& x, const Eigen::Ref<const Matrix>* M,
                                       const StateIndex& idx, Vector& h, Matrix& H, Matrix* R_model) const {
  const int n = model_->baseSize();
  if (x.size() != idx.size || idx.size != model_->index().size) return false;
  const Vector xb = x.head(n);
  Matrix Hb;
  if (!inner_->evaluate(xb, model_->base().index(), h, Hb)) return false;
  H.setZero(Hb.rows(), idx.size);
  H.leftCols(n) = Hb;
  if (offset_index_ < 0) return true;
  // First order in time: the measurement describes x(t + d), h(x(t + d)) ~= h(x) + H f(x) d.
  Matrix J_f;
  const Vector g = Hb * stateRate(model_->base(), xb, M != nullptr ? &J_f : nullptr);
  const double d_s = x(offset_index_);
  if (!g.allFinite() || !std::isfinite(d_s)) return false;
  h += g * d_s;
  if (M != nullptr) {
    // A g within its own uncertainty is the estimate's rate noise, not motion: the measurement then leaves d
    // alone (zero column), h keeps the shift g d by the current d (its best prediction), and the variance of
    // d enters as model error (a consider update), so that the vehicle states are not updated as if d were
    // known.
    const int j = offset_index_ - n;
    const double threshold = model_->observabilityThreshold(j, static_cast<int>(g.size()));
    if (threshold > 0.0 && !(rateSignificance(g, Hb * J_f, M->topLeftCorner(n, n)) > threshold)) {
      const double var_d = (*M)(offset_index_, offset_index_);
      if (R_model != nullptr && std::isfinite(var_d) && var_d > 0.0) *R_model = var_d * g * g.transpose();
      return true;
    }
  }
  H.col(offset_index_) = g;
  return true;
}

void wrapForTimeOffsets(Measurement& m, const std::shared_ptr<const TimeOffsetMotionModel>& model,
                        int offset_index) {
  for (auto& c : m.candidates) {
    if (c) c = std::make_shared<TimeShiftedModel>(c, model, offset_index);
  }
}

}  // namespace core
}  // namespace dkff_localization
