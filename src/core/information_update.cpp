// Measurement-level information algebra of the local filters (see information_update.h).
#include "dkff_localization/core/information_update.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

#include "dkff_localization/core/consistency_monitor.h"
#include "dkff_localization/core/small_cholesky.h"

namespace dkff_localization {
namespace core {

namespace {

// Measurement-level algebra on the columns where H is non-zero (a camera point touches 5 of 13 states): H M
// H^T, H^T R^-1 H and H^T R^-1 r on gathered columns; used for measurements of more than 3 dimensions.
template <int N, int MaxD>
struct Gathered {
  using Cols = Eigen::Matrix<int, Eigen::Dynamic, 1, Eigen::ColMajor, N, 1>;
  using MatDK = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, MaxD, N>;
  using MatKK = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, N, N>;
  using MatDD = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, MaxD, MaxD>;
  using VecD = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, MaxD, 1>;

  Cols cols;
  MatDK Hc;

  void gather(const Matrix& H) {
    const int n = static_cast<int>(H.cols()), d = static_cast<int>(H.rows());
    cols.resize(n);
    int k = 0;
    for (int c = 0; c < n; ++c) {
      if (!H.col(c).isZero(0.0)) cols(k++) = c;
    }
    cols.conservativeResize(k);
    Hc.resize(d, k);
    for (int j = 0; j < k; ++j) Hc.col(j) = H.col(cols(j));
  }

  /// d2 = r^T (H M H^T + R)^-1 r.
  template <typename MatN>
  bool mahalanobis(const MatN& M, const ConstMatrixRef& R, const Vector& r, double& d2) const {
    const int k = static_cast<int>(cols.size()), d = static_cast<int>(Hc.rows());
    MatKK Mcc(k, k);
    for (int j = 0; j < k; ++j) {
      for (int i = 0; i < k; ++i) Mcc(i, j) = M(cols(i), cols(j));
    }
    const MatDK HM = Hc * Mcc;
    MatDD S = R;
    S.noalias() += HM * Hc.transpose();
    const Eigen::LLT<MatDD> llt(S);
    if (llt.info() != Eigen::Success || !(llt.matrixLLT().diagonal().array() > 0.0).all()) return false;
    VecD w = r;
    llt.matrixL().solveInPlace(w);
    d2 = w.squaredNorm();
    (void)d;
    return std::isfinite(d2);
  }

  /// Y += H^T R^-1 H, y += H^T R^-1 (r + H dx), r_Rinv_r += r^T R^-1 r.
  template <typename MatN, typename VecN>
  bool accumulate(const ConstMatrixRef& R, const Vector& r, const VecN& dx, MatN& Y, VecN& y,
                  double& r_Rinv_r) const {
    const int k = static_cast<int>(cols.size());
    const Eigen::LLT<MatDD> llt(R);
    if (llt.info() != Eigen::Success || !(llt.matrixLLT().diagonal().array() > 0.0).all()) return false;
    MatDK W = Hc;  // whitened: R = L L^T, W = L^-1 H
    llt.matrixL().solveInPlace(W);
    VecD w = r;
    llt.matrixL().solveInPlace(w);
    r_Rinv_r += w.squaredNorm();
    for (int j = 0; j < k; ++j) w += W.col(j) * dx(cols(j));  // the linearization point's innovation (IEKF)
    const MatKK WtW = W.transpose() * W;
    const Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, N, 1> Wtw = W.transpose() * w;
    for (int j = 0; j < k; ++j) {
      y(cols(j)) += Wtw(j);
      for (int i = 0; i < k; ++i) Y(cols(i), cols(j)) += WtW(i, j);
    }
    return true;
  }
};

// Measurement dimensions 1-3 (GPS, odometry, IMU, steering, camera point and line) in fixed-size filters: the
// algebra runs on the columns where H is non-zero only (a camera point touches 5 of 13 states, a steering
// angle 1), in plain loops over stack arrays, so that a camera-heavy epoch stays within its time budget.
template <int N, int D>
struct Sparse {
  int k = 0;
  int cols[N];
  double Hc[D][N];  // H on the gathered columns

  void gather(const Matrix& H) {
    k = 0;
    for (int c = 0; c < N; ++c) {
      bool nonzero = false;
      for (int r = 0; r < D; ++r) nonzero = nonzero || H(r, c) != 0.0;
      if (!nonzero) continue;
      for (int r = 0; r < D; ++r) Hc[r][k] = H(r, c);
      cols[k++] = c;
    }
  }

