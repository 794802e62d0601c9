// Interface of the motion models (Filter3D, Filter2D): discrete prediction of state and covariance.
#pragma once

#include <string>

#include "dkff_localization/core/types.h"

namespace dkff_localization {
namespace core {

class MotionModel {
 public:
  virtual ~MotionModel() = default;

  virtual const StateIndex& index() const = 0;
  int size() const { return index().size; }
  virtual std::string name() const = 0;

  /// Propagates the state over dt_s [s] (dt_s >= 0): x <- f(x, dt), with F = df/dx at the old x and Q the
  /// discrete process noise covariance of the interval (from the continuous spectral densities).
  virtual void predict(Vector& x, double dt_s, Matrix& F, Matrix& Q) const = 0;

  /// a - b with the angle components wrapped (used for state innovations and consistency tests).
  virtual Vector difference(const Vector& a, const Vector& b) const = 0;

  /// Brings the state to its canonical range (angles wrapped).
  virtual void normalize(Vector& x) const = 0;
};

}  // namespace core
}  // namespace dkff_localization
