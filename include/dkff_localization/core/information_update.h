// Measurement-level algebra of the local filters in information form, for one measurement with Jacobian H
// (d x N), noise R and residual r: the gate statistic and the accumulation of H^T R^-1 H and H^T R^-1 r.
// Dimensions 1-3 in the fixed-size filters run on the non-zero columns of H only, on stack arrays.
#pragma once

#include <cstdint>

#include "dkff_localization/core/measurement_model.h"
#include "dkff_localization/core/types.h"

namespace dkff_localization {
namespace core {

/// d2 = r^T (H M H^T + R)^-1 r. False when H M H^T + R is not positive definite or d2 is not finite.
template <int N>
bool informationMahalanobis(const Matrix& H, const Eigen::Matrix<double, N, N>& M, const ConstMatrixRef& R,
                            const Vector& r, double& d2);

/// Y += H^T R^-1 H, y += H^T R^-1 (r + H dx) (dx = x_lin - m, the iterated linearization's term),
/// r_Rinv_r += r^T R^-1 r. False (nothing added) when R is not positive definite.
template <int N>
bool informationAccumulate(const Matrix& H, const ConstMatrixRef& R, const Vector& r,
                           const Eigen::Matrix<double, N, 1>& dx, Eigen::Matrix<double, N, N>& Y,
                           Eigen::Matrix<double, N, 1>& y, double& r_Rinv_r);

/// The information increments Y_cc (upper triangle) and y_c of a run of measurements that observe the same
/// columns c, summed densely (fixed stride, no column index per entry) and added into Y and y once per run:
/// a camera filter's points all touch the same 5 pose states.
struct ColumnBlock {
  static constexpr int kMaxCols = 8;
  int k = 0;                         ///< 0: empty
  std::uint64_t columns = 0;         ///< the set c as a bit mask (the key of the run)
  int cols[kMaxCols];                ///< c, ascending
  double Y[kMaxCols * kMaxCols][2];  ///< column-major, stride kMaxCols, upper triangle; two partial sums each
  double y[kMaxCols][2];

  /// Adds the block into Y (upper triangle) and y and empties it.
  template <typename MatrixType, typename VectorType>
  void flushInto(MatrixType& Y_full, VectorType& y_full) {
    for (int j = 0; j < k; ++j) {
      y_full(cols[j]) += y[j][0] + y[j][1];
      for (int i = 0; i <= j; ++i) {
        Y_full(cols[i], cols[j]) += Y[j * kMaxCols + i][0] + Y[j * kMaxCols + i][1];
      }
    }
    k = 0;
  }
};

/// The Cholesky factor L of the prior's M_cc for one column set c (keyed as ColumnBlock): computed once for
/// a run of measurements on c (from its second measurement), it makes each gate S = (H_c L)(H_c L)^T + R,
/// half the products of H_c M_cc H_c^T. Valid for one prior M: reset (columns = 0) when M changes.
struct PriorFactor {
  static constexpr int kMaxCols = ColumnBlock::kMaxCols;
  std::uint64_t columns = 0;      ///< 0: none
  bool factored = false;          ///< L computed for columns
  bool ok = false;                ///< M_cc positive definite (L usable)
  double L[kMaxCols * kMaxCols];  ///< lower triangle, column-major k x k (leading dimension k)
};

/// One measurement's algebra on the columns c where its Jacobian H (d x n) is non-zero: H_c gathered once,
/// R^-1 formed once (in closed form for d = 1, 2: no square root or division chain on the gate's critical
/// path; from a Cholesky factor for d >= 3). Then the gate statistic is r^T (H_c M_cc H_c^T + R)^-1 r and
/// the information increments are H_c^T R^-1 H_c and H_c^T R^-1 (r + H_c dx_c). prepare() once per
/// evaluation; the gate statistic and the accumulation share it. Stack storage only.
template <int N>
class GatheredMeasurement {
 public:
  using MatrixN = Eigen::Matrix<double, N, N>;
  using VectorN = Eigen::Matrix<double, N, 1>;
  static constexpr int kMaxDim = 6;
  static constexpr int kMaxCols = N == Eigen::Dynamic ? 32 : N;

  /// Whether prepare() can take a d x n Jacobian (else use the generic functions above).
  static bool supports(int d, int n) { return d >= 1 && d <= kMaxDim && n >= 1 && n <= kMaxCols; }
  /// False when R (symmetrized) is not positive definite, or H, R or r hold non-finite values, or the sizes
  /// are unsupported.
  bool prepare(const Matrix& H, const ConstMatrixRef& R, const Vector& r);
  /// prepare() from H by its non-zero columns (MeasurementModel::evaluateSparse) and the d values of r, for
  /// a state of size n: the same checks (and the columns strictly ascending in [0, n)), without the dense H.
  bool prepareSparse(const SparseJacobian& J, int d, int n, const ConstMatrixRef& R, const double* r);
  /// d2 = r^T (H M H^T + R)^-1 r. False when the innovation covariance is not positive definite.
  bool mahalanobis(const MatrixN& M, double& d2) const;
  /// The same through factor, recomputed from M when it holds other columns (d <= 3, at most
  /// PriorFactor::kMaxCols columns; else, or when M_cc is not positive definite, as above).
  bool mahalanobis(const MatrixN& M, PriorFactor& factor, double& d2) const;
  /// Y += H^T R^-1 H, y += H^T R^-1 (r + H dx), r_Rinv_r += r^T R^-1 r. Writes Y's upper triangle only: copy
  /// it to the lower one (symmetrizeFromUpper) after the last accumulation.
  void accumulate(const VectorN& dx, MatrixN& Y, VectorN& y, double& r_Rinv_r) const;
  /// The same into block where the measurement has d <= 3 and at most ColumnBlock::kMaxCols columns (the
  /// block, flushed into Y and y first when it holds other columns, is then keyed by this measurement's);
  /// directly into Y and y otherwise. Flush the block before reading Y or y.
  void accumulate(const VectorN& dx, ColumnBlock& block, MatrixN& Y, VectorN& y, double& r_Rinv_r) const;

