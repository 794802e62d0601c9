// A random linear Gaussian system for the fusion tests: a linear motion model (x' = Phi(dt) x, Q = Qc dt) and
// a centralized Kalman filter that processes the same measurements in one batch per epoch.
#pragma once

#include <Eigen/Cholesky>
#include <random>
#include <vector>

#include "dkff_localization/core/measurement_model.h"
#include "dkff_localization/core/motion_model.h"

namespace dkff_test_linear {

using dkff_localization::core::Matrix;
using dkff_localization::core::MotionModel;
using dkff_localization::core::StateIndex;
using dkff_localization::core::Vector;

inline Matrix randomSpd(int n, std::mt19937& rng, double lo, double hi) {
  std::normal_distribution<double> g(0.0, 1.0);
  Matrix A(n, n);
  for (int i = 0; i < n * n; ++i) A(i) = g(rng);
  const Eigen::HouseholderQR<Matrix> qr(A);
  const Matrix Qm = qr.householderQ();
  std::uniform_real_distribution<double> u(lo, hi);
  Vector d(n);
  for (int i = 0; i < n; ++i) d(i) = u(rng);
  return Qm * d.asDiagonal() * Qm.transpose();
}

inline Matrix randomMatrix(int r, int c, std::mt19937& rng, double scale = 1.0) {
  std::normal_distribution<double> g(0.0, scale);
  Matrix A(r, c);
  for (int i = 0; i < r * c; ++i) A(i) = g(rng);
  return A;
}

/// x' = exp(Fc dt) x (Taylor series with scaling and squaring), Q = Qc dt.
class LinearMotion : public MotionModel {
 public:
  LinearMotion(const Matrix& Fc, const Matrix& Qc) : Fc_(Fc), Qc_(Qc) {
    index_.size = static_cast<int>(Fc.rows());
  }
  const StateIndex& index() const override { return index_; }
  std::string name() const override { return "linear"; }
  void predict(Vector& x, double dt, Matrix& F, Matrix& Q) const override {
    F = transition(dt);
    Q = dt > 0.0 ? Matrix(Qc_ * dt) : Matrix::Zero(index_.size, index_.size);
    x = F * x;
  }
  Vector difference(const Vector& a, const Vector& b) const override { return a - b; }
  void normalize(Vector&) const override {}

  Matrix transition(double dt) const {
    const int n = index_.size;
    if (!(dt > 0.0)) return Matrix::Identity(n, n);
    int squarings = 0;
    Matrix A = Fc_ * dt;
    while (A.norm() > 0.1) A /= 2.0, ++squarings;
    Matrix E = Matrix::Identity(n, n), term = Matrix::Identity(n, n);
    for (int k = 1; k < 20; ++k) {
      term = term * A / k;
      E += term;
    }
    for (int s = 0; s < squarings; ++s) E = E * E;
    return E;
  }

 private:
  Matrix Fc_, Qc_;
  StateIndex index_;
};

/// The centralized Kalman filter: the same prediction, then all measurements of an epoch in one batch update.
struct CentralKf {
  const MotionModel* model;
  double t = 0.0;
  Vector x;
  Matrix P;

  void predictTo(double t_s) {
    if (t_s <= t) return;
    Matrix F, Q;
    model->predict(x, t_s - t, F, Q);
    P = F * P * F.transpose() + Q;
    t = t_s;
  }
  /// Batch update with stacked H, R and residual (z - h(x)).
  void update(const Matrix& H, const Matrix& R, const Vector& r) {
    const Matrix S = H * P * H.transpose() + R;
    const Matrix K = P * H.transpose() * S.ldlt().solve(Matrix::Identity(S.rows(), S.rows()));
    x += K * r;
    const Matrix I_KH = Matrix::Identity(P.rows(), P.rows()) - K * H;
    P = I_KH * P * I_KH.transpose() + K * R * K.transpose();  // Joseph form
    P = 0.5 * (P + P.transpose());
  }
};

}  // namespace dkff_test_linear
