// The decentralized Kalman filter with feedback (paper section V): one local filter per input, a master
// filter that fuses their information-form posteriors (eq 19-21), the fused prior (m, M) fed back at every
// epoch, and time ordering with exact re-filtering of out-of-order measurements inside a window.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "dkff_localization/core/local_filter_config.h"
#include "dkff_localization/core/measurement_model.h"
#include "dkff_localization/core/motion_model.h"

namespace dkff_localization {
namespace core {

struct DkffConfig {
  double out_of_order_window_s = 0.5;  ///< [s] older measurements are dropped and counted
  double epoch_tolerance_s = 1e-6;     ///< [s] measurements this close in time fuse in one epoch
  std::size_t max_queued =
      100000;  ///< queued (not yet fused) measurements beyond this are dropped and counted

  /// Empty when usable, else a message naming the first bad field.
  std::string validate() const;
};

/// Filter-wide counters.
struct DkffStatistics {
  std::uint64_t epochs = 0;     ///< fusion epochs processed (re-filtered ones counted again)
  std::uint64_t refilters = 0;  ///< rewinds caused by out-of-order measurements
  std::uint64_t dropped_queue_full = 0;
  std::uint64_t fusion_failures = 0;  ///< epochs whose fused information matrix was not positive definite
  std::size_t history_epochs = 0;     ///< epochs currently kept for re-filtering
  std::size_t queued = 0;             ///< measurements waiting for processUntil
};

class Dkff {
 public:
  /// Throws std::invalid_argument for a null model or a config that fails validate().
  explicit Dkff(std::shared_ptr<const MotionModel> model, const DkffConfig& config = DkffConfig());
  ~Dkff();

  /// Adds a local filter and returns its id (0, 1, ...). Throws std::invalid_argument when config.validate()
  /// fails.
  int addLocalFilter(const LocalFilterConfig& config);
  std::size_t numLocalFilters() const;
  const LocalFilterConfig& localFilterConfig(int id) const;
  const LocalFilterStats& stats(int id) const;

  /// (Re)starts the filter at time t_s with state x and covariance P (symmetrized, repaired to positive
  /// definite); clears queued data and history. Returns false (nothing changed) for wrong sizes or non-finite
  /// values.
  bool initialize(double t_s, const Vector& x, const Matrix& P);
  /// Forgets the state, queued data and history (statistics are kept).
  void reset();
  bool initialized() const;

  /// Queues a measurement for local filter `id` at time t_s. Returns false when it is dropped (not
  /// initialized, or older than the out-of-order window; counted in stats().dropped_late) or invalid
  /// (counted).
  bool addMeasurement(int id, double t_s, const Measurement& m);
  /// The same without copying m.
  bool addMeasurement(int id, double t_s, Measurement&& m);

  /// Fuses every queued measurement with stamp <= t_s in stamp order, one epoch per distinct stamp: predict
  /// the master to the stamp, feed (m, M) back, update the local filters that have data, fuse them in the
  /// master. A measurement queued behind the current time (inside the window) rewinds to the saved state
  /// before it and re-filters everything after it. Does not predict past the last fused stamp.
  void processUntil(double t_s);

  /// The fused estimate predicted to t_s (>= time()) without changing the filter.
  void predicted(double t_s, Vector& x, Matrix& P) const;

  double time() const;
  const Vector& state() const;
  const Matrix& covariance() const;
  const MotionModel& motionModel() const;
  const DkffStatistics& statistics() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace core
}  // namespace dkff_localization
