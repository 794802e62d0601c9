// The decentralized Kalman filter with feedback (paper section V): one local filter per input, a master filter
// that fuses their information-form posteriors (eq 19-21), the fused prior (m, M) fed back at every epoch, and
// time ordering with exact re-filtering of out-of-order measurements inside a window.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "dkff_localization/core/measurement_model.h"
#include "dkff_localization/core/motion_model.h"

namespace dkff_localization {
namespace core {

struct LocalFilterConfig {
  std::string name;
  double gate_probability = 0.999;  ///< chi-square quantile of the per-measurement Mahalanobis gate; <= 0 disables
  int max_iterations = 1;           ///< iterated linearization about the local posterior (1 = plain EKF update)
  bool fault_exclusion = true;      ///< exclude the filter while it is inconsistent with the master
  double consistency_probability = 0.999;  ///< chi-square quantile of the local-vs-master test
  double exclusion_time_s = 2.0;    ///< [s] continuously inconsistent this long -> excluded
  double readmission_time_s = 2.0;  ///< [s] continuously consistent this long -> re-admitted
  double nis_window_s = 5.0;        ///< [s] window of the running average NIS
};

struct LocalFilterStats {
  double last_stamp_s = 0.0;
  std::uint64_t used = 0;
  std::uint64_t rejected_gate = 0;     ///< outside the gate, or ambiguous association
  std::uint64_t rejected_invalid = 0;  ///< h(x) undefined, non-finite values, bad covariance
  std::uint64_t dropped_late = 0;      ///< older than the out-of-order window
  double nis = 0.0;                    ///< NIS of the last update
  double nis_average = 0.0;            ///< windowed mean of NIS / dof (about 1 when consistent)
  double consistency = 0.0;            ///< local-vs-master statistic of the last update
  bool excluded = false;
};

struct DkffConfig {
  double out_of_order_window_s = 0.5;  ///< [s] older measurements are dropped and counted
  double epoch_tolerance_s = 1e-6;     ///< [s] measurements this close in time fuse in one epoch
};

class Dkff {
 public:
  explicit Dkff(std::shared_ptr<const MotionModel> model, const DkffConfig& config = DkffConfig());
  ~Dkff();

  /// Adds a local filter and returns its id (0, 1, ...).
  int addLocalFilter(const LocalFilterConfig& config);
  std::size_t numLocalFilters() const;
  const LocalFilterConfig& localFilterConfig(int id) const;
  const LocalFilterStats& stats(int id) const;

  /// (Re)starts the filter at time t_s with state x and covariance P; clears queued data and history.
  void initialize(double t_s, const Vector& x, const Matrix& P);
  /// Forgets the state, queued data and history (statistics are kept).
  void reset();
  bool initialized() const;

  /// Queues a measurement for local filter `id` at time t_s. Returns false when it is dropped (not initialized,
  /// or older than the out-of-order window; counted in stats().dropped_late) or invalid (counted).
  bool addMeasurement(int id, double t_s, const Measurement& m);

  /// Fuses every queued measurement with stamp <= t_s in stamp order, one epoch per distinct stamp: predict the
  /// master to the stamp, feed (m, M) back, update the local filters that have data, fuse them in the master.
  /// A measurement queued behind the current time (inside the window) rewinds to the saved state before it
  /// and re-filters everything after it. Does not predict past the last fused stamp.
  void processUntil(double t_s);

  /// The fused estimate predicted to t_s (>= time()) without changing the filter.
  void predicted(double t_s, Vector& x, Matrix& P) const;

  double time() const;
  const Vector& state() const;
  const Matrix& covariance() const;
  const MotionModel& motionModel() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace core
}  // namespace dkff_localization
