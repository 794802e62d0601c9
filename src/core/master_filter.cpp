// Master filter of the DKFF (paper eq 21) and the covariance repair shared by the fusion.
#include "dkff_localization/core/master_filter.h"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "dkff_localization/core/small_cholesky.h"

namespace dkff_localization {
namespace core {

template <typename MatrixType>
bool makeSymmetricPositiveDefinite(MatrixType& A, double min_eigenvalue) {
  if (!allFiniteCoeffs(A)) return false;
  A = (0.5 * (A + A.transpose())).eval();
  typename MatrixType::PlainObject L = A;
  constexpr int kFixed = MatrixType::RowsAtCompileTime;
  if (small::choleskyInPlace<kFixed>(L.data(), static_cast<int>(L.rows()))) return true;
  // Rare path: clamp the eigenvalues (relative to the largest, so that the repair is scale-free).
  Eigen::SelfAdjointEigenSolver<typename MatrixType::PlainObject> es(A);
  if (es.info() != Eigen::Success) return false;
  auto lambda = es.eigenvalues().eval();
  const double floor = min_eigenvalue * std::max(1.0, lambda.cwiseAbs().maxCoeff());
  for (Eigen::Index i = 0; i < lambda.size(); ++i) lambda(i) = std::max(lambda(i), floor);
  A = es.eigenvectors() * lambda.asDiagonal() * es.eigenvectors().transpose();
  A = (0.5 * (A + A.transpose())).eval();
  return allFiniteCoeffs(A);
}

namespace {

// makeSymmetricPositiveDefinite that also keeps the Cholesky factor L of the result when the common path (A
// already positive definite) finds it; have_factor false after a repair.
template <typename MatrixType>
bool repairKeepingFactor(MatrixType& A, MatrixType& L, bool& have_factor) {
  have_factor = false;
  if (!allFiniteCoeffs(A)) return false;
  const Eigen::Index n = A.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j + 1; i < n; ++i) A(i, j) = A(j, i) = 0.5 * (A(i, j) + A(j, i));
  }
  L = A;
  constexpr int kFixed = MatrixType::RowsAtCompileTime;
  if (small::choleskyInPlace<kFixed>(L.data(), static_cast<int>(n))) return have_factor = true;
  return makeSymmetricPositiveDefinite(A);
}

// A^-1 of a symmetric positive definite A (column-major storage); false unless positive definite. L and
// work: scratch of A's size.
template <typename MatrixType>
bool inverseSpd(const MatrixType& A, MatrixType& inv, MatrixType& L, MatrixType& work) {
  constexpr int kFixed = MatrixType::RowsAtCompileTime;
  const int n = static_cast<int>(A.rows());
  L = A;
  if (!small::choleskyInPlace<kFixed>(L.data(), n)) return false;
  inv.resize(n, n), work.resize(n, n);
  small::inverseFromCholesky<kFixed>(L.data(), n, inv.data(), work.data());
  return true;
}

}  // namespace

template <int N>
MasterFilter<N>::MasterFilter(int state_size) : n_(state_size) {
  m_.setZero(state_size);
  M_.setIdentity(state_size, state_size);
}

template <int N>
bool MasterFilter<N>::set(double t_s, const Vector& x, const Matrix& P) {
  if (x.size() != n_ || P.rows() != n_ || P.cols() != n_ || !x.allFinite() || !P.allFinite() ||
      !std::isfinite(t_s)) {
    return false;
  }
  MatrixN M = P;
  if (!makeSymmetricPositiveDefinite(M)) return false;
  t_s_ = t_s;
  m_ = x;
  M_ = M;
  factor_valid_ = false;
  return true;
}

template <int N>
void MasterFilter<N>::predictTo(double t_s, const MotionModel& model) {
  const double dt = t_s - t_s_;
  if (!(dt > 0.0)) return;
  x_dyn_ = m_;
  model.predict(x_dyn_, dt, F_dyn_, Q_dyn_);
  t_s_ = t_s;
  if (x_dyn_.size() != n_ || F_dyn_.rows() != n_ || F_dyn_.cols() != n_ || Q_dyn_.rows() != n_ ||
      Q_dyn_.cols() != n_ || !allFiniteCoeffs(x_dyn_) || !allFiniteCoeffs(F_dyn_) ||
      !allFiniteCoeffs(Q_dyn_)) {
    return;  // a model that cannot predict this state: keep the estimate (time advances)
  }
  // M <- F M F^T + Q over F's non-zero entries: F is the identity plus a few couplings. With G = M F^T,
  // G(:, i) = sum_k F(i, k) M(:, k), and F M F^T = G^T F^T, whose column i is sum_k F(i, k) G(k, :)^T; both
  // loops run over contiguous columns (G transposed once in between).
  // The non-zero entries are compacted without a branch (each entry written, the count advanced by f != 0):
  // push_back's size update and a data-dependent branch per entry cost more than the products below.
  const double* Fd = F_dyn_.data();
  if (static_cast<int>(nonzero_.size()) < n_ * n_) nonzero_.resize(static_cast<std::size_t>(n_) * n_);
  Coupling* nz = nonzero_.data();
  int count = 0;
  for (int k = 0; k < n_; ++k) {
    for (int i = 0; i < n_; ++i) {
      const double f = Fd[k * n_ + i];
      nz[count] = Coupling{i, k, f};
      count += f != 0.0 ? 1 : 0;
    }
  }
  MatrixN G = MatrixN::Zero(n_, n_);
  for (int c = 0; c < count; ++c) G.col(nz[c].i) += nz[c].f * M_.col(nz[c].k);
  const MatrixN Gt = G.transpose();
  MatrixN M = Q_dyn_;
  for (int c = 0; c < count; ++c) M.col(nz[c].i) += nz[c].f * Gt.col(nz[c].k);
  // The factor of the predicted M is kept for feedback()'s M^-1.
  if (!repairKeepingFactor(M, factor_, factor_valid_)) return;
  m_ = x_dyn_;
  M_ = M;
}

