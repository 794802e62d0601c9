// The stack-only measurement algebra of the local filters (information_update.h, small_cholesky.h) against
// the dense textbook formulas: gate statistic, information increments, local posterior on the observed
// states, and the small Cholesky routines.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <random>

#include "dkff_localization/core/information_update.h"
#include "dkff_localization/core/small_cholesky.h"

namespace dkff_localization {
namespace core {
namespace {

template <int N>
Eigen::Matrix<double, N, N> randomSpd(std::mt19937& rng, int n) {
  std::normal_distribution<double> g(0.0, 1.0);
  Matrix A(n, n);
  for (int i = 0; i < n * n; ++i) A.data()[i] = g(rng);
  Matrix S = A * A.transpose() + 0.1 * Matrix::Identity(n, n);
  return S;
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

TEST(SmallCholesky, FactorSolveAndInverseMatchEigen) {
  std::mt19937 rng(3);
  for (int n : {1, 2, 3, 4, 5, 7, 8, 13}) {  // odd and even sizes: the inverse runs in packets of two
    const Matrix A = randomSpd<Eigen::Dynamic>(rng, n);
    Matrix L = A;
    ASSERT_TRUE(small::choleskyInPlace(L.data(), n));
    const Matrix L_eigen = A.llt().matrixL();
    EXPECT_NEAR((L.triangularView<Eigen::Lower>().toDenseMatrix() - L_eigen).norm(), 0.0, 1e-12);
    Vector b = Vector::LinSpaced(n, -1.0, 2.0), x = b;
    small::solveCholesky(L.data(), n, x.data());
    EXPECT_NEAR((A * x - b).norm(), 0.0, 1e-9);
    Matrix inv(n, n), work(n, n);
    small::inverseFromCholesky(L.data(), n, inv.data(), work.data());
    EXPECT_NEAR((A * inv - Matrix::Identity(n, n)).norm(), 0.0, 1e-9);
    EXPECT_EQ((inv - inv.transpose()).norm(), 0.0);
  }
  Eigen::Matrix<double, 13, 13> A13 = randomSpd<13>(rng, 13), L13 = A13;
  ASSERT_TRUE(small::choleskyInPlace<13>(L13.data(), 13));
  const Eigen::Matrix<double, 13, 13> L13_eigen = A13.llt().matrixL();
  EXPECT_NEAR((L13.triangularView<Eigen::Lower>().toDenseMatrix() - L13_eigen).norm(), 0.0, 1e-12);
  Eigen::Matrix<double, 13, 13> inv13, work13;
  small::inverseFromCholesky<13>(L13.data(), 13, inv13.data(), work13.data());
  EXPECT_NEAR((A13 * inv13 - Eigen::Matrix<double, 13, 13>::Identity()).norm(), 0.0, 1e-9);
  EXPECT_EQ((inv13 - inv13.transpose()).norm(), 0.0);
}

TEST(SmallCholesky, RejectsIndefiniteAndNonFinite) {
  Eigen::Matrix2d A;
  A << 1.0, 2.0, 2.0, 1.0;  // eigenvalues 3 and -1
  EXPECT_FALSE(small::choleskyInPlace(A.data(), 2));
  A << 1.0, 0.0, 0.0, std::nan("");
  EXPECT_FALSE(small::choleskyInPlace(A.data(), 2));
  A << 0.0, 0.0, 0.0, 1.0;
  EXPECT_FALSE(small::choleskyInPlace(A.data(), 2));
}

template <int N>
void checkGatheredAgainstDense(int n) {
  using MatrixN = Eigen::Matrix<double, N, N>;
  using VectorN = Eigen::Matrix<double, N, 1>;
  std::mt19937 rng(11 + n);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const int d = 1 + trial % GatheredMeasurement<N>::kMaxDim;
    const Matrix H = randomSparseJacobian(rng, d, n);
    const Matrix R = randomSpd<Eigen::Dynamic>(rng, d);
    Vector r(d);
    for (int i = 0; i < d; ++i) r(i) = g(rng);
    const MatrixN M = randomSpd<N>(rng, n);
    VectorN dx(n);
    for (int i = 0; i < n; ++i) dx(i) = g(rng);

    GatheredMeasurement<N> w;
    ASSERT_TRUE(w.prepare(H, R, r));
    double d2 = -1.0;
    ASSERT_TRUE(w.mahalanobis(M, d2));
    const Matrix S = H * Matrix(M) * H.transpose() + R;
    EXPECT_NEAR(d2, r.dot(S.llt().solve(r)), 1e-8 * (1.0 + d2));

    MatrixN Y = MatrixN::Zero(n, n);
    VectorN y = VectorN::Zero(n);
    double rr = 0.0;
    w.accumulate(dx, Y, y, rr);
    EXPECT_EQ(Y.template triangularView<Eigen::StrictlyLower>().toDenseMatrix().norm(), 0.0);  // upper only
    symmetrizeFromUpper(Y);
    const Matrix Rinv = R.inverse();
    EXPECT_NEAR((Matrix(Y) - H.transpose() * Rinv * H).norm(), 0.0, 1e-8 * (1.0 + Y.norm()));
    EXPECT_NEAR((Vector(y) - H.transpose() * Rinv * (r + H * Vector(dx))).norm(), 0.0,
                1e-8 * (1.0 + y.norm()));
    EXPECT_NEAR(rr, r.dot(Rinv * r), 1e-8 * (1.0 + rr));

    // Local posterior on the observed states against the full solve of (M^-1 + Y) dx = y.
    double q = 0.0;
    VectorN post(n);
    ASSERT_TRUE(observedPosterior<N>(Y, y, M, true, q, post));
    const Matrix info = Matrix(M).inverse() + Matrix(Y);
    const Vector full = info.llt().solve(Vector(y));
    EXPECT_NEAR((Vector(post) - full).norm(), 0.0, 1e-7 * (1.0 + full.norm()));
    EXPECT_NEAR(q, Vector(y).dot(full), 1e-7 * (1.0 + std::abs(q)));

    // The local-vs-master statistic from the same factorization.
    double T = -1.0, q2 = 0.0;
    int dof = -1, dof_ref = -2;
    ASSERT_TRUE(observedPosterior<N>(Y, y, M, false, q2, post, &T, &dof));
    const double T_ref = observedLocalMasterStatistic<N>(Y, y, M, dof_ref);
    EXPECT_NEAR(T, T_ref, 1e-7 * (1.0 + T_ref));
    EXPECT_EQ(dof, dof_ref);
    EXPECT_EQ(q2, q);
  }
}

TEST(GatheredMeasurement, MatchesDenseFormulas13) { checkGatheredAgainstDense<13>(13); }
TEST(GatheredMeasurement, MatchesDenseFormulas7) { checkGatheredAgainstDense<7>(7); }
TEST(GatheredMeasurement, MatchesDenseFormulasDynamic) { checkGatheredAgainstDense<Eigen::Dynamic>(9); }

TEST(GatheredMeasurement, RejectsBadNoiseAndNonFiniteValues) {
  GatheredMeasurement<7> w;
  Matrix H = Matrix::Zero(2, 7);
  H(0, 0) = 1.0, H(1, 1) = 1.0;
  const Vector r = Vector::Ones(2);
  EXPECT_TRUE(w.prepare(H, Matrix::Identity(2, 2), r));
  EXPECT_FALSE(w.prepare(H, -Matrix::Identity(2, 2), r));  // R not positive definite
  Matrix H_nan = H;
  H_nan(1, 4) = std::nan("");
  EXPECT_FALSE(w.prepare(H_nan, Matrix::Identity(2, 2), r));
  Vector r_inf = r;
  r_inf(1) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(w.prepare(H, Matrix::Identity(2, 2), r_inf));
  EXPECT_FALSE(w.prepare(H, Matrix::Identity(3, 3), r));  // sizes
  EXPECT_FALSE(GatheredMeasurement<7>::supports(7, 7));
}

// H's non-zero columns as a SparseJacobian (false when it has too many).
bool toSparse(const Matrix& H, SparseJacobian& J) {
  J.k = 0;
  for (int c = 0; c < H.cols(); ++c) {
    if (H.col(c).isZero(0.0)) continue;
    if (J.k == SparseJacobian::kMaxColumns) return false;
    J.cols[J.k] = c;
    for (int a = 0; a < H.rows(); ++a) J.values[J.k][a] = H(a, c);
    ++J.k;
  }
  return true;
}

TEST(GatheredMeasurement, SparsePreparationMatchesTheDenseOne) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  const int n = 13;
  const Eigen::Matrix<double, 13, 13> M = randomSpd<13>(rng, n);
  int compared = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int d = 1 + trial % SparseJacobian::kMaxRows;
    const Matrix H = randomSparseJacobian(rng, d, n);
    const Matrix R = randomSpd<Eigen::Dynamic>(rng, d);
    Vector r(d);
    for (int i = 0; i < d; ++i) r(i) = g(rng);
    SparseJacobian J;
    if (!toSparse(H, J)) continue;
    GatheredMeasurement<13> dense, sparse;
    ASSERT_TRUE(dense.prepare(H, R, r));
    ASSERT_TRUE(sparse.prepareSparse(J, d, n, R, r.data()));
    double d2_dense = 0.0, d2_sparse = 0.0;
    ASSERT_TRUE(dense.mahalanobis(M, d2_dense) && sparse.mahalanobis(M, d2_sparse));
    EXPECT_EQ(d2_dense, d2_sparse);  // the same gathered values, the same arithmetic
    ++compared;
    if (J.k >= 2) {  // columns out of order, repeated or outside the state are rejected
      SparseJacobian bad = J;
      std::swap(bad.cols[0], bad.cols[1]);
      EXPECT_FALSE(sparse.prepareSparse(bad, d, n, R, r.data()));
      bad = J;
      bad.cols[1] = bad.cols[0];
      EXPECT_FALSE(sparse.prepareSparse(bad, d, n, R, r.data()));
    }
    SparseJacobian bad = J;
    bad.cols[bad.k - 1] = n;
    EXPECT_FALSE(sparse.prepareSparse(bad, d, n, R, r.data()));
    bad = J;
    bad.values[0][d - 1] = std::nan("");
    EXPECT_FALSE(sparse.prepareSparse(bad, d, n, R, r.data()));
  }
  EXPECT_GT(compared, 30);
}

TEST(ColumnBlock, RunsOfMeasurementsSumAsDirectAccumulation) {
  // Measurements on three column sets (one wider than a block takes), in runs and interleaved: the blocked
  // sums equal the direct ones, and the gate through the prior's factor on the run's columns equals the
  // direct gate.
  std::mt19937 rng(8);
  std::normal_distribution<double> g(0.0, 1.0);
  using MatrixN = Eigen::Matrix<double, 13, 13>;
  using VectorN = Eigen::Matrix<double, 13, 1>;
  const std::vector<std::vector<int>> sets = {{0, 1, 2, 6, 8}, {3, 4, 7}, {0, 1, 2, 3, 4, 5, 6, 7, 8, 10}};
  MatrixN Y_direct = MatrixN::Zero(), Y_block = MatrixN::Zero();
  VectorN y_direct = VectorN::Zero(), y_block = VectorN::Zero(), dx;
  for (int i = 0; i < 13; ++i) dx(i) = g(rng);
  double rr_direct = 0.0, rr_block = 0.0;
  ColumnBlock block;
  PriorFactor factor;
  const MatrixN M = randomSpd<13>(rng, 13);
  int factored = 0;
  for (int m = 0; m < 40; ++m) {
    const std::vector<int>& set = sets[(m / 4 + m % 3 / 2) % 3];
    const int d = 1 + m % 3;
    Matrix H = Matrix::Zero(d, 13);
    for (int c : set) {
      for (int a = 0; a < d; ++a) H(a, c) = g(rng);
    }
    const Matrix R = randomSpd<Eigen::Dynamic>(rng, d);
    Vector r(d);
    for (int i = 0; i < d; ++i) r(i) = g(rng);
    GatheredMeasurement<13> w;
    ASSERT_TRUE(w.prepare(H, R, r));
    w.accumulate(dx, Y_direct, y_direct, rr_direct);
    w.accumulate(dx, block, Y_block, y_block, rr_block);
    double d2_direct = -1.0, d2_factor = -2.0;
    ASSERT_TRUE(w.mahalanobis(M, d2_direct));
    ASSERT_TRUE(w.mahalanobis(M, factor, d2_factor));
    EXPECT_NEAR(d2_factor, d2_direct, 1e-10 * (1.0 + d2_direct));
    factored += factor.factored ? 1 : 0;
  }
  EXPECT_GT(factored, 10);
  block.flushInto(Y_block, y_block);
  EXPECT_EQ(block.k, 0);
  EXPECT_NEAR((Y_block - Y_direct).norm(), 0.0, 1e-10 * Y_direct.norm());
  EXPECT_NEAR((y_block - y_direct).norm(), 0.0, 1e-10 * y_direct.norm());
  EXPECT_NEAR(rr_block, rr_direct, 1e-12 * rr_direct);
  EXPECT_GT(Y_direct.norm(), 0.0);
}

TEST(ObservedPosterior, NoObservedStatesGivesZero) {
  const Eigen::Matrix<double, 7, 7> Y = Eigen::Matrix<double, 7, 7>::Zero();
  const Eigen::Matrix<double, 7, 1> y = Eigen::Matrix<double, 7, 1>::Zero();
  const Eigen::Matrix<double, 7, 7> M = Eigen::Matrix<double, 7, 7>::Identity();
  double q = 1.0;
  Eigen::Matrix<double, 7, 1> dx = Eigen::Matrix<double, 7, 1>::Ones();
  ASSERT_TRUE(observedPosterior<7>(Y, y, M, true, q, dx));
  EXPECT_EQ(q, 0.0);
  EXPECT_EQ(dx.norm(), 0.0);
}

}  // namespace
}  // namespace core
}  // namespace dkff_localization
