// The master filter of the DKFF (paper eq 21, generalized to n local filters): holds the fused estimate (m,
// M), predicts it with the motion model to the next epoch, feeds it back as the prior of every local filter,
// and fuses the local posteriors of the n contributing filters,
//   P^-1 = sum_i P_i^-1 - (n-1) M^-1,   x = P (sum_i P_i^-1 x_i - (n-1) M^-1 m),
// computed in the equivalent form P^-1 = M^-1 + sum_i Y_i, x = m + P sum_i y_i (posterior(), without M^-1).
#pragma once

#include <Eigen/Cholesky>
#include <vector>

#include "dkff_localization/core/local_filter.h"
#include "dkff_localization/core/motion_model.h"

namespace dkff_localization {
namespace core {

template <int N>
class MasterFilter {
 public:
  using VectorN = Eigen::Matrix<double, N, 1>;
  using MatrixN = Eigen::Matrix<double, N, N>;

  explicit MasterFilter(int state_size);

  /// Sets the estimate; P is symmetrized and repaired to be positive definite. False (nothing set) when x or
  /// P have the wrong size or non-finite entries.
  bool set(double t_s, const Vector& x, const Matrix& P);
  /// Predicts (m, M) to t_s >= time() with the motion model (no-op for t_s <= time()).
  void predictTo(double t_s, const MotionModel& model);
  /// M += dM (kept symmetric positive definite). False when the result is not finite.
  bool inflate(const MatrixN& dM);
  /// Fills the feedback prior of the current epoch. False if M is not finite.
  bool feedback(FeedbackPrior<N>& prior) const;
  /// Eq 21 over the contributions of the n contributing filters (n >= 1). False (estimate unchanged) if M is
  /// not positive definite or the result is not finite.
  bool fuse(const FeedbackPrior<N>& prior, const LocalContribution<N>* contributions, int n,
            const MotionModel& model);

  double time() const { return t_s_; }
  const VectorN& m() const { return m_; }
  const MatrixN& M() const { return M_; }

 private:
  int n_;
  double t_s_ = 0.0;
  VectorN m_;
  MatrixN M_;
  Vector x_dyn_;
  Matrix F_dyn_, Q_dyn_;
  struct Coupling {  // a non-zero F(i, k) = f of the last prediction
    int i, k;
    double f;
  };
  std::vector<Coupling> nonzero_;
};

/// Symmetrizes A and, if its Cholesky factorization fails or it has non-positive eigenvalues, clamps its
/// eigenvalues to at least min_eigenvalue. Returns false when A holds non-finite values.
template <typename MatrixType>
bool makeSymmetricPositiveDefinite(MatrixType& A, double min_eigenvalue = 1e-12);

}  // namespace core
}  // namespace dkff_localization
