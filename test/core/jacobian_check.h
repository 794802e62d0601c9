// Test helpers for the measurement models: random plausible states and a central finite-difference check of
// an analytic Jacobian.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <sstream>

#include "dkff_localization/core/measurement_model.h"

namespace dkff_test {

using dkff_localization::core::Matrix;
using dkff_localization::core::MeasurementModel;
using dkff_localization::core::StateIndex;
using dkff_localization::core::Vector;

/// A state with every entry in a range a vehicle on a road can have.
inline Vector randomState(const StateIndex& idx, std::mt19937& rng) {
  const auto uniform = [&rng](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  Vector x = Vector::Zero(idx.size);
  const auto set = [&x](int i, double value) {
    if (StateIndex::has(i)) x(i) = value;
  };
  set(idx.x, uniform(-50, 50)), set(idx.y, uniform(-50, 50)), set(idx.z, uniform(-5, 5));
  set(idx.vx, uniform(-15, 15)), set(idx.vy, uniform(-15, 15)), set(idx.vz, uniform(-1, 1));
  set(idx.yaw, uniform(-M_PI, M_PI)), set(idx.yaw_rate, uniform(-0.5, 0.5));
  set(idx.alpha, uniform(-0.15, 0.15)), set(idx.alpha_rate, uniform(-0.05, 0.05));
  set(idx.phi, uniform(-0.5, 0.5)), set(idx.c0, uniform(-1e-3, 1e-3)), set(idx.c1, uniform(-1e-5, 1e-5));
  return x;
}

/// Central differences (f(x + e_j s) - f(x - e_j s)) / 2s, the difference taken by diff (for wrapped angles).
inline Matrix numericJacobian(const std::function<Vector(const Vector&)>& f, const Vector& x,
                              const std::function<Vector(const Vector&, const Vector&)>& diff,
                              double step = 1e-6) {
  const Vector f0 = f(x);
  Matrix J(f0.size(), x.size());
  for (int j = 0; j < x.size(); ++j) {
    Vector xp = x, xm = x;
    xp(j) += step, xm(j) -= step;
    J.col(j) = diff(f(xp), f(xm)) / (2.0 * step);
  }
  return J;
}

/// Element-wise |A - N| <= tol (1 + |N|).
inline ::testing::AssertionResult matricesClose(const Matrix& analytic, const Matrix& numeric, double tol) {
  if (analytic.rows() != numeric.rows() || analytic.cols() != numeric.cols()) {
    return ::testing::AssertionFailure() << "size " << analytic.rows() << "x" << analytic.cols() << " vs "
                                         << numeric.rows() << "x" << numeric.cols();
  }
  const Matrix bound = tol * (Matrix::Ones(numeric.rows(), numeric.cols()) + numeric.cwiseAbs());
  if (((analytic - numeric).cwiseAbs().array() <= bound.array()).all()) return ::testing::AssertionSuccess();
  std::ostringstream s;
  s << "analytic\n" << analytic << "\nnumeric\n" << numeric;
  return ::testing::AssertionFailure() << s.str();
}

/// evaluateSparse() at x gives the H and the residual of evaluate() and residualInto(): the columns strictly
/// ascending, exactly the non-zero columns' values (one implementation behind both), r = z - h for a z near
/// h and for z in the other representation of a line (rho and gamma + pi, where the model has one).
inline ::testing::AssertionResult sparseEvaluationMatches(const MeasurementModel& model, const Vector& x,
                                                          const StateIndex& idx, const Vector& h,
                                                          const Matrix& H) {
  const int d = model.dimension();
  if (d > dkff_localization::core::SparseJacobian::kMaxRows) {
    return ::testing::AssertionFailure() << "sparse Jacobian of dimension " << d;
  }
  Vector z = h;
  for (int a = 0; a < d; ++a) z(a) += 0.01 * (a + 1);
  for (int variant = 0; variant < 2; ++variant) {
    if (variant == 1) {  // the other representation of the same line, where the residual has such a rule
      if (d != 2) break;
      z(0) = -z(0), z(1) += M_PI;
    }
    double r[dkff_localization::core::SparseJacobian::kMaxRows];
    dkff_localization::core::SparseJacobian J;
    if (!model.evaluateSparse(x, idx, z, r, J)) return ::testing::AssertionFailure() << "not evaluable";
    for (int j = 1; j < J.k; ++j) {
      if (!(J.cols[j] > J.cols[j - 1])) return ::testing::AssertionFailure() << "columns not ascending";
    }
    Matrix dense;
    J.toDense(d, idx.size, dense);
    // Rows whose residual compares z with -h (residualRowFlips) carry -H.
    Matrix expected_H = H;
    const std::uint32_t flips = model.residualRowFlips(z, h);
    for (int a = 0; a < d; ++a) {
      if ((flips >> a) & 1u) expected_H.row(a) = -expected_H.row(a);
    }
    if (!(dense.array() == expected_H.array()).all()) {
      return ::testing::AssertionFailure() << "sparse H\n" << dense << "\nagainst evaluate()'s\n" << expected_H;
    }
    const Vector expected = model.residual(z, h);
    for (int a = 0; a < d; ++a) {
      if (!(std::abs(r[a] - expected(a)) <= 1e-12 * (1.0 + std::abs(expected(a))))) {
        return ::testing::AssertionFailure() << "sparse residual " << r[a] << " against " << expected(a);
      }
    }
  }
  return ::testing::AssertionSuccess();
}

/// The model's H at x agrees with central finite differences of h (differenced with model.residual, so angle
/// wrap and line sign conventions are respected).
inline ::testing::AssertionResult jacobianMatchesFiniteDifferences(const MeasurementModel& model,
                                                                   const Vector& x, const StateIndex& idx,
                                                                   double tol = 1e-6) {
  Vector h;
  Matrix H;
  if (!model.evaluate(x, idx, h, H)) return ::testing::AssertionFailure() << "evaluate() false at x";
  if (h.size() != model.dimension() || H.rows() != model.dimension() || H.cols() != idx.size) {
    return ::testing::AssertionFailure() << "h/H have the wrong size";
  }
  bool all_ok = true;
  const auto f = [&](const Vector& xs) {
    Vector hs;
    Matrix Hs;
    all_ok = model.evaluate(xs, idx, hs, Hs) && all_ok;
    return hs;
  };
  const auto diff = [&model](const Vector& a, const Vector& b) { return model.residual(a, b); };
  const Matrix numeric = numericJacobian(f, x, diff);
  if (!all_ok) return ::testing::AssertionFailure() << "evaluate() false next to x";
  if (model.hasSparseJacobian()) {
    const ::testing::AssertionResult sparse = sparseEvaluationMatches(model, x, idx, h, H);
    if (!sparse) return sparse;
  }
  return matricesClose(H, numeric, tol);
}

}  // namespace dkff_test
