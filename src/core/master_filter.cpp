// Master filter of the DKFF (paper eq 21) and the covariance repair shared by the fusion.
#include "dkff_localization/core/master_filter.h"

#include <Eigen/Eigenvalues>
#include <cmath>


namespace dkff_localization {
namespace core {

template <typename MatrixType>
bool makeSymmetricPositiveDefinite(MatrixType& A, double min_eigenvalue) {
  if (!allFiniteCoeffs(A)) return false;
  A = (0.5 * (A + A.transpose())).eval();
  using Plain = typename MatrixType::PlainObject;
  if (Eigen::LLT<Plain>(A).info() == Eigen::Success) return true;
  // Rare path: clamp the eigenvalues (relative to the largest, so that the repair is scale-free).
  Eigen::SelfAdjointEigenSolver<Plain> es(A);
  if (es.info() != Eigen::Success) return false;
  auto lambda = es.eigenvalues().eval();
  const double floor = min_eigenvalue * std::max(1.0, lambda.cwiseAbs().maxCoeff());
  for (Eigen::Index i = 0; i < lambda.size(); ++i) lambda(i) = std::max(lambda(i), floor);
  A = es.eigenvectors() * lambda.asDiagonal() * es.eigenvectors().transpose();
  A = (0.5 * (A + A.transpose())).eval();
  return allFiniteCoeffs(A);
}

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
  if (!makeSymmetricPositiveDefinite(M)) return;
  m_ = x_dyn_;
  M_ = M;
}

template <int N>
bool MasterFilter<N>::inflate(const MatrixN& dM) {
  MatrixN M = M_ + dM;
  if (!makeSymmetricPositiveDefinite(M)) return false;
  M_ = M;
  return true;
}

template <int N>
bool MasterFilter<N>::feedback(FeedbackPrior<N>& prior) const {
  prior.t_s = t_s_;
  prior.m = m_;
  prior.M = M_;
  prior.m_dynamic = m_;
  return allFiniteCoeffs(M_);  // positive definite: set(), predictTo(), inflate() and fuse() keep it so
}

template <int N>
bool MasterFilter<N>::fuse(const FeedbackPrior<N>& prior, const LocalContribution<N>* contributions, int n,
                           const MotionModel& model) {
  if (n < 1) return true;
  // Eq 21 with P_i^-1 = M^-1 + Y_i and P_i^-1 x_i = P_i^-1 m + y_i:
  //   P^-1 = sum P_i^-1 - (n-1) M^-1 = M^-1 + sum Y_i,   x = P (sum P_i^-1 x_i - (n-1) M^-1 m) = m + P sum y_i,
  // solved as eq 19/20 with the summed increments (posterior(), without M^-1).
  MatrixN Y = *contributions[0].Y;
  VectorN y = *contributions[0].y;
  for (int i = 1; i < n; ++i) Y += *contributions[i].Y, y += *contributions[i].y;
  VectorN dx;
  MatrixN P;
  double unused = 0.0;
  if (!posterior<N>(prior.M, Y, y, dx, unused, &P)) return false;
  P = (0.5 * (P + P.transpose())).eval();
  x_dyn_ = prior.m;
  x_dyn_ += dx;
  model.normalize(x_dyn_);
  if (!allFiniteCoeffs(x_dyn_)) return false;
  m_ = x_dyn_;
  M_ = P;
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
