// Sensor-level fault detection of one local filter (docs/MODEL.md section 6, beyond the paper): a windowed NIS
// average, and the chi-square test of the local posterior against the master prior, x_i - m ~ N(0, M - P_i).
// A filter inconsistent for exclusion_time_s without interruption is excluded from the fusion (it keeps
// updating to monitor itself) and re-admitted after readmission_time_s without interruption of consistency.
#pragma once

#include <Eigen/Cholesky>
#include <cmath>
#include <deque>
#include <limits>

#include "dkff_localization/core/types.h"

namespace dkff_localization {
namespace core {

/// x^T A^+ x for a symmetric positive semidefinite A and x in (numerically near) the range of A, with
/// rank = the numerical rank of A. Eigen's LDLT pivots on the largest remaining diagonal, A = P^T L D L^T P;
/// from the first pivot at or below rel_tol * the largest one the rest of A is numerically zero, so
/// x^T A^+ x = sum t_i^2 / D_i over the pivots before it, with L t = P x. NaN when A or x are not finite.
template <typename MatA, typename VecX>
double psdPseudoInverseQuadratic(const MatA& A, const VecX& x, double rel_tol, int& rank) {
  rank = 0;
  if (!A.allFinite() || !x.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::LDLT<typename MatA::PlainObject> ldlt(A);
  const auto& D = ldlt.vectorD();
  const typename VecX::PlainObject t = ldlt.matrixL().solve(ldlt.transpositionsP() * x);
  double q = 0.0;
  for (; rank < D.size() && D(rank) > rel_tol * D(0) && D(0) > 0.0; ++rank) q += t(rank) * t(rank) / D(rank);
  return q;
}

/// The local-vs-master statistic in information form. With the local filter's increments Y = sum H^T R^-1 H
/// and y = P_i^-1 (x_i - m), cov(y) = P_i^-1 (M - P_i) P_i^-1 = Y + Y M Y, so (x_i - m)^T (M - P_i)^+ (x_i -
/// m) = y^T (Y + Y M Y)^+ y, without subtracting the nearly equal M and P_i. dof = the numerical rank (the
/// number of state directions the measurements observe).
template <typename MatN, typename VecN>
double localMasterStatistic(const MatN& Y, const VecN& y, const MatN& M, int& dof) {
  typename MatN::PlainObject A = Y;
  const typename MatN::PlainObject MY = M.lazyProduct(Y);  // small products: not through GEMM
  A.noalias() += Y.lazyProduct(MY);
  A = (0.5 * (A + A.transpose())).eval();
  return psdPseudoInverseQuadratic(A, y, 1e-10, dof);
}

class ConsistencyMonitor {
 public:
  struct Config {
    bool fault_exclusion = true;
    double exclusion_time_s = 2.0;
    double readmission_time_s = 2.0;
    double nis_window_s = 5.0;
  };
  /// The part of the state that re-filtering restores (the NIS window is rewound separately by time).
  struct Timers {
    bool excluded = false;
    double inconsistent_since_s = 0.0;
    double consistent_since_s = 0.0;
    bool inconsistent_running = false;
    bool consistent_running = false;
    double excluded_since_s = 0.0;
    unsigned long exclusions = 0;
    unsigned long forced_readmissions = 0;
  };

  explicit ConsistencyMonitor(const Config& config);

  /// Records the verdict of one epoch at t_s (epochs come in time order). consistent = the filter's update
  /// passed the local-vs-master test. Returns excluded() after the verdict.
  bool record(double t_s, bool consistent);
  /// Adds a NIS sample (stacked NIS of an update and its dof) to the window ending at t_s.
  void addNis(double t_s, double nis, int dof);
  /// Windowed sum(NIS) / sum(dof); 0 when the window is empty.
  double nisAverage() const;

  bool excluded() const { return timers_.excluded; }
  /// Excluded without interruption for at least duration_s at t_s.
  bool excludedLongerThan(double t_s, double duration_s) const {
    return timers_.excluded && t_s - timers_.excluded_since_s >= duration_s;
  }
  /// Re-admits at t_s regardless of the verdicts (the master was inflated to take this filter's data).
  void forceReadmission(double t_s);
  const Timers& timers() const { return timers_; }
  /// Restores the timers saved before the epoch at t_s and forgets the NIS samples at or after t_s.
  void rewind(const Timers& timers, double t_s);
  void clear();

 private:
  struct NisSample {
    double t_s;
    double nis;
    int dof;
  };
  Config config_;
  Timers timers_;
  std::deque<NisSample> window_;
  double nis_sum_ = 0.0;
  long dof_sum_ = 0;
};

}  // namespace core
}  // namespace dkff_localization
