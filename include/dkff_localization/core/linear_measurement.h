// z = H x + b + noise: a generic linear measurement model (any state layout). Used by the tests of the fusion
// (the linear Gaussian case where the DKFF must equal the centralized Kalman filter) and usable by users,
// e.g. a direct observation of a subset of states.
#pragma once

#include <vector>

#include "dkff_localization/core/measurement_model.h"

namespace dkff_localization {
namespace core {

class LinearMeasurement : public MeasurementModel {
 public:
  /// H: dimension x state size; b: offset (empty = zero). angle_rows: rows of z that are angles, whose
  /// residual is wrapped to (-pi, pi].
  explicit LinearMeasurement(const Matrix& H, const Vector& b = Vector(),
                             const std::vector<int>& angle_rows = std::vector<int>());

  /// z = x(state_indices) (a selection of states, e.g. {idx.x, idx.y}).
  static LinearMeasurement selection(int state_size, const std::vector<int>& state_indices,
                                     const std::vector<int>& angle_rows = std::vector<int>());

  int dimension() const override { return static_cast<int>(H_.rows()); }
  const char* name() const override { return "linear"; }
  /// False when x has the wrong size.
  bool evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const override;
  void residualInto(const ConstVectorRef& z, const Vector& h, Vector& r) const override;

  const Matrix& H() const { return H_; }

 private:
  Matrix H_;
  Vector b_;
  std::vector<int> angle_rows_;
};

}  // namespace core
}  // namespace dkff_localization
