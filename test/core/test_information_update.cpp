// The measurement update of the local filters (information_update.h) against the textbook formulas: the gate
// statistic r^T (H M H^T + R)^-1 r, the information increments, the local posterior of eq 19/20 against the
// Kalman-gain form, and the local-vs-master statistic on the observed states.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <limits>
#include <random>

#include "dkff_localization/core/consistency_monitor.h"
#include "dkff_localization/core/information_update.h"

namespace dkff_localization {
namespace core {
namespace {

Matrix randomSpd(std::mt19937& rng, int n) {
  std::normal_distribution<double> g(0.0, 1.0);
  Matrix A(n, n);
  for (int i = 0; i < n * n; ++i) A.data()[i] = g(rng);
  return A * A.transpose() + 0.1 * Matrix::Identity(n, n);
}

// A d x n Jacobian whose non-zero columns are a random subset (like a camera point's 5 of 13).
Matrix randomSparseJacobian(std::mt19937& rng, int d, int n) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::bernoulli_distribution used(0.4);
  Matrix H = Matrix::Zero(d, n);
  for (int c = 0; c < n; ++c) {
    if (!used(rng)) continue;
    for (int r = 0; r < d; ++r) H(r, c) = g(rng);
  }
  H(0, 0) = 1.0;  // at least one column
  return H;
}

template <int N>
void checkAgainstDenseFormulas(int n) {
  using MatrixN = Eigen::Matrix<double, N, N>;
  using VectorN = Eigen::Matrix<double, N, 1>;
  std::mt19937 rng(11 + n);
  std::normal_distribution<double> g(0.0, 1.0);
  int sparse_checked = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const int d = 1 + trial % GatheredMeasurement<N>::kMaxDim;
    const Matrix H = randomSparseJacobian(rng, d, n);
    const Matrix R = randomSpd(rng, d);
    Vector r(d);
    for (int i = 0; i < d; ++i) r(i) = g(rng);
    const MatrixN M = randomSpd(rng, n);
    VectorN dx(n);
    for (int i = 0; i < n; ++i) dx(i) = g(rng);

    GatheredMeasurement<N> w;
    ASSERT_TRUE(w.prepare(H, R, r));
    double d2 = -1.0;
    ASSERT_TRUE(w.nis(M, d2));
    const Matrix S = H * Matrix(M) * H.transpose() + R;
    EXPECT_NEAR(d2, r.dot(S.llt().solve(r)), 1e-8 * (1.0 + d2));

    MatrixN Y = MatrixN::Zero(n, n);
    VectorN y = VectorN::Zero(n);
    double rr = 0.0;
    w.accumulate(dx, Y, y, rr);
    const Matrix Rinv = R.inverse();
    EXPECT_NEAR((Matrix(Y) - H.transpose() * Rinv * H).norm(), 0.0, 1e-8 * (1.0 + Y.norm()));
    EXPECT_EQ((Y - Y.transpose()).norm(), 0.0);  // exactly symmetric: the master's Cholesky reads one half
    EXPECT_NEAR((Vector(y) - H.transpose() * Rinv * (r + H * Vector(dx))).norm(), 0.0,
                1e-8 * (1.0 + y.norm()));
    EXPECT_NEAR(rr, r.dot(Rinv * r), 1e-8 * (1.0 + rr));

    // H by its non-zero columns (a model's evaluateSparse) gives the same gate and information.
    SparseJacobian J;
    for (int c = 0; c < n && d <= SparseJacobian::kMaxRows; ++c) {
      if (H.col(c).isZero(0.0) || J.k == SparseJacobian::kMaxColumns) continue;
      J.cols[J.k] = c;
      for (int a = 0; a < d; ++a) J.values[J.k][a] = H(a, c);
      ++J.k;
    }
    Matrix H_sparse;
    J.toDense(d, n, H_sparse);
    if (d <= SparseJacobian::kMaxRows && H_sparse == H) {
      GatheredMeasurement<N> s;
      ASSERT_TRUE(s.prepare(J, n, R, r));
      double d2_sparse = -1.0;
      ASSERT_TRUE(s.nis(M, d2_sparse));
      EXPECT_NEAR(d2_sparse, d2, 1e-12 * (1.0 + d2));
      MatrixN Y_sparse = MatrixN::Zero(n, n);
      VectorN y_sparse = VectorN::Zero(n);
      double rr_sparse = 0.0;
      s.accumulate(dx, Y_sparse, y_sparse, rr_sparse);
      EXPECT_NEAR((Y_sparse - Y).norm(), 0.0, 1e-12 * (1.0 + Y.norm()));
      EXPECT_NEAR((y_sparse - y).norm(), 0.0, 1e-12 * (1.0 + y.norm()));
      ++sparse_checked;
    }

    // Eq 19/20 at the prior (dx = 0) against the Kalman-gain form x_i - m = M H^T S^-1 r, and the NIS by
    // Woodbury, r^T R^-1 r - y^T P_i y = r^T S^-1 r.
    Y.setZero(n, n), y.setZero(n), rr = 0.0;
    w.accumulate(VectorN::Zero(n), Y, y, rr);
    VectorN post(n);
    double q = 0.0;
    ASSERT_TRUE(posterior<N>(M, Y, y, post, q));
    const Vector gain_form = Matrix(M) * H.transpose() * S.llt().solve(r);
    EXPECT_NEAR((Vector(post) - gain_form).norm(), 0.0, 1e-7 * (1.0 + gain_form.norm()));
    EXPECT_NEAR(rr - q, d2, 1e-7 * (1.0 + d2));
    // Over every state (the master, eq 21): P = (M^-1 + Y)^-1 and the same dx and y^T P y.
    MatrixN P(n, n);
    VectorN post_all(n);
    double q_all = 0.0;
    ASSERT_TRUE(posterior<N>(M, Y, y, post_all, q_all, &P));
    const Matrix P_explicit = (Matrix(M).inverse() + Matrix(Y)).inverse();
    EXPECT_NEAR((Matrix(P) - P_explicit).norm(), 0.0, 1e-8 * (1.0 + P_explicit.norm()));
    EXPECT_NEAR((post_all - post).norm(), 0.0, 1e-8 * (1.0 + post.norm()));
    EXPECT_NEAR(q_all, q, 1e-8 * (1.0 + q));

    // The local-vs-master statistic on the observed states equals the one on the full state.
    int dof = -1, dof_full = -2;
    const double T = observedLocalMasterStatistic<N>(Y, y, M, dof);
    const double T_full = localMasterStatistic(Matrix(Y), Vector(y), Matrix(M), dof_full);
    EXPECT_NEAR(T, T_full, 1e-7 * (1.0 + T_full));
    EXPECT_EQ(dof, dof_full);
  }
  EXPECT_GT(sparse_checked, 5);
}

TEST(GatheredMeasurement, MatchesDenseFormulas13) { checkAgainstDenseFormulas<13>(13); }
TEST(GatheredMeasurement, MatchesDenseFormulas7) { checkAgainstDenseFormulas<7>(7); }
TEST(GatheredMeasurement, MatchesDenseFormulasDynamic) { checkAgainstDenseFormulas<Eigen::Dynamic>(9); }

TEST(GatheredMeasurement, KnownGateValue) {
  Matrix H = Matrix::Zero(2, 7);
  H(0, 0) = 1.0, H(1, 1) = 1.0;
  Matrix R(2, 2);
  R << 3.0, 0.0, 0.0, 0.5;
  Vector r(2);
  r << 2.0, 3.0;
  Eigen::Matrix<double, 7, 7> M = Eigen::Matrix<double, 7, 7>::Identity();
  M(1, 1) = 0.5;
  GatheredMeasurement<7> w;
  ASSERT_TRUE(w.prepare(H, R, r));
  double d2 = -1.0;
  ASSERT_TRUE(w.nis(M, d2));
  EXPECT_NEAR(d2, 4.0 / 4.0 + 9.0 / 1.0, 1e-14);  // S = diag(1 + 3, 0.5 + 0.5)
}

TEST(GatheredMeasurement, RejectsBadNoiseNonFiniteValuesAndSizes) {
  GatheredMeasurement<7> w;
  Matrix H = Matrix::Zero(2, 7);
  H(0, 0) = 1.0, H(1, 1) = 1.0;
  const Vector r = Vector::Ones(2);
  EXPECT_TRUE(w.prepare(H, Matrix::Identity(2, 2), r));
  EXPECT_FALSE(w.prepare(H, -Matrix::Identity(2, 2), r));  // R not positive definite
  Matrix R_indefinite(2, 2);
  R_indefinite << 1.0, 2.0, 2.0, 1.0;
  EXPECT_FALSE(w.prepare(H, R_indefinite, r));
  Matrix R_nan = Matrix::Identity(2, 2);
  R_nan(1, 1) = std::nan("");
  EXPECT_FALSE(w.prepare(H, R_nan, r));
  Matrix H_nan = H;
  H_nan(1, 4) = std::nan("");
  EXPECT_FALSE(w.prepare(H_nan, Matrix::Identity(2, 2), r));
  Vector r_inf = r;
  r_inf(1) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(w.prepare(H, Matrix::Identity(2, 2), r_inf));
  EXPECT_FALSE(w.prepare(H, Matrix::Identity(3, 3), r));           // sizes
  EXPECT_FALSE(w.prepare(Matrix::Zero(2, 6), Matrix::Identity(2, 2), r));  // not the state size
  EXPECT_FALSE(w.prepare(Matrix::Zero(7, 7), Matrix::Identity(7, 7), Vector::Ones(7)));  // d > kMaxDim
}

TEST(LocalPosterior, NoInformationGivesThePrior) {
  const Eigen::Matrix<double, 7, 7> Y = Eigen::Matrix<double, 7, 7>::Zero();
  const Eigen::Matrix<double, 7, 1> y = Eigen::Matrix<double, 7, 1>::Zero();
  const Eigen::Matrix<double, 7, 7> M = Eigen::Matrix<double, 7, 7>::Identity();
  double q = 1.0;
  Eigen::Matrix<double, 7, 1> dx = Eigen::Matrix<double, 7, 1>::Ones();
  ASSERT_TRUE(posterior<7>(M, Y, y, dx, q));
  EXPECT_EQ(q, 0.0);
  EXPECT_EQ(dx.norm(), 0.0);
  int dof = -1;
  EXPECT_EQ(observedLocalMasterStatistic<7>(Y, y, M, dof), 0.0);
  EXPECT_EQ(dof, 0);
}

}  // namespace
}  // namespace core
}  // namespace dkff_localization