template <int N>
bool MasterFilter<N>::inflate(const MatrixN& dM) {
  MatrixN M = M_ + dM;
  if (!makeSymmetricPositiveDefinite(M)) return false;
  M_ = M;
  factor_valid_ = false;
  return true;
}

template <int N>
bool MasterFilter<N>::feedback(FeedbackPrior<N>& prior) const {
  prior.t_s = t_s_;
  prior.m = m_;
  prior.M = M_;
  prior.m_dynamic = m_;
  if (factor_valid_) {  // M's factor from the prediction
    MatrixN work(n_, n_);
    prior.M_inv.resize(n_, n_);
    small::inverseFromCholesky<N>(factor_.data(), n_, prior.M_inv.data(), work.data());
  } else {
    MatrixN L, work;
    if (!inverseSpd(M_, prior.M_inv, L, work)) return false;  // symmetric by construction
  }
  return allFiniteCoeffs(prior.M_inv);
}

template <int N>
bool MasterFilter<N>::fuse(const FeedbackPrior<N>& prior, const LocalContribution<N>* contributions, int n,
                           const MotionModel& model) {
  if (n < 1) return true;
  // Eq 21 with P_i^-1 = M^-1 + Y_i and P_i^-1 x_i = P_i^-1 m + y_i:
  //   P^-1 = sum P_i^-1 - (n-1) M^-1 = M^-1 + sum Y_i,   x = P (sum P_i^-1 x_i - (n-1) M^-1 m) = m + P sum
  //   y_i.
  MatrixN info = prior.M_inv;
  VectorN y = VectorN::Zero(n_);
  for (int i = 0; i < n; ++i) {
    info += *contributions[i].Y;
    y += *contributions[i].y;
  }
  // Symmetric by construction (M^-1 and each Y_i are mirrored); the factorization reads the lower triangle.
  // Cholesky of the Jacobi-scaled information D^-1/2 A D^-1/2 (unit diagonal): the states have different
  // units, so conditioning is judged after scaling.
  const VectorN d = info.diagonal();
  if (!(d.array() > 0.0).all() || !d.allFinite()) return false;
  const VectorN s = d.cwiseSqrt().cwiseInverse();
  MatrixN L = s.asDiagonal() * info * s.asDiagonal();
  if (!small::choleskyInPlace<N>(L.data(), n_)) return false;
  // With a unit diagonal the largest Cholesky pivot is <= 1, so a smallest pivot^2 above 1e-14 bounds the
  // (scaled) condition number estimate (max/min pivot)^2 below 1e14.
  const double min_pivot = L.diagonal().minCoeff();
  if (!(min_pivot * min_pivot > 1e-14)) return false;
  VectorN dx = s.cwiseProduct(y);
  small::solveCholesky<N>(L.data(), n_, dx.data());
  dx = s.cwiseProduct(dx);
  MatrixN P(n_, n_), work(n_, n_);
  small::inverseFromCholesky<N>(L.data(), n_, P.data(), work.data());  // symmetric by construction
  P = s.asDiagonal() * P * s.asDiagonal();
  if (!allFiniteCoeffs(dx) || !allFiniteCoeffs(P)) return false;
  x_dyn_ = prior.m;
  x_dyn_ += dx;
  model.normalize(x_dyn_);
  if (!allFiniteCoeffs(x_dyn_)) return false;
  m_ = x_dyn_;
  M_ = P;
  factor_valid_ = false;
  return true;
}

template class MasterFilter<13>;
template class MasterFilter<7>;
template class MasterFilter<Eigen::Dynamic>;
template bool makeSymmetricPositiveDefinite<Matrix>(Matrix&, double);
template bool makeSymmetricPositiveDefinite<Eigen::Matrix<double, 13, 13>>(Eigen::Matrix<double, 13, 13>&,
                                                                           double);
template bool makeSymmetricPositiveDefinite<Eigen::Matrix<double, 7, 7>>(Eigen::Matrix<double, 7, 7>&,
                                                                         double);

}  // namespace core
}  // namespace dkff_localization
