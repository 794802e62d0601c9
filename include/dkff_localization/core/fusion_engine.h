// One fusion epoch of the DKFF for a fixed state size (the master filter and its local filters), behind a
// size-independent interface: Dkff (time ordering, history) uses it; fixed-size Eigen types for the 13 and 7
// states of Filter3D/Filter2D keep the hot path free of heap allocation.
#pragma once

#include <memory>
#include <vector>

#include "dkff_localization/core/local_filter.h"
#include "dkff_localization/core/local_filter_config.h"
#include "dkff_localization/core/measurement_model.h"
#include "dkff_localization/core/motion_model.h"

namespace dkff_localization {
namespace core {

class FusionEngine {
 public:
  virtual ~FusionEngine() = default;

  virtual int addLocalFilter(const LocalFilterConfig& config) = 0;
  virtual int numLocalFilters() const = 0;
  virtual const LocalFilterStats& stats(int id) const = 0;

  /// Sets the master estimate (P repaired to SPD). False when sizes or values are unusable.
  virtual bool setState(double t_s, const Vector& x, const Matrix& P) = 0;
  /// Copies the master estimate out (no allocation once x and P have the right size).
  virtual void getState(double& t_s, Vector& x, Matrix& P) const = 0;

  /// One epoch at t_s: predict the master, feed it back, update the local filters that have measurements
  /// (per_filter[id]), fuse the contributing ones (eq 21). Returns false when the fusion failed (the master
  /// then keeps its prediction).
  virtual bool processEpoch(double t_s, const std::vector<std::vector<const Measurement*>>& per_filter) = 0;

  virtual void snapshot(std::vector<LocalFilterSnapshot>& out) const = 0;
  /// Restores the local filters saved before the epoch at t_s.
  virtual void restore(const std::vector<LocalFilterSnapshot>& in, double t_s) = 0;
  virtual void resetMonitors() = 0;

  /// An engine for model's state size: fixed-size for 13 and 7, dynamic otherwise.
  static std::unique_ptr<FusionEngine> create(std::shared_ptr<const MotionModel> model);
};

}  // namespace core
}  // namespace dkff_localization
