// Test helpers of the motion-model and fusion tests: random plausible vehicle states and an element-wise
// matrix comparison.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

#include "dkff_localization/core/types.h"

namespace dkff_test_motion {

using dkff_localization::core::Matrix;
using dkff_localization::core::StateIndex;
using dkff_localization::core::Vector;

inline double uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

/// A state with every entry in a range a road vehicle can have (the velocity not necessarily along the
/// heading).
inline Vector randomVehicleState(const StateIndex& idx, std::mt19937& rng) {
  Vector x = Vector::Zero(idx.size);
  const auto set = [&](int i, double lo, double hi) {
    if (StateIndex::has(i)) x(i) = uniform(rng, lo, hi);
  };
  set(idx.x, -50, 50), set(idx.y, -50, 50), set(idx.z, -5, 5);
  set(idx.vx, -15, 15), set(idx.vy, -15, 15), set(idx.vz, -1, 1);
  set(idx.yaw, -M_PI, M_PI), set(idx.yaw_rate, -1.0, 1.0);
  set(idx.alpha, -0.15, 0.15), set(idx.alpha_rate, -0.05, 0.05);
  set(idx.phi, -0.5, 0.5), set(idx.c0, -1e-3, 1e-3), set(idx.c1, -1e-5, 1e-5);
  return x;
}

/// Element-wise |A - B| <= tol (1 + |B|).
inline ::testing::AssertionResult near(const Matrix& A, const Matrix& B, double tol) {
  if (A.rows() != B.rows() || A.cols() != B.cols()) return ::testing::AssertionFailure() << "sizes differ";
  const Matrix err = (A - B).cwiseAbs();
  const Matrix bound = tol * (Matrix::Ones(B.rows(), B.cols()) + B.cwiseAbs());
  if ((err.array() <= bound.array()).all()) return ::testing::AssertionSuccess();
  std::ostringstream s;
  s << "max error " << err.maxCoeff() << "\nA\n" << A << "\nB\n" << B;
  return ::testing::AssertionFailure() << s.str();
}

}  // namespace dkff_test_motion
