// The measurement update of a local filter (paper eq 19/20) in information form, each quantity written once:
//   innovation covariance  S = H M H^T + R
//   gate statistic (NIS)   d2 = r^T S^-1 r                       (against a chi-square quantile, gating.h)
//   information            Y += H^T R^-1 H,  y += H^T R^-1 (r + H (x_lin - m))
//   posterior              P_i^-1 = M^-1 + Y,  x_i = m + P_i y   (eq 19/20; eq 21 with the sums)
// A measurement is kept on the columns c where its Jacobian is non-zero (a camera point touches 5 of the 13
// states), whitened by the Cholesky factor of its noise, R = L L^T: W = L^-1 H_c, w = L^-1 r. Then
// S = L (W M_cc W^T + I) L^T, so d2 = w^T (W M_cc W^T + I)^-1 w, and H^T R^-1 H = W^T W, H^T R^-1 r = W^T w.
#pragma once

#include <Eigen/Cholesky>

#include "dkff_localization/core/measurement_model.h"
#include "dkff_localization/core/types.h"

namespace dkff_localization {
namespace core {

/// One measurement (Jacobian H, d x n; noise R; residual r = z - h(x_lin)) on its non-zero columns, for a
/// state of N states (Eigen::Dynamic: the size of an augmented state, known at run time).
template <int N>
class GatheredMeasurement {
 public:
  using MatrixN = Eigen::Matrix<double, N, N>;
  using VectorN = Eigen::Matrix<double, N, 1>;
  static constexpr int kMaxDim = kMaxMeasurementDimension;
  /// d = 2, 3 with at most this many non-zero columns k: d and k are compile-time sizes.
  static constexpr int kMaxStaticColumns = N == Eigen::Dynamic || N > 8 ? 8 : N;

  /// Gathers H's non-zero columns and whitens H_c and r with R's Cholesky factor. False when R (symmetrized)
  /// is not positive definite, H, R or r hold non-finite values, or the sizes disagree.
  bool prepare(const Matrix& H, const ConstMatrixRef& R, const Vector& r);
  /// The same for H given by its non-zero columns (a model's evaluateSparse) on a state of n states.
  bool prepare(const SparseJacobian& H, int n, const ConstMatrixRef& R, const Vector& r);
  /// The gate statistic d2 = r^T (H M H^T + R)^-1 r. False when it is not finite.
  bool nis(const MatrixN& M, double& d2) const;
  /// Y += H^T R^-1 H, y += H^T R^-1 (r + H dx) (dx = x_lin - m, the iterated linearization's term; zero
  /// at the prior), r_Rinv_r += r^T R^-1 r.
  void accumulate(const VectorN& dx, MatrixN& Y, VectorN& y, double& r_Rinv_r) const;

 private:
  // R x C blocks and K column indices (Eigen::Dynamic: at most N).
  template <int R, int C>
  using Block = Eigen::Matrix<double, R, C, Eigen::ColMajor, R == Eigen::Dynamic ? N : R,
                              C == Eigen::Dynamic ? N : C>;
  template <int K>
  using Indices = Eigen::Matrix<int, K, 1, Eigen::ColMajor, K == Eigen::Dynamic ? N : K, 1>;

  // The three steps with D = d and K = k as compile-time constants for d = 2, 3 and k <= kMaxStaticColumns
  // (cameras, GPS, IMU: Eigen unrolls the small products and factorizations instead of looping over run-time
  // sizes), D = K = Eigen::Dynamic otherwise.
  template <int D, int K>
  bool whiten(const ConstMatrixRef& R, const Vector& r);
  template <int D, int K>
  bool nisDK(const MatrixN& M, double& d2) const;
  template <int D, int K>
  void accumulateDK(const VectorN& dx, MatrixN& Y, VectorN& y, double& r_Rinv_r) const;

  Indices<Eigen::Dynamic> c_;                  // the columns where H is non-zero, ascending
  Block<Eigen::Dynamic, Eigen::Dynamic> W_;    // H_c, then L^-1 H_c
  Block<Eigen::Dynamic, 1> w_;                 // L^-1 r
};

/// The posterior of the prior (m, M) under information increments (Y, y): eq 19/20 for one local filter,
/// eq 21 for their sums (the master): P = (M^-1 + Y)^-1, dx = x - m = P y and y^T P y (the NIS by Woodbury,
/// r^T S^-1 r = r^T R^-1 r - y^T P y), without M^-1. Y and y vanish outside the states c that Y observes;
/// with M_cc = L L^T and A = I + L^T Y_cc L (positive definite, eigenvalues >= 1), P E_c = M E_c (I + Y_cc
/// M_cc)^-1 gives dx = M(:, c) L^-T A^-1 L^T y_c and y^T P y = y_c^T L A^-1 L^T y_c; over every state
/// P = L A^-1 L^T. With P given, c is every state and P is filled. False when M_cc is not positive definite
/// or a result is not finite.
template <int N>
bool posterior(const Eigen::Matrix<double, N, N>& M, const Eigen::Matrix<double, N, N>& Y,
               const Eigen::Matrix<double, N, 1>& y, Eigen::Matrix<double, N, 1>& dx, double& y_P_y,
               Eigen::Matrix<double, N, N>* P = nullptr);

/// localMasterStatistic (consistency_monitor.h) on the states the filter observes (positive diagonal of Y):
/// Y and y vanish outside them, and so does Y + Y M Y.
template <int N>
double observedLocalMasterStatistic(const Eigen::Matrix<double, N, N>& Y,
                                    const Eigen::Matrix<double, N, 1>& y,
                                    const Eigen::Matrix<double, N, N>& M, int& dof);

}  // namespace core
}  // namespace dkff_localization