  // Cholesky L L^T = A of a D x D matrix (lower triangle); false unless positive definite.
  static bool cholesky(double A[D][D], double L[D][D]) {
    for (int i = 0; i < D; ++i) {
      for (int j = 0; j <= i; ++j) {
        double v = A[i][j];
        for (int m = 0; m < j; ++m) v -= L[i][m] * L[j][m];
        if (i == j) {
          if (!(v > 0.0) || !std::isfinite(v)) return false;
          L[i][i] = std::sqrt(v);
        } else {
          L[i][j] = v / L[j][j];
        }
      }
    }
    return true;
  }
  // v <- L^-1 v.
  static void forward(const double L[D][D], double* v) {
    for (int i = 0; i < D; ++i) {
      for (int m = 0; m < i; ++m) v[i] -= L[i][m] * v[m];
      v[i] /= L[i][i];
    }
  }

  /// d2 = r^T (H M H^T + R)^-1 r.
  template <typename MatN>
  bool mahalanobis(const MatN& M, const ConstMatrixRef& R, const Vector& r, double& d2) const {
    double T[D][N];  // H M on the gathered columns
    for (int a = 0; a < D; ++a) {
      for (int j = 0; j < k; ++j) {
        double v = 0.0;
        for (int i = 0; i < k; ++i) v += Hc[a][i] * M(cols[i], cols[j]);
        T[a][j] = v;
      }
    }
    double S[D][D], L[D][D];
    for (int a = 0; a < D; ++a) {
      for (int b = 0; b <= a; ++b) {
        double v = 0.5 * (R(a, b) + R(b, a));
        for (int j = 0; j < k; ++j) v += T[a][j] * Hc[b][j];
        S[a][b] = S[b][a] = v;
      }
    }
    if (!cholesky(S, L)) return false;
    double w[D];
    for (int a = 0; a < D; ++a) w[a] = r(a);
    forward(L, w);
    d2 = 0.0;
    for (int a = 0; a < D; ++a) d2 += w[a] * w[a];
    return std::isfinite(d2);
  }

