// The stack-only measurement algebra of the fixed-size local filters (information_update.h): a measurement
// gathered on the columns its Jacobian touches, with R^-1 formed once.
#include <cmath>
#include <limits>

#include "dkff_localization/core/information_update.h"
#include "dkff_localization/core/small_cholesky.h"

namespace dkff_localization {
namespace core {

namespace {

// A^-1 of a symmetric D x D matrix (column-major, full) in closed form for D = 1, 2 (one division), from the
// Cholesky factor for D >= 3. False unless positive definite.
template <int D>
bool inverseSpdSmall(const double* A, double* inv) {
  if constexpr (D == 1) {
    if (!(A[0] > 0.0) || !std::isfinite(A[0])) return false;
    inv[0] = 1.0 / A[0];
    return true;
  } else if constexpr (D == 2) {
    const double det = A[0] * A[3] - A[1] * A[1];
    if (!(A[0] > 0.0) || !(det > 0.0) || !std::isfinite(det)) return false;
    const double s = 1.0 / det;
    inv[0] = A[3] * s, inv[3] = A[0] * s, inv[1] = inv[2] = -A[1] * s;
    return true;
  } else {
    double L[D * D], work[D * D];
    for (int i = 0; i < D * D; ++i) L[i] = A[i];
    if (!small::choleskyInPlace<D>(L, D)) return false;
    small::inverseFromCholesky<D>(L, D, inv, work);
    return true;
  }
}

// v^T A^-1 v of a symmetric positive definite D x D matrix (lower triangle read), closed form for D = 1, 2.
// False unless positive definite and finite.
template <int D>
bool inverseQuadratic(double* A, const double* v, double& q) {
  double value = 0.0;
  if constexpr (D == 1) {
    if (!(A[0] > 0.0)) return false;
    value = v[0] * v[0] / A[0];
  } else if constexpr (D == 2) {
    const double det = A[0] * A[3] - A[1] * A[1];
    if (!(A[0] > 0.0) || !(det > 0.0)) return false;
    value = (A[3] * v[0] * v[0] - 2.0 * A[1] * v[0] * v[1] + A[0] * v[1] * v[1]) / det;
  } else {
    if (!small::choleskyInPlace<D>(A, D)) return false;
    double t[D];
    for (int a = 0; a < D; ++a) t[a] = v[a];
    small::solveLower<D>(A, D, t);
    for (int a = 0; a < D; ++a) value += t[a] * t[a];
  }
  if (!std::isfinite(value)) return false;
  q = value;
  return true;
}

// The set of the columns c[0, k) as a bit mask; 0 (no key) when one is >= 64.
std::uint64_t columnMask(const int* c, int k) {
  std::uint64_t mask = 0;
  for (int j = 0; j < k; ++j) {
    if (c[j] >= 64) return 0;
    mask |= std::uint64_t{1} << c[j];
  }
  return mask;
}

}  // namespace

template <int N>
bool GatheredMeasurement<N>::prepare(const Matrix& H, const ConstMatrixRef& R, const Vector& r) {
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
bool GatheredMeasurement<N>::prepareNoise(const ConstMatrixRef& R, const double* r) {
  const double* Rd = R.data();
  for (int j = 0; j < D; ++j) {
    for (int i = 0; i < D; ++i) R_[j * D + i] = 0.5 * (Rd[j * D + i] + Rd[i * D + j]);
  }
  if (!inverseSpdSmall<D>(R_, Rinv_)) return false;
  double rr = 0.0;
  for (int a = 0; a < D; ++a) r_[a] = r[a];
  for (int b = 0; b < D; ++b) {
    double v = 0.0;
    for (int a = 0; a < D; ++a) v += Rinv_[b * D + a] * r_[a];
    rr += r_[b] * v;
  }
  // A NaN or infinity anywhere in R^-1 makes this sum NaN (v - v, as allFiniteValues: large finite values
  // cannot overflow it); a non-finite r makes rr so.
  double check = 0.0;
  for (int i = 0; i < D * D; ++i) check += Rinv_[i] - Rinv_[i];
  r_Rinv_r_ = rr;
  return check == 0.0 && std::isfinite(rr);
}

template <int N>
template <int D>
bool GatheredMeasurement<N>::prepareFixed(const Matrix& H, const ConstMatrixRef& R, const Vector& r) {
  if (!prepareNoise<D>(R, r.data())) return false;
  // The non-zero columns (a NaN counts as non-zero, and the check below sees it). A branch-free compaction
  // (every column written, k advanced by the test) measured 5 % slower per epoch, and an SSE2 one the same:
  // the branches predict well.
  const int n = static_cast<int>(H.cols());
  const double* Hd = H.data();
  int k = 0;
  for (int c = 0; c < n; ++c) {
    const double* hc = Hd + c * D;
    bool nonzero = false;
    for (int a = 0; a < D; ++a) nonzero = nonzero || hc[a] != 0.0;
    if (!nonzero) continue;
    for (int a = 0; a < D; ++a) Hc_[k][a] = hc[a];
    cols_[k++] = c;
  }
  columns_ = columnMask(cols_, k);
  double check = 0.0;  // NaN when H holds a non-finite value
  for (int j = 0; j < k; ++j) {
    for (int a = 0; a < D; ++a) check += Hc_[j][a] - Hc_[j][a];
  }
  k_ = k;
  return check == 0.0;
}

template <int N>
bool GatheredMeasurement<N>::prepareSparse(const SparseJacobian& J, int d, int n, const ConstMatrixRef& R,
                                           const double* r) {
  k_ = 0;
  if (d < 1 || d > SparseJacobian::kMaxRows || d > kMaxDim || J.k < 0 || J.k > SparseJacobian::kMaxColumns ||
      J.k > kMaxCols || R.rows() != d || R.cols() != d) {
    return false;
  }
  d_ = d;
  switch (d) {
    case 1:
      return prepareSparseFixed<1>(J, n, R, r);
    case 2:
      return prepareSparseFixed<2>(J, n, R, r);
    case 3:
      return prepareSparseFixed<3>(J, n, R, r);
    default:
      return false;
  }
}

template <int N>
template <int D>
bool GatheredMeasurement<N>::prepareSparseFixed(const SparseJacobian& J, int n, const ConstMatrixRef& R,
                                                const double* r) {
  static_assert(D <= SparseJacobian::kMaxRows, "the rows a SparseJacobian holds");
  if (!prepareNoise<D>(R, r)) return false;
  // Strictly ascending in [0, n) (accumulate() writes the upper triangle in that order) and finite (v - v
  // sums to NaN otherwise): tested without a branch per column.
  double check = 0.0;
  int previous = -1;
  bool ordered = true;
  std::uint64_t mask = 0;
  const int k = J.k;
  for (int j = 0; j < k; ++j) {
    const int c = J.cols[j];
    ordered &= (c > previous) & (c < n);
    previous = c;
    mask |= std::uint64_t{1} << (c & 63);
    cols_[j] = c;
    for (int a = 0; a < D; ++a) {
      const double v = J.values[j][a];
      Hc_[j][a] = v;
      check += v - v;
    }
  }
  k_ = ordered ? k : 0;
  columns_ = ordered && n <= 64 ? mask : 0;
  return ordered && check == 0.0;
}

template <int N>
bool GatheredMeasurement<N>::mahalanobis(const MatrixN& M, double& d2) const {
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
bool GatheredMeasurement<N>::mahalanobisD(const MatrixN& M, double& d2) const {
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
void GatheredMeasurement<N>::accumulateD(const VectorN& dx, MatrixN& Y, VectorN& y) const {
  double *Yd = Y.data(), *yd = y.data();
  const int n = static_cast<int>(Y.rows());
  if constexpr (N != Eigen::Dynamic && D <= 3) {
    switch (k_) {
      DKFF_K_CASE(1, (accumulateFixed<D, 1>(dx, Yd, yd, n)))
      DKFF_K_CASE(2, (accumulateFixed<D, 2>(dx, Yd, yd, n)))
      DKFF_K_CASE(3, (accumulateFixed<D, 3>(dx, Yd, yd, n)))
      DKFF_K_CASE(4, (accumulateFixed<D, 4>(dx, Yd, yd, n)))
      DKFF_K_CASE(5, (accumulateFixed<D, 5>(dx, Yd, yd, n)))
      DKFF_K_CASE(6, (accumulateFixed<D, 6>(dx, Yd, yd, n)))
      DKFF_K_CASE(7, (accumulateFixed<D, 7>(dx, Yd, yd, n)))
      DKFF_K_CASE(8, (accumulateFixed<D, 8>(dx, Yd, yd, n)))
      default:
        break;
    }
  }
  return accumulateFixed<D, 0>(dx, Yd, yd, n);
}

template <int N>
template <int D>
void GatheredMeasurement<N>::accumulateBlockD(const VectorN& dx, ColumnBlock& block) const {
  switch (k_) {
    DKFF_K_CASE(1, (accumulateBlockFixed<D, 1>(dx, block)))
    DKFF_K_CASE(2, (accumulateBlockFixed<D, 2>(dx, block)))
    DKFF_K_CASE(3, (accumulateBlockFixed<D, 3>(dx, block)))
    DKFF_K_CASE(4, (accumulateBlockFixed<D, 4>(dx, block)))
    DKFF_K_CASE(5, (accumulateBlockFixed<D, 5>(dx, block)))
    DKFF_K_CASE(6, (accumulateBlockFixed<D, 6>(dx, block)))
    DKFF_K_CASE(7, (accumulateBlockFixed<D, 7>(dx, block)))
    DKFF_K_CASE(8, (accumulateBlockFixed<D, 8>(dx, block)))
    default:
      break;
  }
  return accumulateBlockFixed<D, 0>(dx, block);
}

template <int N>
template <int D, int K>
bool GatheredMeasurement<N>::mahalanobisFixed(const MatrixN& M, double& d2) const {
  const int k = K > 0 ? K : k_;
  const int n = N != Eigen::Dynamic ? N : static_cast<int>(M.rows());
  const double* Md = M.data();
  if constexpr (D == 2) {
    // The two rows of H_c as the two lanes of a packet: t_j = H_c M_cc(:, j) and S(:, 0) += t_j H_c(0, j)
    // are packed multiply-adds (the scalar form of the loop below does not vectorize).
    using Pair = Eigen::Vector2d;
    Pair s0 = Eigen::Map<const Pair>(R_);  // S(:, 0), lower triangle
    double s11 = R_[3];
    for (int j = 0; j < k; ++j) {
      const double* Mj = Md + cols_[j] * n;
      Pair t = Eigen::Map<const Pair>(Hc_[0]) * Mj[cols_[0]];
      for (int i = 1; i < k; ++i) t += Eigen::Map<const Pair>(Hc_[i]) * Mj[cols_[i]];
      s0 += t * Hc_[j][0];
      s11 += t(1) * Hc_[j][1];
    }
    double S[4] = {s0(0), s0(1), s0(1), s11};
    return inverseQuadratic<2>(S, r_, d2);
  } else {
    double S[D * D];  // H_c M_cc H_c^T + R, lower triangle
    for (int b = 0; b < D; ++b) {
      for (int a = b; a < D; ++a) S[b * D + a] = R_[b * D + a];
    }
    for (int j = 0; j < k; ++j) {
      double t[D];  // column j of H_c M_cc
      for (int a = 0; a < D; ++a) t[a] = 0.0;
      const double* Mj = Md + cols_[j] * n;
      for (int i = 0; i < k; ++i) {
        const double m = Mj[cols_[i]];
        for (int a = 0; a < D; ++a) t[a] += Hc_[i][a] * m;
      }
      for (int b = 0; b < D; ++b) {
        for (int a = b; a < D; ++a) S[b * D + a] += t[a] * Hc_[j][b];
      }
    }
    return inverseQuadratic<D>(S, r_, d2);
  }
}

template <int N>
bool GatheredMeasurement<N>::mahalanobis(const MatrixN& M, PriorFactor& factor, double& d2) const {
  if (d_ < 1 || d_ > 3 || k_ < 1 || k_ > PriorFactor::kMaxCols || columns_ == 0) return mahalanobis(M, d2);
  if (factor.columns != columns_) {  // a new column set: factored only if a second measurement shares it
    factor.columns = columns_, factor.factored = false;
    return mahalanobis(M, d2);
  }
  if (!factor.factored) {  // L L^T = M_cc
    const int k = k_;
    const int n = N != Eigen::Dynamic ? N : static_cast<int>(M.rows());
    const double* Md = M.data();
    for (int j = 0; j < k; ++j) {
      for (int i = j; i < k; ++i) factor.L[j * k + i] = Md[cols_[j] * n + cols_[i]];
    }
    factor.factored = true;
    factor.ok = small::choleskyInPlace(factor.L, k);
  }
  if (!factor.ok) return mahalanobis(M, d2);
  if (d_ == 1) return mahalanobisFactoredD<1>(factor.L, d2);
  if (d_ == 2) return mahalanobisFactoredD<2>(factor.L, d2);
  return mahalanobisFactoredD<3>(factor.L, d2);
}

template <int N>
template <int D>
bool GatheredMeasurement<N>::mahalanobisFactoredD(const double* L, double& d2) const {
  switch (k_) {  // every filter size, the dynamic one too: k_ <= PriorFactor::kMaxCols (the caller checks)
    case 1:
      return mahalanobisFactoredFixed<D, 1>(L, d2);
    case 2:
      return mahalanobisFactoredFixed<D, 2>(L, d2);
    case 3:
      return mahalanobisFactoredFixed<D, 3>(L, d2);
    case 4:
      return mahalanobisFactoredFixed<D, 4>(L, d2);
    case 5:
      return mahalanobisFactoredFixed<D, 5>(L, d2);
    case 6:
      return mahalanobisFactoredFixed<D, 6>(L, d2);
    case 7:
      return mahalanobisFactoredFixed<D, 7>(L, d2);
    case 8:
      return mahalanobisFactoredFixed<D, 8>(L, d2);
    default:
      return false;
  }
}

template <int N>
template <int D, int K>
bool GatheredMeasurement<N>::mahalanobisFactoredFixed(const double* L, double& d2) const {
  // S = G G^T + R with G = H_c L (L lower): G(:, j) = sum_{i >= j} H_c(:, i) L(i, j).
  if constexpr (K > kMaxCols) {
    return false;                 // never called: k_ <= the state size
  } else if constexpr (D == 2) {  // the two rows of G as the two lanes of a packet
    using Pair = Eigen::Vector2d;
    Pair s0 = Eigen::Map<const Pair>(R_);  // S(:, 0)
    double s11 = R_[3];
    for (int j = 0; j < K; ++j) {
      Pair g = Eigen::Map<const Pair>(Hc_[j]) * L[j * K + j];
      for (int i = j + 1; i < K; ++i) g += Eigen::Map<const Pair>(Hc_[i]) * L[j * K + i];
      s0 += g * g(0);
      s11 += g(1) * g(1);
    }
    double S[4] = {s0(0), s0(1), s0(1), s11};
    return inverseQuadratic<2>(S, r_, d2);
  } else {
    double S[D * D];  // lower triangle
    for (int b = 0; b < D; ++b) {
      for (int a = b; a < D; ++a) S[b * D + a] = R_[b * D + a];
    }
    for (int j = 0; j < K; ++j) {
      double g[D];
      for (int a = 0; a < D; ++a) g[a] = Hc_[j][a] * L[j * K + j];
      for (int i = j + 1; i < K; ++i) {
        for (int a = 0; a < D; ++a) g[a] += Hc_[i][a] * L[j * K + i];
      }
      for (int b = 0; b < D; ++b) {
        for (int a = b; a < D; ++a) S[b * D + a] += g[a] * g[b];
      }
    }
    return inverseQuadratic<D>(S, r_, d2);
  }
}

template <int N>
void GatheredMeasurement<N>::accumulate(const VectorN& dx, MatrixN& Y, VectorN& y, double& r_Rinv_r) const {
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
void GatheredMeasurement<N>::accumulate(const VectorN& dx, ColumnBlock& block, MatrixN& Y, VectorN& y,
                                        double& r_Rinv_r) const {
  if (d_ < 1 || d_ > 3 || k_ < 1 || k_ > ColumnBlock::kMaxCols || columns_ == 0) {
    return accumulate(dx, Y, y, r_Rinv_r);
  }
  if (block.k == 0 || block.columns != columns_) {  // a new run of columns
    block.flushInto(Y, y);
    block.k = k_, block.columns = columns_;
    for (int j = 0; j < k_; ++j) block.cols[j] = cols_[j];
    for (auto& entry : block.Y) entry[0] = entry[1] = 0.0;
    for (auto& entry : block.y) entry[0] = entry[1] = 0.0;
  }
  r_Rinv_r += r_Rinv_r_;
  if (d_ == 1) return accumulateBlockD<1>(dx, block);
  if (d_ == 2) return accumulateBlockD<2>(dx, block);
  return accumulateBlockD<3>(dx, block);
}

template <int N>
template <int D, int K>
void GatheredMeasurement<N>::accumulateFixed(const VectorN& dx, double* Yd, double* yd, int n) const {
  const int k = K > 0 ? K : k_;
  if constexpr (D == 2) {  // packed over the two rows of H_c, as in mahalanobisFixed
    using Pair = Eigen::Vector2d;
    Pair rt = Eigen::Map<const Pair>(r_);  // r + H_c dx_c
    for (int j = 0; j < k; ++j) rt += Eigen::Map<const Pair>(Hc_[j]) * dx(cols_[j]);
    const Pair Rinv0 = Eigen::Map<const Pair>(Rinv_), Rinv1 = Eigen::Map<const Pair>(Rinv_ + 2);
    for (int j = 0; j < k; ++j) {
      const Pair Tj = Rinv0 * Hc_[j][0] + Rinv1 * Hc_[j][1];  // R^-1 H_c(:, j) (R^-1 symmetric)
      yd[cols_[j]] += Tj.dot(rt);
      double* Yj = Yd + cols_[j] * n;
      for (int i = 0; i <= j; ++i) Yj[cols_[i]] += Hc_[i][0] * Tj(0) + Hc_[i][1] * Tj(1);
    }
  } else {
    double rt[D];
    rtAndT<D>(dx, k, rt, nullptr);
    for (int j = 0; j < k; ++j) {
      double Tj[D];  // R^-1 H_c(:, j)
      rtAndT<D>(dx, j, nullptr, Tj);
      double vy = 0.0;
      for (int a = 0; a < D; ++a) vy += Tj[a] * rt[a];
      yd[cols_[j]] += vy;
      double* Yj = Yd + cols_[j] * n;
      for (int i = 0; i <= j; ++i) {  // the upper triangle only (cols_ ascending), see accumulate()
        double v = 0.0;
        for (int a = 0; a < D; ++a) v += Hc_[i][a] * Tj[a];
        Yj[cols_[i]] += v;
      }
    }
  }
}

template <int N>
template <int D>
void GatheredMeasurement<N>::rtAndT(const VectorN& dx, int j_or_k, double* rt, double* Tj) const {
  if (rt != nullptr) {  // r + H_c dx_c over the k = j_or_k columns: the linearization point's innovation
    for (int a = 0; a < D; ++a) rt[a] = r_[a];
    for (int j = 0; j < j_or_k; ++j) {
      const double dxj = dx(cols_[j]);
      for (int a = 0; a < D; ++a) rt[a] += Hc_[j][a] * dxj;
    }
  }
  if (Tj != nullptr) {  // R^-1 H_c(:, j) for j = j_or_k
    for (int b = 0; b < D; ++b) {
      double v = 0.0;
      for (int a = 0; a < D; ++a) v += Rinv_[a * D + b] * Hc_[j_or_k][a];
      Tj[b] = v;
    }
  }
}

template <int N>
template <int D, int K>
void GatheredMeasurement<N>::accumulateBlockFixed(const VectorN& dx, ColumnBlock& block) const {
  const int k = K > 0 ? K : k_;
  constexpr int s = ColumnBlock::kMaxCols;
  using Pair = Eigen::Vector2d;
  if constexpr (D == 2) {
    // Lane a of each block entry sums row a's products: packed multiply-adds, the two lanes added once at
    // the flush instead of once per measurement and entry.
    Pair rt = Eigen::Map<const Pair>(r_);
    for (int j = 0; j < k; ++j) rt += Eigen::Map<const Pair>(Hc_[j]) * dx(cols_[j]);
    const Pair Rinv0 = Eigen::Map<const Pair>(Rinv_), Rinv1 = Eigen::Map<const Pair>(Rinv_ + 2);
    for (int j = 0; j < k; ++j) {
      const Pair Tj = Rinv0 * Hc_[j][0] + Rinv1 * Hc_[j][1];
      Eigen::Map<Pair>(block.y[j]) += Tj.cwiseProduct(rt);
      for (int i = 0; i <= j; ++i) {
        Eigen::Map<Pair>(block.Y[j * s + i]) += Eigen::Map<const Pair>(Hc_[i]).cwiseProduct(Tj);
      }
    }
  } else {
    double rt[D];
    rtAndT<D>(dx, k, rt, nullptr);
    for (int j = 0; j < k; ++j) {
      double Tj[D];
      rtAndT<D>(dx, j, nullptr, Tj);
      double vy = 0.0;
      for (int a = 0; a < D; ++a) vy += Tj[a] * rt[a];
      block.y[j][0] += vy;
      for (int i = 0; i <= j; ++i) {
        double v = 0.0;
        for (int a = 0; a < D; ++a) v += Hc_[i][a] * Tj[a];
        block.Y[j * s + i][0] += v;
      }
    }
  }
}

#undef DKFF_K_CASE

template class GatheredMeasurement<13>;
template class GatheredMeasurement<7>;
template class GatheredMeasurement<Eigen::Dynamic>;

}  // namespace core
}  // namespace dkff_localization