 private:
  // The same with the dimension a compile-time constant (the loops over it unroll; with a run-time d the
  // compiler's vector prologues cost more than the arithmetic at d = 1-3).
  template <int D>
  bool prepareFixed(const Matrix& H, const ConstMatrixRef& R, const Vector& r);
  // R_, R^-1, r and r^T R^-1 r; false when R is not positive definite or a value is not finite.
  template <int D>
  bool prepareNoise(const ConstMatrixRef& R, const double* r);
  template <int D>
  bool prepareSparseFixed(const SparseJacobian& J, int n, const ConstMatrixRef& R, const double* r);
  // Dispatch on the number k of observed columns: with k a compile-time constant as well (K > 0; 0: run-time
  // k_) the gate and the accumulation of a camera point (d = 2, k = 5) unroll completely.
  template <int D>
  bool mahalanobisD(const MatrixN& M, double& d2) const;
  template <int D>
  void accumulateD(const VectorN& dx, MatrixN& Y, VectorN& y) const;
  template <int D, int K>
  bool mahalanobisFixed(const MatrixN& M, double& d2) const;
  template <int D>
  bool mahalanobisFactoredD(const double* L, double& d2) const;
  template <int D, int K>
  bool mahalanobisFactoredFixed(const double* L, double& d2) const;
  template <int D>
  void accumulateBlockD(const VectorN& dx, ColumnBlock& block) const;
  // Into Y and y (column-major, n x n).
  template <int D, int K>
  void accumulateFixed(const VectorN& dx, double* Yd, double* yd, int n) const;
  template <int D, int K>
  void accumulateBlockFixed(const VectorN& dx, ColumnBlock& block) const;
  // rt = r + H_c dx_c over the first j_or_k columns (rt non-null), Tj = R^-1 H_c(:, j_or_k) (Tj non-null).
  template <int D>
  void rtAndT(const VectorN& dx, int j_or_k, double* rt, double* Tj) const;

  int d_ = 0, k_ = 0;
  std::uint64_t columns_ = 0;  // cols_ as a bit mask; 0 where a column is >= 64 (no ColumnBlock then)
  int cols_[kMaxCols];
  double Hc_[kMaxCols][kMaxDim];  // H's gathered column j, contiguous
  double r_[kMaxDim];
  double R_[kMaxDim * kMaxDim];     // symmetrized R, column-major d x d
  double Rinv_[kMaxDim * kMaxDim];  // R^-1, column-major d x d
  double r_Rinv_r_ = 0.0;
};

/// A(i, j) = A(j, i) for i > j: the lower triangle from the upper one.
template <typename MatrixType>
void symmetrizeFromUpper(MatrixType& A) {
  for (Eigen::Index j = 0; j < A.cols(); ++j) {
    for (Eigen::Index i = j + 1; i < A.rows(); ++i) A(i, j) = A(j, i);
  }
}

/// The local posterior P_i^-1 = M^-1 + Y, x_i = m + P_i y (eq 19/20) on the observed states c (positive
/// diagonal of Y; Y and y vanish elsewhere), without the n x n solve: with M_cc = L L^T and
/// B = I + L^T Y_cc L (eigenvalues >= 1), y^T P_i y = u^T B^-1 u for u = L^T y_c, and
/// P_i y = M_{:,c} L^-T B^-1 u. dx is filled only when want_dx. With consistency non-null it also returns
/// observedLocalMasterStatistic(Y, y, M, *dof) from the same factor (Y_cc + Y_cc M_cc Y_cc = Y_cc + G G^T,
/// G = Y_cc L). False when M_cc is not positive definite (then nothing is returned).
template <int N>
bool observedPosterior(const Eigen::Matrix<double, N, N>& Y, const Eigen::Matrix<double, N, 1>& y,
                       const Eigen::Matrix<double, N, N>& M, bool want_dx, double& y_P_y,
                       Eigen::Matrix<double, N, 1>& dx, double* consistency = nullptr, int* dof = nullptr);

/// localMasterStatistic (consistency_monitor.h) on the states the filter observes (non-zero diagonal of Y):
/// Y and y vanish outside them, and so does Y + Y M Y.
template <int N>
double observedLocalMasterStatistic(const Eigen::Matrix<double, N, N>& Y,
                                    const Eigen::Matrix<double, N, 1>& y,
                                    const Eigen::Matrix<double, N, N>& M, int& dof);

}  // namespace core
}  // namespace dkff_localization