  /// Y += H^T R^-1 H, y += H^T R^-1 (r + H dx), r_Rinv_r += r^T R^-1 r (whitened with R = L L^T).
  template <typename MatN, typename VecN>
  bool accumulate(const ConstMatrixRef& R, const Vector& r, const VecN& dx, MatN& Y, VecN& y,
                  double& r_Rinv_r) const {
    double A[D][D], L[D][D];
    for (int a = 0; a < D; ++a) {
      for (int b = 0; b < D; ++b) A[a][b] = 0.5 * (R(a, b) + R(b, a));
    }
    if (!cholesky(A, L)) return false;
    double W[D][N], w[D];
    for (int a = 0; a < D; ++a) {
      w[a] = r(a);
      for (int j = 0; j < k; ++j) W[a][j] = Hc[a][j];
    }
    for (int a = 0; a < D; ++a) {  // W = L^-1 H, w = L^-1 r row by row
      for (int m = 0; m < a; ++m) {
        for (int j = 0; j < k; ++j) W[a][j] -= L[a][m] * W[m][j];
        w[a] -= L[a][m] * w[m];
      }
      const double inv = 1.0 / L[a][a];
      for (int j = 0; j < k; ++j) W[a][j] *= inv;
      w[a] *= inv;
    }
    for (int a = 0; a < D; ++a) {
      r_Rinv_r += w[a] * w[a];
      for (int j = 0; j < k; ++j) w[a] += W[a][j] * dx(cols[j]);  // the linearization point's innovation
    }
    for (int j = 0; j < k; ++j) {
      double vy = 0.0;
      for (int a = 0; a < D; ++a) vy += W[a][j] * w[a];
      y(cols[j]) += vy;
      for (int i = 0; i < k; ++i) {
        double v = 0.0;
        for (int a = 0; a < D; ++a) v += W[a][i] * W[a][j];
        Y(cols[i], cols[j]) += v;
      }
    }
    return true;
  }
};

}  // namespace

// Dispatch: sparse fixed-size code for N fixed and D <= 3, the gathered Eigen code otherwise.
template <int N>
bool informationMahalanobis(const Matrix& H, const Eigen::Matrix<double, N, N>& M, const ConstMatrixRef& R,
                            const Vector& r, double& d2) {
  if constexpr (N != Eigen::Dynamic) {
    switch (H.rows()) {
      case 1: {
        Sparse<N, 1> g;
        g.gather(H);
        return g.mahalanobis(M, R, r, d2);
      }
      case 2: {
        Sparse<N, 2> g;
        g.gather(H);
        return g.mahalanobis(M, R, r, d2);
      }
      case 3: {
        Sparse<N, 3> g;
        g.gather(H);
        return g.mahalanobis(M, R, r, d2);
      }
      default:
        break;
    }
  }
  Gathered<N, Eigen::Dynamic> g;
  g.gather(H);
  return g.mahalanobis(M, R, r, d2);
}

template <int N>
bool informationAccumulate(const Matrix& H, const ConstMatrixRef& R, const Vector& r,
                           const Eigen::Matrix<double, N, 1>& dx, Eigen::Matrix<double, N, N>& Y,
                           Eigen::Matrix<double, N, 1>& y, double& r_Rinv_r) {
  if constexpr (N != Eigen::Dynamic) {
    switch (H.rows()) {
      case 1: {
        Sparse<N, 1> g;
        g.gather(H);
        return g.accumulate(R, r, dx, Y, y, r_Rinv_r);
      }
      case 2: {
        Sparse<N, 2> g;
        g.gather(H);
        return g.accumulate(R, r, dx, Y, y, r_Rinv_r);
      }
      case 3: {
        Sparse<N, 3> g;
        g.gather(H);
        return g.accumulate(R, r, dx, Y, y, r_Rinv_r);
      }
      default:
        break;
    }
  }
  Gathered<N, Eigen::Dynamic> g;
  g.gather(H);
  return g.accumulate(R, r, dx, Y, y, r_Rinv_r);
}

// localMasterStatistic on the states the filter observes: Y and y vanish outside them, so Y + Y M Y does too.
template <int N>
double observedLocalMasterStatistic(const Eigen::Matrix<double, N, N>& Y,
                                    const Eigen::Matrix<double, N, 1>& y,
                                    const Eigen::Matrix<double, N, N>& M, int& dof) {
  constexpr int kCap = GatheredMeasurement<N>::kMaxCols;
  if (Y.rows() <= kCap) {
    const int n = static_cast<int>(Y.rows());
    int cols[kCap];
    int k = 0;
    for (int c = 0; c < n; ++c) {
      if (Y(c, c) > 0.0) cols[k++] = c;
    }
    double MY[kCap * kCap], A[kCap * kCap], x[kCap];
    bool finite = true;
    for (int j = 0; j < k; ++j) {
      x[j] = y(cols[j]);
      finite = finite && std::isfinite(x[j]);
      for (int i = 0; i < k; ++i) {
        double v = 0.0;
        for (int m = 0; m < k; ++m) v += M(cols[i], cols[m]) * Y(cols[m], cols[j]);
        MY[j * k + i] = v;
      }
    }
    for (int j = 0; j < k; ++j) {  // A = Y + Y M Y
      for (int i = 0; i < k; ++i) {
        double v = Y(cols[i], cols[j]);
        for (int m = 0; m < k; ++m) v += Y(cols[i], cols[m]) * MY[j * k + m];
        A[j * k + i] = v;
      }
    }
    for (int j = 0; j < k; ++j) {
      for (int i = 0; i < j; ++i) {
        const double v = 0.5 * (A[j * k + i] + A[i * k + j]);
        A[j * k + i] = A[i * k + j] = v;
      }
      finite = finite && std::isfinite(A[j * k + j]);
    }
    for (int i = 0; i < k * k && finite; ++i) finite = std::isfinite(A[i]);
    if (!finite) {
      dof = 0;
      return std::numeric_limits<double>::quiet_NaN();
    }
    return small::pivotedQuadratic(A, x, k, 1e-10, dof);
  }
  using MatKK = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, N, N>;
  using VecK = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, N, 1>;
  const int n = static_cast<int>(Y.rows());
  Eigen::Matrix<int, Eigen::Dynamic, 1, Eigen::ColMajor, N, 1> cols(n);
  int k = 0;
  for (int c = 0; c < n; ++c) {
    if (Y(c, c) > 0.0) cols(k++) = c;
  }
  MatKK Yc(k, k), Mc(k, k);
  VecK yc(k);
  for (int j = 0; j < k; ++j) {
    yc(j) = y(cols(j));
    for (int i = 0; i < k; ++i) Yc(i, j) = Y(cols(i), cols(j)), Mc(i, j) = M(cols(i), cols(j));
  }
  return localMasterStatistic(Yc, yc, Mc, dof);
}

#define DKFF_INSTANTIATE(N)                                                                                \
  template bool informationMahalanobis<N>(const Matrix&, const Eigen::Matrix<double, N, N>&,               \
                                          const ConstMatrixRef&, const Vector&, double&);                  \
  template bool informationAccumulate<N>(const Matrix&, const ConstMatrixRef&, const Vector&,              \
                                         const Eigen::Matrix<double, N, 1>&, Eigen::Matrix<double, N, N>&, \
                                         Eigen::Matrix<double, N, 1>&, double&);                           \
  template double observedLocalMasterStatistic<N>(const Eigen::Matrix<double, N, N>&,                      \
                                                  const Eigen::Matrix<double, N, 1>&,                      \
                                                  const Eigen::Matrix<double, N, N>&, int&);
DKFF_INSTANTIATE(13)
DKFF_INSTANTIATE(7)
DKFF_INSTANTIATE(Eigen::Dynamic)
#undef DKFF_INSTANTIATE

}  // namespace core
}  // namespace dkff_localization
