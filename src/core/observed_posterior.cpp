// The local posterior of eq 19/20 on the states a local filter observes (observedPosterior,
// information_update.h), on dense gathered blocks with the number k of observed states a compile-time
// constant where it is small (a local filter observes 1-6 of 13 states), so that the k x k loops unroll.
#include <cmath>
#include <limits>

#include "dkff_localization/core/information_update.h"
#include "dkff_localization/core/small_cholesky.h"

namespace dkff_localization {
namespace core {

namespace {

constexpr int kMaxUnrolledK = 8;

// Blocks are column-major k x k arrays (element (i, j) at j * k + i). K > 0: k = K; K = 0: k = k_rt.
template <int N, int K>
bool posteriorOnColumns(const Eigen::Matrix<double, N, N>& Y, const Eigen::Matrix<double, N, 1>& y,
                        const Eigen::Matrix<double, N, N>& M, const int* cols, int k_rt, bool want_dx,
                        double& y_P_y, Eigen::Matrix<double, N, 1>& dx, double* consistency, int* dof) {
  constexpr int kCap = GatheredMeasurement<N>::kMaxCols;
  constexpr int kFixed = K > 0 ? K : -1;
  const int k = K > 0 ? K : k_rt;
  double Yc[kCap * kCap], L[kCap * kCap], G[kCap * kCap], B[kCap * kCap], yc[kCap];
  for (int j = 0; j < k; ++j) {  // one gather of Y_cc, M_cc (lower triangle) and y_c
    yc[j] = y(cols[j]);
    for (int i = 0; i < k; ++i) Yc[j * k + i] = Y(cols[i], cols[j]);
    for (int i = j; i < k; ++i) L[j * k + i] = M(cols[i], cols[j]);
  }
  if (!small::choleskyInPlace<kFixed>(L, k)) return false;  // M_cc = L L^T
  // G = Y_cc L (L lower: column j has rows m >= j), then B = I + L^T G (lower triangle).
  for (int j = 0; j < k; ++j) {
    for (int i = 0; i < k; ++i) {
      double v = 0.0;
      for (int m = j; m < k; ++m) v += Yc[m * k + i] * L[j * k + m];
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
      x[j] = yc[j];
      finite = finite && std::isfinite(x[j]);
      for (int i = j; i < k; ++i) {
        double v = 0.5 * (Yc[j * k + i] + Yc[i * k + j]);
        for (int m = 0; m < k; ++m) v += G[m * k + i] * G[m * k + j];
        finite = finite && std::isfinite(v);
        A[j * k + i] = A[i * k + j] = v;
      }
    }
    if (finite) {
      *consistency = small::pivotedQuadratic<kFixed>(A, x, k, 1e-10, *dof);
    } else {
      *consistency = std::numeric_limits<double>::quiet_NaN(), *dof = 0;
    }
  }
  if (!small::choleskyInPlace<kFixed>(B, k)) return false;
  double u[kCap], t[kCap];
  for (int i = 0; i < k; ++i) {  // u = L^T y_c
    double v = 0.0;
    for (int m = i; m < k; ++m) v += L[i * k + m] * yc[m];
    u[i] = t[i] = v;
  }
  small::solveCholesky<kFixed>(B, k, t);  // t = B^-1 u
  double q = 0.0;
  for (int i = 0; i < k; ++i) q += u[i] * t[i];
  if (!std::isfinite(q)) return false;
  y_P_y = q;
  if (want_dx) {
    small::solveLowerTransposed<kFixed>(L, k, t);  // L^-T B^-1 u
    dx.setZero(Y.rows());
    for (int j = 0; j < k; ++j) dx += M.col(cols[j]) * t[j];
    if (!dx.allFinite()) return false;
  }
  return true;
}

}  // namespace

// One case of the dispatch on k (K <= N: k never exceeds the state size).
#define DKFF_K_CASE(K)                                                                                \
  case K:                                                                                             \
    if constexpr (N == Eigen::Dynamic || K <= N) {                                                    \
      return posteriorOnColumns<N, K>(Y, y, M, cols, k, want_dx, y_P_y, dx, consistency, dof);        \
    }                                                                                                 \
    break;

template <int N>
bool observedPosterior(const Eigen::Matrix<double, N, N>& Y, const Eigen::Matrix<double, N, 1>& y,
                       const Eigen::Matrix<double, N, N>& M, bool want_dx, double& y_P_y,
                       Eigen::Matrix<double, N, 1>& dx, double* consistency, int* dof) {
  constexpr int kCap = GatheredMeasurement<N>::kMaxCols;
  const int n = static_cast<int>(Y.rows());
  if (n > kCap) return false;
  int cols[kCap];
  int k = 0;
  for (int c = 0; c < n; ++c) {
    if (Y(c, c) > 0.0) cols[k++] = c;
  }
  static_assert(kMaxUnrolledK == 8, "the cases below go up to kMaxUnrolledK");
  if constexpr (N != Eigen::Dynamic) {
    switch (k) {
      DKFF_K_CASE(1)
      DKFF_K_CASE(2)
      DKFF_K_CASE(3)
      DKFF_K_CASE(4)
      DKFF_K_CASE(5)
      DKFF_K_CASE(6)
      DKFF_K_CASE(7)
      DKFF_K_CASE(8)
      default:
        break;
    }
  }
  return posteriorOnColumns<N, 0>(Y, y, M, cols, k, want_dx, y_P_y, dx, consistency, dof);
}

#undef DKFF_K_CASE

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
