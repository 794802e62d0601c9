#include "dkff_localization/core/calibration.h"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace dkff_localization {
namespace core {

const char* toString(CalibrationKind kind) {
  return kind == CalibrationKind::kSpeedScale ? "speed_scale" : "bias";
}

std::string CalibrationConfig::validate() const {
  if (!std::isfinite(prior)) return "prior must be finite";
  if (kind == CalibrationKind::kSpeedScale && !(prior > -0.5 && prior < 0.5)) {
    return "a speed scale error must be in (-0.5, 0.5)";
  }
  if (!(std::isfinite(prior_stddev) && prior_stddev > 0.0)) return "prior_stddev must be > 0";
  if (!(std::isfinite(bound) && bound > 0.0)) return "bound must be > 0";
  if (kind == CalibrationKind::kSpeedScale && !(bound < 0.5)) return "a speed scale bound must be < 0.5";
  if (!(std::isfinite(process_noise) && process_noise >= 0.0)) return "process_noise must be >= 0";
  if (!(time_constant_s > 0.0)) return "time_constant_s must be > 0 (infinite: a random walk)";
  return "";
}

CalibratedModel::CalibratedModel(MeasurementModelPtr inner, CalibrationKind kind, int state_index,
                                 std::uint32_t rows)
    : inner_(std::move(inner)), kind_(kind), state_index_(state_index), rows_(rows) {
  if (!inner_) throw std::invalid_argument("CalibratedModel needs a model");
  if (state_index_ < 0) throw std::invalid_argument("CalibratedModel: negative state index");
  if (rows_ == 0) throw std::invalid_argument("CalibratedModel: no calibrated rows");
}

bool CalibratedModel::evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const {
  if (!inner_->evaluate(x, idx, h, H)) return false;
  return calibrate(x, h, H, nullptr);
}

bool CalibratedModel::evaluateAtPrior(const Vector& x, const Eigen::Ref<const Matrix>& M, const StateIndex& idx,
                                      Vector& h, Matrix& H, Matrix& R_model) const {
  if (!inner_->evaluateAtPrior(x, M, idx, h, H, R_model)) return false;
  return calibrate(x, h, H, R_model.size() != 0 ? &R_model : nullptr);
}

bool CalibratedModel::calibrate(const Vector& x, Vector& h, Matrix& H, Matrix* R_model) const {
  if (state_index_ >= x.size() || H.cols() != x.size() || H.rows() != h.size()) return false;
  const double c = x(state_index_);
  if (!std::isfinite(c)) return false;
  for (int k = 0; k < h.size() && k < 32; ++k) {
    if (!((rows_ >> k) & 1u)) continue;
    if (kind_ == CalibrationKind::kSpeedScale) {
      // z = (1 + s) h(x): dz/dx = (1 + s) H, dz/ds = h(x).
      const double h_k = h(k);
      h(k) *= 1.0 + c;
      H.row(k) *= 1.0 + c;
      H(k, state_index_) += h_k;
      if (R_model != nullptr) {
        R_model->row(k) *= 1.0 + c;
        R_model->col(k) *= 1.0 + c;
      }
    } else {
      // z = h(x) + b: dz/db = 1.
      h(k) += c;
      H(k, state_index_) += 1.0;
    }
  }
  return true;
}

void wrapForCalibration(Measurement& m, CalibrationKind kind, int state_index, std::uint32_t rows) {
  for (auto& c : m.candidates) {
    if (c) c = std::make_shared<CalibratedModel>(c, kind, state_index, rows);
  }
}

}  // namespace core
}  // namespace dkff_localization
