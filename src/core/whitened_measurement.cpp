// The stack-only measurement algebra of the fixed-size local filters (information_update.h): whitened
// measurements and the local posterior on the observed states.
#include <cmath>
#include <limits>

#include "dkff_localization/core/information_update.h"
#include "dkff_localization/core/small_cholesky.h"

namespace dkff_localization {
namespace core {

template <int N>
bool WhitenedMeasurement<N>::prepare(const Matrix& H, const Matrix& R, const Vector& r) {
  const int d = static_cast<int>(H.rows()), n = static_cast<int>(H.cols());
  k_ = 0;
  if (!supports(d, n) || R.rows() != d || R.cols() != d || r.size() != d) return false;
  d_ = d;
  switch (d) {
    case 1:
      return prepareFixed<1>(H, R, r);
    case 2:
      return prepareFixed<2>(H, R, r);
    case 3:
      return prepareFixed<3>(H, R, r);
    case 4:
      return prepareFixed<4>(H, R, r);
    case 5:
      return prepareFixed<5>(H, R, r);
    case 6:
      return prepareFixed<6>(H, R, r);
    default:
      return false;
  }
}

template <int N>
template <int D>
bool WhitenedMeasurement<N>::prepareFixed(const Matrix& H, const Matrix& R, const Vector& r) {
  const int n = static_cast<int>(H.cols());
  double L[D * D];
  for (int j = 0; j < D; ++j) {
    for (int i = j; i < D; ++i) L[j * D + i] = 0.5 * (R(i, j) + R(j, i));
  }
  if (!small::choleskyInPlace<D>(L, D)) return false;
  double inv_diag[D];  // one division per pivot instead of one per column and pivot
  for (int a = 0; a < D; ++a) inv_diag[a] = 1.0 / L[a * D + a];
  // A NaN or infinity anywhere in H or r reaches this sum through W or w.
  double check = 0.0;
  const double* Hd = H.data();
  int k = 0;
  for (int c = 0; c < n; ++c) {
    const double* hc = Hd + c * D;
    bool nonzero = false;
    for (int a = 0; a < D; ++a) nonzero = nonzero || hc[a] != 0.0;
    if (!nonzero) continue;
    double* wc = W_[k];
    for (int a = 0; a < D; ++a) {  // forward substitution L wc = hc
      double v = hc[a];
      for (int m = 0; m < a; ++m) v -= L[m * D + a] * wc[m];
      wc[a] = v * inv_diag[a];
      check += wc[a];
    }
    cols_[k++] = c;
  }
  k_ = k;
  double rr = 0.0;
  for (int a = 0; a < D; ++a) {
    double v = r(a);
    for (int m = 0; m < a; ++m) v -= L[m * D + a] * w_[m];
    w_[a] = v * inv_diag[a];
    rr += w_[a] * w_[a];
  }
  r_Rinv_r_ = rr;
  return std::isfinite(check + rr);
}

template <int N>
bool WhitenedMeasurement<N>::mahalanobis(const MatrixN& M, double& d2) const {
  switch (d_) {
    case 1:
      return mahalanobisD<1>(M, d2);
    case 2:
      return mahalanobisD<2>(M, d2);
    case 3:
      return mahalanobisD<3>(M, d2);
    case 4:
      return mahalanobisD<4>(M, d2);
    case 5:
      return mahalanobisD<5>(M, d2);
    case 6:
      return mahalanobisD<6>(M, d2);
    default:
      return false;
  }
}

// One case of the dispatch on k_ (K <= N: k never exceeds the state size).
#define DKFF_K_CASE(K, call)           \
  case K:                              \
    if constexpr (K <= N) return call; \
    break;

template <int N>
template <int D>
bool WhitenedMeasurement<N>::mahalanobisD(const MatrixN& M, double& d2) const {
  if constexpr (N != Eigen::Dynamic && D <= 3) {
    switch (k_) {
      DKFF_K_CASE(1, (mahalanobisFixed<D, 1>(M, d2)))
      DKFF_K_CASE(2, (mahalanobisFixed<D, 2>(M, d2)))
      DKFF_K_CASE(3, (mahalanobisFixed<D, 3>(M, d2)))
      DKFF_K_CASE(4, (mahalanobisFixed<D, 4>(M, d2)))
      DKFF_K_CASE(5, (mahalanobisFixed<D, 5>(M, d2)))
      DKFF_K_CASE(6, (mahalanobisFixed<D, 6>(M, d2)))
      DKFF_K_CASE(7, (mahalanobisFixed<D, 7>(M, d2)))
      DKFF_K_CASE(8, (mahalanobisFixed<D, 8>(M, d2)))
      default:
        break;
    }
  }
  return mahalanobisFixed<D, 0>(M, d2);
}

template <int N>
template <int D>
void WhitenedMeasurement<N>::accumulateD(const VectorN& dx, MatrixN& Y, VectorN& y) const {
  if constexpr (N != Eigen::Dynamic && D <= 3) {
    switch (k_) {
      DKFF_K_CASE(1, (accumulateFixed<D, 1>(dx, Y, y)))
      DKFF_K_CASE(2, (accumulateFixed<D, 2>(dx, Y, y)))
      DKFF_K_CASE(3, (accumulateFixed<D, 3>(dx, Y, y)))
      DKFF_K_CASE(4, (accumulateFixed<D, 4>(dx, Y, y)))
      DKFF_K_CASE(5, (accumulateFixed<D, 5>(dx, Y, y)))
      DKFF_K_CASE(6, (accumulateFixed<D, 6>(dx, Y, y)))
      DKFF_K_CASE(7, (accumulateFixed<D, 7>(dx, Y, y)))
      DKFF_K_CASE(8, (accumulateFixed<D, 8>(dx, Y, y)))
      default:
        break;
    }
  }
  return accumulateFixed<D, 0>(dx, Y, y);
}

template <int N>
template <int D, int K>
bool WhitenedMeasurement<N>::mahalanobisFixed(const MatrixN& M, double& d2) const {
  const int k = K > 0 ? K : k_;
  const int n = N != Eigen::Dynamic ? N : static_cast<int>(M.rows());
  const double* Md = M.data();
  double S[D * D];  // W M_cc W^T + I, lower triangle
  for (int b = 0; b < D; ++b) {
    for (int a = b; a < D; ++a) S[b * D + a] = a == b ? 1.0 : 0.0;
  }
  for (int j = 0; j < k; ++j) {
    double t[D];  // column j of W M_cc
    for (int a = 0; a < D; ++a) t[a] = 0.0;
    const double* Mj = Md + cols_[j] * n;
    for (int i = 0; i < k; ++i) {
      const double m = Mj[cols_[i]];
      for (int a = 0; a < D; ++a) t[a] += W_[i][a] * m;
    }
    for (int b = 0; b < D; ++b) {
      for (int a = b; a < D; ++a) S[b * D + a] += t[a] * W_[j][b];
    }
  }
  if (!small::choleskyInPlace<D>(S, D)) return false;
  double value = 0.0, v[D];
  for (int a = 0; a < D; ++a) {
    double x = w_[a];
    for (int m = 0; m < a; ++m) x -= S[m * D + a] * v[m];
    v[a] = x / S[a * D + a];
    value += v[a] * v[a];
  }
  if (!std::isfinite(value)) return false;
  d2 = value;
  return true;
}

template <int N>
void WhitenedMeasurement<N>::accumulate(const VectorN& dx, MatrixN& Y, VectorN& y, double& r_Rinv_r) const {
  r_Rinv_r += r_Rinv_r_;
  switch (d_) {
    case 1:
      return accumulateD<1>(dx, Y, y);
    case 2:
      return accumulateD<2>(dx, Y, y);
    case 3:
      return accumulateD<3>(dx, Y, y);
    case 4:
      return accumulateD<4>(dx, Y, y);
    case 5:
      return accumulateD<5>(dx, Y, y);
    case 6:
      return accumulateD<6>(dx, Y, y);
    default:
      return;
  }
}

template <int N>
template <int D, int K>
void WhitenedMeasurement<N>::accumulateFixed(const VectorN& dx, MatrixN& Y, VectorN& y) const {
  const int k = K > 0 ? K : k_;
  const int n = N != Eigen::Dynamic ? N : static_cast<int>(Y.rows());
  double* Yd = Y.data();
  double wt[D];  // w + W dx_c: the linearization point's innovation (iterated EKF)
  for (int a = 0; a < D; ++a) wt[a] = w_[a];
  for (int j = 0; j < k; ++j) {
    const double dxj = dx(cols_[j]);
    for (int a = 0; a < D; ++a) wt[a] += W_[j][a] * dxj;
  }
  for (int j = 0; j < k; ++j) {
    const double* Wj = W_[j];
    double vy = 0.0;
    for (int a = 0; a < D; ++a) vy += Wj[a] * wt[a];
    y(cols_[j]) += vy;
    double* Yj = Yd + cols_[j] * n;
    for (int i = 0; i <= j; ++i) {  // the upper triangle only (cols_ ascending), see accumulate()
      double v = 0.0;
      for (int a = 0; a < D; ++a) v += W_[i][a] * Wj[a];
      Yj[cols_[i]] += v;
    }
  }
}

#undef DKFF_K_CASE

template <int N>
bool observedPosterior(const Eigen::Matrix<double, N, N>& Y, const Eigen::Matrix<double, N, 1>& y,
                       const Eigen::Matrix<double, N, N>& M, bool want_dx, double& y_P_y,
                       Eigen::Matrix<double, N, 1>& dx, double* consistency, int* dof) {
  constexpr int kCap = WhitenedMeasurement<N>::kMaxCols;
  const int n = static_cast<int>(Y.rows());
  if (n > kCap) return false;
  int cols[kCap];
  int k = 0;
  for (int c = 0; c < n; ++c) {
    if (Y(c, c) > 0.0) cols[k++] = c;
  }
  double L[kCap * kCap], G[kCap * kCap], B[kCap * kCap], u[kCap];
  for (int j = 0; j < k; ++j) {
    for (int i = j; i < k; ++i) L[j * k + i] = M(cols[i], cols[j]);
  }
  if (!small::choleskyInPlace(L, k)) return false;
  // G = Y_cc L (L lower: column j has rows m >= j), then B = I + L^T G (lower triangle).
  for (int j = 0; j < k; ++j) {
    for (int i = 0; i < k; ++i) {
      double v = 0.0;
      for (int m = j; m < k; ++m) v += Y(cols[i], cols[m]) * L[j * k + m];
      G[j * k + i] = v;
    }
  }
  for (int j = 0; j < k; ++j) {
    for (int i = j; i < k; ++i) {
      double v = i == j ? 1.0 : 0.0;
      for (int m = i; m < k; ++m) v += L[i * k + m] * G[j * k + m];
      B[j * k + i] = v;
    }
  }
  if (consistency != nullptr && dof != nullptr) {
    // The local-vs-master statistic y_c^T (Y_cc + G G^T)^+ y_c (consistency_monitor.h), symmetric by
    // construction.
    double A[kCap * kCap], x[kCap];
    bool finite = true;
    for (int j = 0; j < k; ++j) {
      x[j] = y(cols[j]);
      finite = finite && std::isfinite(x[j]);
      for (int i = j; i < k; ++i) {
        double v = 0.5 * (Y(cols[i], cols[j]) + Y(cols[j], cols[i]));
        for (int m = 0; m < k; ++m) v += G[m * k + i] * G[m * k + j];
        finite = finite && std::isfinite(v);
        A[j * k + i] = A[i * k + j] = v;
      }
    }
    if (finite) {
      *consistency = small::pivotedQuadratic(A, x, k, 1e-10, *dof);
    } else {
      *consistency = std::numeric_limits<double>::quiet_NaN(), *dof = 0;
    }
  }
  if (!small::choleskyInPlace(B, k)) return false;
  for (int i = 0; i < k; ++i) {  // u = L^T y_c
    double v = 0.0;
    for (int m = i; m < k; ++m) v += L[i * k + m] * y(cols[m]);
    u[i] = v;
  }
  double t[kCap];
  for (int i = 0; i < k; ++i) t[i] = u[i];
  small::solveCholesky(B, k, t);  // t = B^-1 u
  double q = 0.0;
  for (int i = 0; i < k; ++i) q += u[i] * t[i];
  if (!std::isfinite(q)) return false;
  y_P_y = q;
  if (want_dx) {
    small::solveLowerTransposed(L, k, t);  // L^-T B^-1 u
    dx.setZero(n);
    for (int j = 0; j < k; ++j) dx += M.col(cols[j]) * t[j];
    if (!dx.allFinite()) return false;
  }
  return true;
}

template class WhitenedMeasurement<13>;
template class WhitenedMeasurement<7>;
template class WhitenedMeasurement<Eigen::Dynamic>;
#define DKFF_INSTANTIATE(N)                                                                                  \
  template bool observedPosterior<N>(const Eigen::Matrix<double, N, N>&, const Eigen::Matrix<double, N, 1>&, \
                                     const Eigen::Matrix<double, N, N>&, bool, double&,                      \
                                     Eigen::Matrix<double, N, 1>&, double*, int*);
DKFF_INSTANTIATE(13)
DKFF_INSTANTIATE(7)
DKFF_INSTANTIATE(Eigen::Dynamic)
#undef DKFF_INSTANTIATE

}  // namespace core
}  // namespace dkff_localization
