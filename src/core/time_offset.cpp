#include "dkff_localization/core/time_offset.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dkff_localization {
namespace core {

namespace {

constexpr double kRateStepS = 1e-3;  ///< [s] finite-difference step of stateRate (short: f barely changes)

bool finitePositive(double v) { return std::isfinite(v) && v > 0.0; }

}  // namespace

std::string TimeOffsetConfig::validate() const {
  if (!std::isfinite(prior_s)) return "prior_s must be finite";
  if (!finitePositive(prior_stddev_s)) return "prior_stddev_s must be > 0";
  if (!finitePositive(bound_s)) return "bound_s must be > 0";
  if (!std::isfinite(process_noise_s2_per_s) || process_noise_s2_per_s < 0.0) {
    return "process_noise_s2_per_s must be >= 0";
  }
  return "";
}

TimeOffsetMotionModel::TimeOffsetMotionModel(std::shared_ptr<const MotionModel> base,
                                             std::vector<TimeOffsetConfig> offsets)
    : base_(std::move(base)), offsets_(std::move(offsets)) {
  if (!base_) throw std::invalid_argument("TimeOffsetMotionModel needs a base motion model");
  for (std::size_t j = 0; j < offsets_.size(); ++j) {
    const std::string error = offsets_[j].validate();
    if (!error.empty()) throw std::invalid_argument("time offset " + std::to_string(j) + ": " + error);
  }
  index_ = base_->index();
  index_.size = base_->size() + numOffsets();
}

void TimeOffsetMotionModel::predict(Vector& x, double dt_s, Matrix& F, Matrix& Q) const {
  const int n = baseSize();
  const int k = numOffsets();
  Vector xb = x.head(n);
  Matrix Fb, Qb;
  base_->predict(xb, dt_s, Fb, Qb);
  x.head(n) = xb;
  F.setIdentity(n + k, n + k);
  Q.setZero(n + k, n + k);
  F.topLeftCorner(n, n) = Fb;
  Q.topLeftCorner(n, n) = Qb;
  const double dt = (std::isfinite(dt_s) && dt_s > 0.0) ? dt_s : 0.0;
  for (int j = 0; j < k; ++j) Q(n + j, n + j) = offsets_[j].process_noise_s2_per_s * dt;
}

Vector TimeOffsetMotionModel::difference(const Vector& a, const Vector& b) const {
  const int n = baseSize();
  Vector d = a - b;
  d.head(n) = base_->difference(a.head(n), b.head(n));
  return d;
}

void TimeOffsetMotionModel::normalize(Vector& x) const {
  const int n = baseSize();
  Vector xb = x.head(n);
  base_->normalize(xb);
  x.head(n) = xb;
  for (int j = 0; j < numOffsets(); ++j) {
    const TimeOffsetConfig& c = offsets_[j];
    double& d = x(n + j);
    d = std::isfinite(d) ? std::clamp(d, c.prior_s - c.bound_s, c.prior_s + c.bound_s) : c.prior_s;
  }
}

void TimeOffsetMotionModel::augment(const Vector& x, const Matrix& P, Vector& x_aug, Matrix& P_aug) const {
  const int n = baseSize();
  if (x.size() != n || P.rows() != n || P.cols() != n) {
    x_aug = x;
    P_aug = P;
    return;
  }
  const int k = numOffsets();
  x_aug.resize(n + k);
  x_aug.head(n) = x;
  P_aug.setZero(n + k, n + k);
  P_aug.topLeftCorner(n, n) = P;
  for (int j = 0; j < k; ++j) {
    x_aug(n + j) = offsets_[j].prior_s;
    P_aug(n + j, n + j) = offsets_[j].prior_stddev_s * offsets_[j].prior_stddev_s;
  }
}

Vector stateRate(const MotionModel& model, const Vector& x) {
  Vector moved = x;
  Matrix F, Q;
  model.predict(moved, kRateStepS, F, Q);
  return model.difference(moved, x) / kRateStepS;
}

TimeShiftedModel::TimeShiftedModel(MeasurementModelPtr inner,
                                   std::shared_ptr<const TimeOffsetMotionModel> model, int offset_index)
    : inner_(std::move(inner)), model_(std::move(model)), offset_index_(offset_index) {
  if (!inner_ || !model_) throw std::invalid_argument("TimeShiftedModel needs a model and a motion model");
  if (offset_index_ >= model_->index().size) throw std::invalid_argument("TimeShiftedModel: offset index");
}

bool TimeShiftedModel::evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const {
  const int n = model_->baseSize();
  if (x.size() != idx.size || idx.size != model_->index().size) return false;
  const Vector xb = x.head(n);
  Matrix Hb;
  if (!inner_->evaluate(xb, model_->base().index(), h, Hb)) return false;
  H.setZero(Hb.rows(), idx.size);
  H.leftCols(n) = Hb;
  if (offset_index_ < 0) return true;
  // First order in time: the measurement describes x(t + d), h(x(t + d)) ~= h(x) + H f(x) d.
  const Vector g = Hb * stateRate(model_->base(), xb);
  const double d_s = x(offset_index_);
  if (!g.allFinite() || !std::isfinite(d_s)) return false;
  h += g * d_s;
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
