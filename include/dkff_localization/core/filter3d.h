// Filter3D (paper eq 1-5): the 13-state vehicle motion model on a piecewise planar road with vertical
// clothoids. State (types.h, StateIndex::filter3d()): x y z vx vy vz yaw yaw_rate alpha alpha_rate phi c0 c1.
#pragma once

#include "dkff_localization/core/motion_model.h"
#include "dkff_localization/core/motion_params.h"

namespace dkff_localization {
namespace core {

class Filter3D : public MotionModel {
 public:
  /// Throws std::invalid_argument when params.validate() reports a bad value.
  explicit Filter3D(const MotionParams& params = MotionParams());

  const StateIndex& index() const override { return index_; }
  std::string name() const override { return "filter3d"; }
  /// Sub-stepped discrete map of the continuous model (docs/MODEL.md), F = its exact Jacobian, Q from the
  /// spectral densities of params(). dt_s <= 0 or non-finite: x unchanged, F = I, Q = 0.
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
