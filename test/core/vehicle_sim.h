// A simulated vehicle for the fusion tests: the truth follows the motion model with its own process noise,
// x_{k+1} = f(x_k, dt) + w_k with w_k ~ N(0, Q(dt)), and simple linear sensors observe it.
#pragma once

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "dkff_localization/core/linear_measurement.h"
#include "dkff_localization/core/motion_model.h"

namespace dkff_test_sim {

using dkff_localization::core::Matrix;
using dkff_localization::core::MotionModel;
using dkff_localization::core::Vector;

class Truth {
 public:
  Truth(const MotionModel& model, const Vector& x0, unsigned seed) : model_(model), x_(x0), rng_(seed) {}

  void step(double dt_s) {
    Matrix F, Q;
    model_.predict(x_, dt_s, F, Q);
    x_ += sampleGaussian(Q);
    model_.normalize(x_);
  }
  /// A sample of N(0, C) for a positive semidefinite C.
  Vector sampleGaussian(const Matrix& C) {
    const Eigen::SelfAdjointEigenSolver<Matrix> es(C);
    Vector n(C.rows());
    for (int i = 0; i < n.size(); ++i) n(i) = normal_(rng_) * std::sqrt(std::max(es.eigenvalues()(i), 0.0));
    return es.eigenvectors() * n;
  }
  /// z = h(x) + v with v ~ N(0, R).
  Vector measure(const dkff_localization::core::MeasurementModel& m, const Matrix& R) {
    Vector h;
    Matrix H;
    m.evaluate(x_, model_.index(), h, H);
    return h + sampleGaussian(R);
  }
  const Vector& x() const { return x_; }
  Vector& x() { return x_; }

 private:
  const MotionModel& model_;
  Vector x_;
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

/// Normalized estimation error squared of the states `rows` (all when empty): e^T P^-1 e over that block.
inline double nees(const MotionModel& model, const Vector& estimate, const Matrix& P, const Vector& truth) {
  const Vector e = model.difference(truth, estimate);
  return e.dot(P.ldlt().solve(e));
}

}  // namespace dkff_test_sim
