// Filter2D (paper eq 6-8): the 7-state flat-road vehicle motion model (bicycle model, eq 1).
// State (types.h, StateIndex::filter2d()): x y vx vy yaw yaw_rate phi. It is exactly Filter3D with
// z = vz = alpha = alpha_rate = c0 = c1 = 0 held fixed.
#pragma once

#include "dkff_localization/core/motion_model.h"
#include "dkff_localization/core/motion_params.h"

namespace dkff_localization {
namespace core {

class Filter2D : public MotionModel {
 public:
  /// Throws std::invalid_argument when params.validate() reports a bad value (vertical fields are unused).
  explicit Filter2D(const MotionParams& params = MotionParams());

  const StateIndex& index() const override { return index_; }
  std::string name() const override { return "filter2d"; }
  /// As Filter3D::predict on the flat-road subspace. dt_s <= 0 or non-finite: x unchanged, F = I, Q = 0.
  void predict(Vector& x, double dt_s, Matrix& F, Matrix& Q) const override;
  Vector difference(const Vector& a, const Vector& b) const override;
  void normalize(Vector& x) const override;

  const MotionParams& params() const { return params_; }

 private:
  MotionParams params_;
  StateIndex index_;
};

}  // namespace core
}  // namespace dkff_localization
