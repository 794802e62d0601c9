#include "dkff_localization/core/linear_measurement.h"

namespace dkff_localization {
namespace core {

LinearMeasurement::LinearMeasurement(const Matrix& H, const Vector& b, const std::vector<int>& angle_rows)
    : H_(H), b_(b.size() == H.rows() ? b : Vector::Zero(H.rows())), angle_rows_() {
  for (int row : angle_rows) {
    if (row >= 0 && row < H_.rows()) angle_rows_.push_back(row);
  }
}

LinearMeasurement LinearMeasurement::selection(int state_size, const std::vector<int>& state_indices,
                                               const std::vector<int>& angle_rows) {
  Matrix H = Matrix::Zero(static_cast<Eigen::Index>(state_indices.size()), state_size);
  for (std::size_t i = 0; i < state_indices.size(); ++i) {
    if (state_indices[i] >= 0 && state_indices[i] < state_size) H(i, state_indices[i]) = 1.0;
  }
  return LinearMeasurement(H, Vector(), angle_rows);
}

bool LinearMeasurement::evaluate(const Vector& x, const StateIndex& /*idx*/, Vector& h, Matrix& H) const {
  if (x.size() != H_.cols()) return false;
  h.noalias() = H_ * x;
  h += b_;
  H = H_;
  return true;
}

void LinearMeasurement::residualInto(const ConstVectorRef& z, const Vector& h, Vector& r) const {
  r = z - h;
  for (int row : angle_rows_) {
    if (row < r.size()) r(row) = wrapAngle(r(row));
  }
}

}  // namespace core
}  // namespace dkff_localization
