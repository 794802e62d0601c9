// One local filter of the DKFF (paper eq 19/20): from the master prior (m, M) fed back at an epoch and its
// own measurements at that epoch it gates and associates each measurement, computes its information-form
// posterior P_i^-1 = M^-1 + H^T R^-1 H, x_i = m + P_i H^T R^-1 (z - h(x_lin) + H (x_lin - m)) (linearized at
// the prior, optionally iterated), monitors its consistency and hands its information increments to the
// master.
#pragma once

#include <Eigen/Cholesky>
#include <memory>
#include <vector>

#include "dkff_localization/core/association.h"
#include "dkff_localization/core/consistency_monitor.h"
#include "dkff_localization/core/gating.h"
#include "dkff_localization/core/information_update.h"
#include "dkff_localization/core/local_filter_config.h"
#include "dkff_localization/core/measurement_model.h"
#include "dkff_localization/core/motion_model.h"

namespace dkff_localization {
namespace core {

/// The master prior of one epoch as every local filter sees it (the feedback of Fig. 10).
template <int N>
struct FeedbackPrior {
  using VectorN = Eigen::Matrix<double, N, 1>;
  using MatrixN = Eigen::Matrix<double, N, N>;
  double t_s = 0.0;
  VectorN m;         ///< prior mean
  MatrixN M;         ///< prior covariance
  Vector m_dynamic;  ///< m as a dynamic vector, for MeasurementModel::evaluate
};

/// What a local filter hands to the master at an epoch: its information increments. With P_i^-1 = M^-1 + Y
/// and x_i = m + P_i y, eq 21 becomes P^-1 = M^-1 + sum Y_i, x = m + P sum y_i (MasterFilter::fuse). Both
/// point into the local filter's own storage and stay valid until its next update (no copy per epoch).
template <int N>
struct LocalContribution {
  const Eigen::Matrix<double, N, N>* Y = nullptr;  ///< sum H^T R^-1 H at the final linearization point
  const Eigen::Matrix<double, N, 1>* y = nullptr;  ///< sum H^T R^-1 (z - h(x_lin) + H (x_lin - m))
};

/// The fusion-time state of a local filter that re-filtering restores.
struct LocalFilterSnapshot {
  LocalFilterStats stats;
  ConsistencyMonitor::Timers timers;
  bool has_support = false;
  double support_time_s = 0.0;
  Matrix support_information;  // Y of the last update this filter contributed
};

template <int N>
class LocalFilter {
 public:
  using VectorN = Eigen::Matrix<double, N, 1>;
  using MatrixN = Eigen::Matrix<double, N, N>;
  using Snapshot = LocalFilterSnapshot;

  LocalFilter(const LocalFilterConfig& config, int state_size);

  /// Processes this filter's measurements of the epoch at prior.t_s. Returns true when it contributes `out`
  /// to the master (some measurement was used and the filter is not excluded). Never throws, never produces
  /// NaN.
  bool update(const FeedbackPrior<N>& prior, const MotionModel& model,
              const std::vector<const Measurement*>& measurements, LocalContribution<N>& out);

  const LocalFilterConfig& config() const { return config_; }
  const LocalFilterStats& stats() const { return stats_; }
  /// Fills out in place (no allocation once its matrix has the right size).
  void snapshot(Snapshot& out) const;
  /// Back to the snapshot taken before the epoch at t_s (re-filtering).
  void restore(const Snapshot& s, double t_s);
  /// Forgets the monitor state (the counters are kept).
  void resetMonitor();

  /// Excluded for max_exclusion_time_s without interruption (see LocalFilterConfig).
  bool wantsForcedReadmission(double t_s) const;
  /// The information this filter's measurements carry at the prior, ungated (nearest valid candidate), and
  /// the state shift that would fit them exactly, dx_full = Y^+ y (minimum norm in the observed subspace).
  /// False when none can be evaluated. Changes no statistics.
  bool probe(const FeedbackPrior<N>& prior, const MotionModel& model,
             const std::vector<const Measurement*>& measurements, MatrixN& Y, VectorN& dx_full);
  void forceReadmission(double t_s);
  /// Y of the last update this filter contributed to the master, and when (for the support test).
  bool hasSupport() const { return has_support_; }
  double supportTime() const { return support_time_s_; }
  const MatrixN& supportInformation() const { return Y_[1 - work_]; }

 private:
  struct Workspace {  // per measurement dimension, so that nothing reallocates in steady state
    Vector h, r;      // h(x), residual z - h
    Matrix H;         // Jacobian
    Matrix R_model;   // the model's error covariance (evaluateAtPrior), empty for none
    Matrix R_total;   // the measurement's R + R_model, where R_model is not empty
  };
  /// The noise covariance to use for m as last evaluated into w: R, or R + R_model.
  static ConstMatrixRef noise(const Measurement& m, const Workspace& w) {
    if (w.R_model.size() == 0) return m.R;
    return w.R_total;
  }
  struct Accepted {  // a gated measurement with its associated model
    const Measurement* measurement;
    const MeasurementModel* model;
  };
  Workspace& workspace(int dim);
  /// Evaluates mm at x (linearizing at the prior of covariance M) into the workspace of its dimension (h, H,
  /// r) and prepares gathered_ from it. False if not evaluable (h undefined, sizes, non-finite values, R not
  /// positive definite).
  bool evaluateInto(const Measurement& m, const MeasurementModel& mm, const StateIndex& idx, const Vector& x,
                    const MatrixN& M);
  /// Evaluates the model at the prior mean; d2 = r^T S^-1 r with S = H M H^T + R. False if not evaluable.
  bool score(const FeedbackPrior<N>& prior, const MotionModel& model, const Measurement& m,
             const MeasurementModel& mm, double& d2);
  /// Adds H^T R^-1 H to Y and H^T R^-1 (r + H dx_lin) to y, and r^T R^-1 r to r_Rinv_r, with h, H evaluated
  /// at x_lin (or, with reuse, as score() left them at the prior). False if not evaluable.
  bool accumulate(const Measurement& m, const MeasurementModel& mm, const StateIndex& idx,
                  const Vector& x_lin, const MatrixN& M, const VectorN& dx_lin, bool reuse, MatrixN& Y,
                  VectorN& y, double& r_Rinv_r);

  LocalFilterConfig config_;
  int state_size_;
  ChiSquareGate gate_;
  ChiSquareGate association_gate_;  // the gate itself, or 0.999 when gating is disabled
  ChiSquareGate consistency_gate_;
  ConsistencyMonitor monitor_;
  LocalFilterStats stats_;
  std::vector<Workspace> workspaces_;
  std::vector<Accepted> accepted_;
  std::vector<CandidateScore> scores_;
  Vector x_lin_;
  MatrixN Y_[2];  // Y_[work_]: the update's information; Y_[1 - work_]: the support information
  int work_ = 0;
  MatrixN Y_next_;
  VectorN y_, y_next_, dx_, dx_next_;
  GatheredMeasurement<N> gathered_;  // the measurement last evaluated (score() -> accumulate() reuse)
  SparseJacobian sparse_;            // H of a model with evaluateSparse()
  bool has_support_ = false;
  double support_time_s_ = 0.0;
};

}  // namespace core
}  // namespace dkff_localization
