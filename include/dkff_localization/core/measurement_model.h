// Interface of the measurement models: one file per model under core/measurements/.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <vector>

#include "dkff_localization/core/types.h"

namespace dkff_localization {
namespace core {

/// A Jacobian H (d x n) by its non-zero columns: H(:, cols[j]) = values[j][0, d) for j < k, every other
/// column zero, cols strictly ascending. For the models whose H touches a few states only (a camera
/// measurement depends on the 5 pose states of 13), so that the local filters neither build nor scan the
/// dense H.
struct SparseJacobian {
  static constexpr int kMaxRows = 3;
  static constexpr int kMaxColumns = 8;
  int k = 0;
  int cols[kMaxColumns];
  double values[kMaxColumns][kMaxRows];

  /// The dense d x n form.
  void toDense(int d, int n, Matrix& H) const {
    H.setZero(d, n);
    for (int j = 0; j < k; ++j) {
      for (int a = 0; a < d; ++a) H(a, cols[j]) = values[j][a];
    }
  }
};

class MeasurementModel {
 public:
  virtual ~MeasurementModel() = default;

  /// Dimension of z.
  virtual int dimension() const = 0;
  virtual const char* name() const = 0;

  /// Predicted measurement h(x) and its Jacobian H = dh/dx (dimension() x idx.size) at state x.
  /// Returns false where h is undefined at x (e.g. a landmark behind the camera); h and H are then unspecified.
  virtual bool evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const = 0;

  /// evaluate() for a local filter that linearizes at a prior of covariance M (idx.size square: the feedback
  /// prior of eq 19/20). A model may also return a model-error covariance R_model (dimension() square, added
  /// to the measurement's R; left empty = none) for a prior uncertainty it leaves out of H. Only a model that
  /// depends on how well x is known overrides it (TimeShiftedModel, time_offset.h); the default ignores M.
  virtual bool evaluateAtPrior(const Vector& x, const Eigen::Ref<const Matrix>& M, const StateIndex& idx,
                               Vector& h, Matrix& H, Matrix& R_model) const {
    (void)M;
    R_model.resize(0, 0);
    return evaluate(x, idx, h, H);
  }

  /// Innovation r = z - h in this measurement's convention (angle wrap, line sign ambiguity), written into r
  /// (resized; no allocation once r has the size: the local filters call it per measurement and epoch).
  virtual void residualInto(const ConstVectorRef& z, const Vector& h, Vector& r) const { r = z - h; }
  /// Rows k (bit k) whose residual compares z with -h_k rather than h_k (an equivalent form of the prediction,
  /// e.g. a Hesse line's (-rho, gamma + pi)): their Jacobian is -H_k, and the local filters negate those rows
  /// of H (and of a model-error covariance) so that z keeps its own R. 0 for most models.
  virtual std::uint32_t residualRowFlips(const ConstVectorRef& z, const Vector& h) const {
    (void)z, (void)h;
    return 0;
  }

  /// Whether evaluateSparse() is implemented: the local filters then call it instead of evaluateAtPrior()
  /// and residualInto() (so a model that overrides evaluateAtPrior() must not implement it).
  virtual bool hasSparseJacobian() const { return false; }
  /// evaluate() and residualInto() in one call, with H by its non-zero columns: r = z - h(x) in this
  /// measurement's convention (dimension() <= SparseJacobian::kMaxRows values) and J = H. False where h is
  /// undefined at x or a value written is not finite, and when not implemented.
  virtual bool evaluateSparse(const Vector& x, const StateIndex& idx, const ConstVectorRef& z, double* r,
                              SparseJacobian& J) const {
    (void)x, (void)idx, (void)z, (void)r, (void)J;
    return false;
  }
  /// The same, returned.
  Vector residual(const ConstVectorRef& z, const Vector& h) const {
    Vector r;
    residualInto(z, h, r);
    return r;
  }
};

using MeasurementModelPtr = std::shared_ptr<const MeasurementModel>;

/// Largest dimension of a measurement (the models here have at most 3): a Measurement stores z and R inline
/// up to it, so that a measurement allocates nothing for them.
constexpr int kMaxMeasurementDimension = 6;

/// An Eigen vector (Cols = 1) or matrix (Cols = Eigen::Dynamic) of at most kMaxMeasurementDimension rows and
/// columns stored inline, whose constructors, assignments and resizes check that bound and throw
/// std::length_error beyond it (Eigen checks it in debug builds only). Bypassing them (noalias(), or a resize
/// through an expression that is not one of these) is not checked.
template <int Cols>
class BoundedMatrix
    : public Eigen::Matrix<double, Eigen::Dynamic, Cols, Eigen::ColMajor, kMaxMeasurementDimension,
                           Cols == 1 ? 1 : kMaxMeasurementDimension> {
 public:
  using Base = Eigen::Matrix<double, Eigen::Dynamic, Cols, Eigen::ColMajor, kMaxMeasurementDimension,
                             Cols == 1 ? 1 : kMaxMeasurementDimension>;
  BoundedMatrix() = default;
  /// Implicit, as Eigen's own constructors from expressions.
  template <typename Other>
  BoundedMatrix(const Eigen::EigenBase<Other>& other) : Base(checked(other)) {}
  template <typename Other>
  BoundedMatrix& operator=(const Eigen::EigenBase<Other>& other) {
    Base::operator=(checked(other));
    return *this;
  }
  void resize(Eigen::Index size) { Base::resize(checkedSize(size, Cols == 1 ? 1 : size)); }
  void resize(Eigen::Index rows, Eigen::Index cols) { Base::resize(checkedSize(rows, cols), cols); }
  BoundedMatrix& setZero(Eigen::Index size) { return resize(size), Base::setZero(), *this; }
  BoundedMatrix& setZero(Eigen::Index rows, Eigen::Index cols) {
    return resize(rows, cols), Base::setZero(), *this;
  }
  BoundedMatrix& setConstant(Eigen::Index size, double v) {
    return resize(size), Base::setConstant(v), *this;
  }
  BoundedMatrix& setConstant(Eigen::Index rows, Eigen::Index cols, double v) {
    return resize(rows, cols), Base::setConstant(v), *this;
  }
  BoundedMatrix& setIdentity(Eigen::Index rows, Eigen::Index cols) {
    return resize(rows, cols), Base::setIdentity(), *this;
  }
  using Base::setConstant;
  using Base::setIdentity;
  using Base::setZero;

 private:
  static Eigen::Index checkedSize(Eigen::Index rows, Eigen::Index cols) {
    if (rows < 0 || cols < 0 || rows > kMaxMeasurementDimension ||
        cols > (Cols == 1 ? 1 : kMaxMeasurementDimension)) {
      throw std::length_error("measurement z or R larger than kMaxMeasurementDimension");
    }
    return rows;
  }
  template <typename Other>
  static const Other& checked(const Eigen::EigenBase<Other>& other) {
    checkedSize(other.rows(), other.cols());
    return other.derived();
  }
};
using MeasurementVector = BoundedMatrix<1>;
using MeasurementCovariance = BoundedMatrix<Eigen::Dynamic>;

/// One measurement for a local filter. With one candidate model the association is known (map_id given or no
/// map element involved). With several, the local filter associates it at update time by gated nearest
/// neighbour in measurement space and drops it when two candidates fall inside the gate (ambiguous).
struct Measurement {
  std::vector<MeasurementModelPtr> candidates;
  MeasurementVector z;      ///< measured value (at most kMaxMeasurementDimension values)
  MeasurementCovariance R;  ///< measurement noise covariance, symmetric positive definite
};

}  // namespace core
}  // namespace dkff_localization
