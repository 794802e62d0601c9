// The measurement update of the local filters (information_update.h): eq 19/20 on Eigen types with Eigen's
// LLT. The products are small (d <= 6 rows, a few columns): lazyProduct evaluates them coefficient-wise, not
// through Eigen's blocked matrix-matrix kernel, with compile-time sizes where small (withStaticSizes).
#include "dkff_localization/core/information_update.h"

#include <cmath>
#include <type_traits>

#include "dkff_localization/core/consistency_monitor.h"

namespace dkff_localization {
namespace core {

namespace {

// D x D matrices and D-vectors; D = Eigen::Dynamic: at most kMaxMeasurementDimension.
constexpr int maxDim(int D) { return D == Eigen::Dynamic ? kMaxMeasurementDimension : D; }
template <int D>
using SmallMatrix = Eigen::Matrix<double, D, D, Eigen::ColMajor, maxDim(D), maxDim(D)>;
template <int D>
using SmallVector = Eigen::Matrix<double, D, 1, Eigen::ColMajor, maxDim(D), 1>;

template <int V>
using Int = std::integral_constant<int, V>;

// f(D, K) with D = d and K = k as std::integral_constant for d = 2, 3 and k <= kMaxStaticColumns, both
// Eigen::Dynamic otherwise.
template <int N, int D, int K = 1, typename F>
auto withColumns(Eigen::Index k, const F& f) {
  if constexpr (K > GatheredMeasurement<N>::kMaxStaticColumns) {
    return f(Int<Eigen::Dynamic>(), Int<Eigen::Dynamic>());
  } else {
    if (k == K) return f(Int<D>(), Int<K>());
    return withColumns<N, D, K + 1>(k, f);
  }
}
template <int N, typename F>
auto withStaticSizes(Eigen::Index d, Eigen::Index k, const F& f) {
  if (d == 2) return withColumns<N, 2>(k, f);
  if (d == 3) return withColumns<N, 3>(k, f);
  return f(Int<Eigen::Dynamic>(), Int<Eigen::Dynamic>());
}

}  // namespace

template <int N>
bool GatheredMeasurement<N>::prepare(const Matrix& H, const ConstMatrixRef& R, const Vector& r) {
  const Eigen::Index d = H.rows(), n = H.cols();
  c_.resize(0);
  if (d < 1 || d > kMaxDim || (N != Eigen::Dynamic && n != N)) return false;
  Eigen::Index k = 0;
  c_.resize(n), W_.resize(d, n);
  for (Eigen::Index col = 0; col < n; ++col) {
    if (H.col(col).isZero(0.0)) continue;  // a NaN counts as non-zero
    c_(k) = static_cast<int>(col), W_.col(k++) = H.col(col);
  }
  c_.conservativeResize(k), W_.conservativeResize(d, k);
  return withStaticSizes<N>(d, k, [&](auto D, auto K) { return this->template whiten<decltype(D)::value, decltype(K)::value>(R, r); });
}

template <int N>
bool GatheredMeasurement<N>::prepare(const SparseJacobian& H, int n, const ConstMatrixRef& R,
                                     const Vector& r) {
  const int d = static_cast<int>(r.size()), k = H.k;
  c_.resize(0);
  if (d < 1 || d > SparseJacobian::kMaxRows || (N != Eigen::Dynamic && n != N) || k < 0 || k > n ||
      k > SparseJacobian::kMaxColumns) {
    return false;
  }
  c_.resize(k), W_.resize(d, k);
  for (int j = 0; j < k; ++j) {
    if (H.cols[j] < 0 || H.cols[j] >= n) return c_.resize(0), false;
    c_(j) = H.cols[j];
    for (int a = 0; a < d; ++a) W_(a, j) = H.values[j][a];
  }
  return withStaticSizes<N>(d, k, [&](auto D, auto K) { return this->template whiten<decltype(D)::value, decltype(K)::value>(R, r); });
}

template <int N>
template <int D, int K>
bool GatheredMeasurement<N>::whiten(const ConstMatrixRef& R, const Vector& r) {
  const Eigen::Index d = W_.rows();
  if (R.rows() != d || R.cols() != d || r.size() != d) return false;
  const Eigen::LLT<SmallMatrix<D>> noise(0.5 * (R + R.transpose()));  // R = L L^T
  if (noise.info() != Eigen::Success) return false;
  // Solved column by column into D-vectors (Eigen unrolls a triangular solve of a vector, not of a matrix).
  const auto L = noise.matrixL();
  Block<D, K> W = W_;
  for (Eigen::Index j = 0; j < W.cols(); ++j) W.col(j) = L.solve(SmallVector<D>(W.col(j)));
  const SmallVector<D> w = L.solve(SmallVector<D>(r));
  W_ = W, w_ = w;
  return allFiniteCoeffs(W) && allFiniteCoeffs(w);  // also rejects a non-finite R (its factor is not finite)
}

template <int N>
bool GatheredMeasurement<N>::nis(const MatrixN& M, double& d2) const {
  return withStaticSizes<N>(w_.size(), c_.size(),
                            [&](auto D, auto K) { return this->template nisDK<decltype(D)::value, decltype(K)::value>(M, d2); });
}

template <int N>
template <int D, int K>
bool GatheredMeasurement<N>::nisDK(const MatrixN& M, double& d2) const {
  // S = H M H^T + R in whitened form: L^-1 S L^-T = W M_cc W^T + I, and r^T S^-1 r = w^T (L^-1 S L^-T)^-1 w.
  const Indices<K> c = c_;
  const Block<D, K> W = W_;
  const Block<K, K> M_cc = M(c, c);
  const Block<D, K> WM = W.lazyProduct(M_cc);
  const SmallMatrix<D> S_w = SmallMatrix<D>::Identity(W.rows(), W.rows()) + WM.lazyProduct(W.transpose());
  const Eigen::LLT<SmallMatrix<D>> S_llt(S_w);
  if (S_llt.info() != Eigen::Success) return false;
  const double value = S_llt.matrixL().solve(SmallVector<D>(w_)).squaredNorm();
  if (!std::isfinite(value)) return false;
  d2 = value;
  return true;
}

template <int N>
void GatheredMeasurement<N>::accumulate(const VectorN& dx, MatrixN& Y, VectorN& y, double& r_Rinv_r) const {
  withStaticSizes<N>(w_.size(), c_.size(), [&](auto D, auto K) {
    return this->template accumulateDK<decltype(D)::value, decltype(K)::value>(dx, Y, y, r_Rinv_r), true;
  });
}

template <int N>
template <int D, int K>
void GatheredMeasurement<N>::accumulateDK(const VectorN& dx, MatrixN& Y, VectorN& y, double& r_Rinv_r) const {
  const Indices<K> c = c_;
  const Block<D, K> W = W_;
  r_Rinv_r += w_.squaredNorm();
  const SmallVector<D> w_lin = w_ + W.lazyProduct(dx(c));  // L^-1 (r + H dx)
  Y(c, c) += W.transpose().lazyProduct(W);
  y(c) += W.transpose().lazyProduct(w_lin);
}

namespace {

// posterior() on the blocks of the states c; dx = M(:, c) u.
template <typename MatrixC, typename VectorC>
bool posteriorOn(const MatrixC& M_cc, const MatrixC& Y_cc, const VectorC& y_c, VectorC& u, double& y_P_y,
                 MatrixC* P) {
  const Eigen::LLT<MatrixC> prior(M_cc);  // M_cc = L L^T
  if (prior.info() != Eigen::Success) return false;
  const MatrixC L = prior.matrixL();
  MatrixC A = L.transpose().lazyProduct(Y_cc.lazyProduct(L));
  A.diagonal().array() += 1.0;
  const Eigen::LLT<MatrixC> gain(A);  // A = L_A L_A^T
  if (gain.info() != Eigen::Success) return false;
  const VectorC z = gain.matrixL().solve(L.transpose().lazyProduct(y_c));  // L_A^-1 L^T y_c
  y_P_y = z.squaredNorm();
  u = prior.matrixU().solve(gain.matrixU().solve(z));  // (I + Y_cc M_cc)^-1 y_c
  if (P != nullptr) {
    const MatrixC K = gain.matrixL().solve(L.transpose());  // P = L A^-1 L^T = K^T K
    *P = K.transpose().lazyProduct(K);
  }
  return allFiniteCoeffs(u) && std::isfinite(y_P_y) && (P == nullptr || allFiniteCoeffs(*P));
}

// The states where the information matrix Y is positive (the others' rows and columns of Y vanish).
template <int N>
using Observed = Eigen::Matrix<int, Eigen::Dynamic, 1, Eigen::ColMajor, N, 1>;
template <int N>
Observed<N> observedStates(const Eigen::Matrix<double, N, N>& Y) {
  Observed<N> c(Y.rows());
  Eigen::Index k = 0;
  for (Eigen::Index i = 0; i < Y.rows(); ++i) {
    if (Y(i, i) > 0.0) c(k++) = static_cast<int>(i);
  }
  c.conservativeResize(k);
  return c;
}

template <int N>
using MatrixC = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, N, N>;
template <int N>
using VectorC = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, N, 1>;

}  // namespace

template <int N>
bool posterior(const Eigen::Matrix<double, N, N>& M, const Eigen::Matrix<double, N, N>& Y,
               const Eigen::Matrix<double, N, 1>& y, Eigen::Matrix<double, N, 1>& dx, double& y_P_y,
               Eigen::Matrix<double, N, N>* P) {
  if (P != nullptr) {  // every state (the master): fixed sizes
    Eigen::Matrix<double, N, 1> u;
    if (!posteriorOn(M, Y, y, u, y_P_y, P)) return false;
    dx = M.lazyProduct(u);
    return allFiniteCoeffs(dx);
  }
  const auto c = observedStates(Y);
  const MatrixC<N> M_cc = M(c, c), Y_cc = Y(c, c);
  const VectorC<N> y_c = y(c);
  VectorC<N> u;
  if (!posteriorOn<MatrixC<N>, VectorC<N>>(M_cc, Y_cc, y_c, u, y_P_y, nullptr)) return false;
  dx = M(Eigen::all, c).lazyProduct(u);
  return allFiniteCoeffs(dx);
}

template <int N>
double observedLocalMasterStatistic(const Eigen::Matrix<double, N, N>& Y,
                                    const Eigen::Matrix<double, N, 1>& y,
                                    const Eigen::Matrix<double, N, N>& M, int& dof) {
  const auto c = observedStates(Y);
  const MatrixC<N> Y_cc = Y(c, c), M_cc = M(c, c);
  const VectorC<N> y_c = y(c);
  return localMasterStatistic(Y_cc, y_c, M_cc, dof);
}

#define DKFF_INSTANTIATE(N)                                                                                  \
  template class GatheredMeasurement<N>;                                                                     \
  template bool posterior<N>(const Eigen::Matrix<double, N, N>&, const Eigen::Matrix<double, N, N>&,         \
                             const Eigen::Matrix<double, N, 1>&, Eigen::Matrix<double, N, 1>&, double&,       \
                             Eigen::Matrix<double, N, N>*);                                                   \
  template double observedLocalMasterStatistic<N>(const Eigen::Matrix<double, N, N>&,                        \
                                                  const Eigen::Matrix<double, N, 1>&,                        \
                                                  const Eigen::Matrix<double, N, N>&, int&);
DKFF_INSTANTIATE(13)
DKFF_INSTANTIATE(7)
DKFF_INSTANTIATE(Eigen::Dynamic)
#undef DKFF_INSTANTIATE

}  // namespace core
}  // namespace dkff_localization
