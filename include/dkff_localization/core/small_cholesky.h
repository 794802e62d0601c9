// Cholesky factorization, triangular solves and inverse of small symmetric positive definite matrices stored
// column-major (lda = n), in plain loops. Eigen's LLT routes a 13 x 13 fixed-size matrix through its blocked
// dynamic-size kernels (one GEMV call per column), several times slower than these loops at this size; the
// filter factors 3 such matrices per epoch. Fixed > 0 makes the size a compile-time constant (n is then
// ignored), so that the loops unroll for the fixed-size filters; Fixed = -1 (Eigen::Dynamic) uses n.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <utility>

namespace dkff_localization {
namespace core {
namespace small {

/// A = L L^T in place: the lower triangle of A (column-major, n x n) becomes L; the strict upper triangle is
/// not read and is left as it was. False (A partly overwritten) unless every pivot is positive and finite.
/// Right-looking (outer-product) order: each step updates the trailing lower triangle with independent
/// multiply-subtracts along contiguous columns, A(i, c) -= v_i v_c / d for the pivot d and its column v, so
/// that only one division lies between one pivot and the next; the square root that turns v into L's
/// column, L(:, j) = v / sqrt(d), is off that chain.
template <int Fixed = -1>
inline bool choleskyInPlace(double* A, int n_runtime) {
  const int n = Fixed > 0 ? Fixed : n_runtime;
  for (int j = 0; j < n; ++j) {
    double* col_j = A + j * n;
    const double d = col_j[j];
    if (!(d > 0.0) || !std::isfinite(d)) return false;
    const double inv_d = 1.0 / d;
    if (!std::isfinite(inv_d)) return false;  // a subnormal pivot
    for (int c = j + 1; c < n; ++c) {  // A(c:, c) -= v(c:) v_c / d
      const double f = col_j[c] * inv_d;
      double* col_c = A + c * n;
      for (int i = c; i < n; ++i) col_c[i] -= col_j[i] * f;
    }
    const double inv_sqrt = std::sqrt(inv_d);
    col_j[j] = d * inv_sqrt;
    for (int i = j + 1; i < n; ++i) col_j[i] *= inv_sqrt;
  }
  return true;
}

/// b <- L^-1 b (forward substitution with the lower factor L of choleskyInPlace).
template <int Fixed = -1>
inline void solveLower(const double* L, int n_runtime, double* b) {
  const int n = Fixed > 0 ? Fixed : n_runtime;
  for (int j = 0; j < n; ++j) {
    b[j] /= L[j * n + j];
    const double bj = b[j];
    for (int i = j + 1; i < n; ++i) b[i] -= L[j * n + i] * bj;
  }
}

/// b <- L^-T b (backward substitution), in the same column order: b[i] final, then its term subtracted from
/// every b[m], m < i (independent updates instead of one chained dot product per entry).
template <int Fixed = -1>
inline void solveLowerTransposed(const double* L, int n_runtime, double* b) {
  const int n = Fixed > 0 ? Fixed : n_runtime;
  for (int i = n - 1; i >= 0; --i) {
    b[i] /= L[i * n + i];
    const double bi = b[i];
    for (int m = 0; m < i; ++m) b[m] -= L[m * n + i] * bi;  // L^T(m, i) = L(i, m)
  }
}

/// b <- A^-1 b with A = L L^T.
template <int Fixed = -1>
inline void solveCholesky(const double* L, int n_runtime, double* b) {
  const int n = Fixed > 0 ? Fixed : n_runtime;
  solveLower<Fixed>(L, n, b);
  solveLowerTransposed<Fixed>(L, n, b);
}

/// y[0, len) += a x[0, len), by packets of two over len rounded up to even where that stays inside n (the
/// entry past len is then a zero of a triangular row, or one that is overwritten later).
inline void axpyHead(double* y, const double* x, double a, int len, int n) {
  using Pair = Eigen::Vector2d;
  const int even = len + (len & 1) <= n ? len + (len & 1) : len - 1;
  int c = 0;
  for (; c < even; c += 2) Eigen::Map<Pair>(y + c) += a * Eigen::Map<const Pair>(x + c);
  for (; c < len; ++c) y[c] += a * x[c];
}

/// A^-1 = L^-T L^-1 (full symmetric n x n, column-major) from the lower factor L. work: n * n doubles.
template <int Fixed = -1>
inline void inverseFromCholesky(const double* L, int n_runtime, double* inv, double* work) {
  const int n = Fixed > 0 ? Fixed : n_runtime;
  // X = L^-1 (lower triangular) row by row, row i of X stored contiguously at work + i n (zero beyond i):
  // X(i, :) = (e_i - sum_{m < i} L(i, m) X(m, :)) / L(i, i), each row m only over its non-zero head [0, m]
  // in packets of two; one reciprocal pivot per row replaces a division per entry.
  for (int i = 0; i < n; ++i) {
    double* row = work + i * n;
    for (int c = 0; c < n; ++c) row[c] = c == i ? 1.0 : 0.0;
    for (int m = 0; m < i; ++m) axpyHead(row, work + m * n, -L[m * n + i], m + 1, n);
    const double inv_pivot = 1.0 / L[i * n + i];
    for (int c = 0; c <= i; ++c) row[c] *= inv_pivot;
  }
  // inv = X^T X: the upper triangle of column j is sum over the rows m >= j of X(m, j) X(m, 0..j)^T
  // (X(m, i) = 0 for i > m), then mirrored into the lower one.
  for (int j = 0; j < n; ++j) {
    double* col_j = inv + j * n;
    for (int i = 0; i < n; ++i) col_j[i] = 0.0;
    for (int m = j; m < n; ++m) {
      const double* row_m = work + m * n;
      axpyHead(col_j, row_m, row_m[j], j + 1, n);
    }
  }
  for (int j = 0; j < n; ++j) {
    for (int i = j + 1; i < n; ++i) inv[j * n + i] = inv[i * n + j];
  }
}

/// psdPseudoInverseQuadratic (consistency_monitor.h) on a k x k symmetric column-major array: x^T A^+ x by a
/// diagonally pivoted elimination (Cholesky without its square roots: q sums t^2 / d over the pivots d) that
/// stops at the first pivot below rel_tol * the largest; rank = the pivots taken. A and x are
/// overwritten. Fixed > 0: k is that constant.
template <int Fixed = -1>
inline double pivotedQuadratic(double* A, double* x, int k_runtime, double rel_tol, int& rank) {
  const int k = Fixed > 0 ? Fixed : k_runtime;
  rank = 0;
  double first_pivot = 0.0, q = 0.0;
  for (int j = 0; j < k; ++j) {
    int p = j;
    for (int i = j + 1; i < k; ++i) {
      if (A[i * k + i] > A[p * k + p]) p = i;
    }
    if (j == 0) first_pivot = A[p * k + p];
    if (!(A[p * k + p] > rel_tol * first_pivot) || !(first_pivot > 0.0)) break;
    if (p != j) {  // symmetric permutation of rows/columns j and p
      for (int i = 0; i < k; ++i) std::swap(A[i * k + j], A[i * k + p]);
      for (int i = 0; i < k; ++i) std::swap(A[j * k + i], A[p * k + i]);
      std::swap(x[j], x[p]);
    }
    const double inv_d = 1.0 / A[j * k + j];
    const double t = x[j];
    q += t * t * inv_d;
    const double* v = A + j * k;  // column j below the diagonal: v
    const double t_d = t * inv_d;
    for (int i = j + 1; i < k; ++i) x[i] -= v[i] * t_d;
    for (int c = j + 1; c < k; ++c) {  // the trailing block -= v v^T / d
      const double f = v[c] * inv_d;
      for (int i = j + 1; i < k; ++i) A[c * k + i] -= v[i] * f;
    }
    ++rank;
  }
  return q;
}

}  // namespace small
}  // namespace core
}  // namespace dkff_localization
