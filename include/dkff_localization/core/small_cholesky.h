// Cholesky factorization, triangular solves and inverse of small symmetric positive definite matrices stored
// column-major (lda = n), in plain loops. Eigen's LLT routes a 13 x 13 fixed-size matrix through its blocked
// dynamic-size kernels (one GEMV call per column), several times slower than these loops at this size; the
// filter factors 3 such matrices per epoch. Fixed > 0 makes the size a compile-time constant (n is then
// ignored), so that the loops unroll for the fixed-size filters; Fixed = -1 (Eigen::Dynamic) uses n.
#pragma once

#include <cmath>
#include <utility>

namespace dkff_localization {
namespace core {
namespace small {

/// A = L L^T in place: the lower triangle of A (column-major, n x n) becomes L; the strict upper triangle is
/// not read and is left as it was. False (A partly overwritten) unless every pivot is positive and finite.
template <int Fixed = -1>
inline bool choleskyInPlace(double* A, int n_runtime) {
  const int n = Fixed > 0 ? Fixed : n_runtime;
  for (int j = 0; j < n; ++j) {
    double* col_j = A + j * n;
    double d = col_j[j];
    for (int m = 0; m < j; ++m) d -= A[m * n + j] * A[m * n + j];  // L(j, m)^2
    if (!(d > 0.0) || !std::isfinite(d)) return false;
    const double l_jj = std::sqrt(d);
    col_j[j] = l_jj;
    const double inv = 1.0 / l_jj;
    for (int i = j + 1; i < n; ++i) {
      double v = col_j[i];
      for (int m = 0; m < j; ++m) v -= A[m * n + i] * A[m * n + j];
      col_j[i] = v * inv;
    }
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

/// b <- L^-T b (backward substitution).
template <int Fixed = -1>
inline void solveLowerTransposed(const double* L, int n_runtime, double* b) {
  const int n = Fixed > 0 ? Fixed : n_runtime;
  for (int i = n - 1; i >= 0; --i) {
    double v = b[i];
    for (int m = i + 1; m < n; ++m) v -= L[i * n + m] * b[m];
    b[i] = v / L[i * n + i];
  }
}

/// b <- A^-1 b with A = L L^T.
template <int Fixed = -1>
inline void solveCholesky(const double* L, int n_runtime, double* b) {
  const int n = Fixed > 0 ? Fixed : n_runtime;
  solveLower<Fixed>(L, n, b);
  solveLowerTransposed<Fixed>(L, n, b);
}

/// A^-1 = L^-T L^-1 (full symmetric n x n, column-major) from the lower factor L. work: n * n doubles.
template <int Fixed = -1>
inline void inverseFromCholesky(const double* L, int n_runtime, double* inv, double* work) {
  const int n = Fixed > 0 ? Fixed : n_runtime;
  // work = L^-1 (lower triangular), column by column: L X = I.
  for (int j = 0; j < n; ++j) {
    double* x = work + j * n;
    for (int i = 0; i < j; ++i) x[i] = 0.0;
    x[j] = 1.0 / L[j * n + j];
    for (int i = j + 1; i < n; ++i) {
      double v = 0.0;
      for (int m = j; m < i; ++m) v -= L[m * n + i] * x[m];
      x[i] = v / L[i * n + i];
    }
  }
  // inv(i, j) = sum_{m >= max(i, j)} Li(m, i) Li(m, j); symmetric by construction.
  for (int j = 0; j < n; ++j) {
    const double* xj = work + j * n;
    for (int i = j; i < n; ++i) {
      const double* xi = work + i * n;
      double v = 0.0;
      for (int m = i; m < n; ++m) v += xi[m] * xj[m];
      inv[j * n + i] = v;
      inv[i * n + j] = v;
    }
  }
}

/// psdPseudoInverseQuadratic (consistency_monitor.h) on a k x k symmetric column-major array: x^T A^+ x by a
/// diagonally pivoted Cholesky factorization that stops at the first pivot below rel_tol * the largest; rank
/// = the pivots taken. A and x are overwritten.
inline double pivotedQuadratic(double* A, double* x, int k, double rel_tol, int& rank) {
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
    const double l_jj = std::sqrt(A[j * k + j]);
    const double t = x[j] / l_jj;
    q += t * t;
    double* l = A + j * k;  // column j below the diagonal becomes l = A(:, j) / l_jj
    for (int i = j + 1; i < k; ++i) l[i] /= l_jj;
    for (int i = j + 1; i < k; ++i) x[i] -= l[i] * t;
    for (int c = j + 1; c < k; ++c) {
      for (int i = j + 1; i < k; ++i) A[c * k + i] -= l[i] * l[c];
    }
    ++rank;
  }
  return q;
}

}  // namespace small
}  // namespace core
}  // namespace dkff_localization
