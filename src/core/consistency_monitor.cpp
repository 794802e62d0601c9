#include "dkff_localization/core/consistency_monitor.h"

namespace dkff_localization {
namespace core {

ConsistencyMonitor::ConsistencyMonitor(const Config& config) : config_(config) {}

bool ConsistencyMonitor::record(double t_s, bool consistent) {
  Timers& s = timers_;
  if (consistent) {
    s.inconsistent_running = false;
    if (!s.consistent_running) s.consistent_running = true, s.consistent_since_s = t_s;
    if (s.excluded && t_s - s.consistent_since_s >= config_.readmission_time_s) s.excluded = false;
  } else {
    s.consistent_running = false;
    if (!s.inconsistent_running) s.inconsistent_running = true, s.inconsistent_since_s = t_s;
    if (config_.fault_exclusion && !s.excluded && t_s - s.inconsistent_since_s >= config_.exclusion_time_s) {
      s.excluded = true;
      s.excluded_since_s = t_s;
      ++s.exclusions;
    }
  }
  return s.excluded;
}

void ConsistencyMonitor::forceReadmission(double t_s) {
  timers_.excluded = false;
  timers_.inconsistent_running = false;
  timers_.consistent_running = true;
  timers_.consistent_since_s = t_s;
  ++timers_.forced_readmissions;
}

void ConsistencyMonitor::addNis(double t_s, double nis, int dof) {
  if (dof > 0 && std::isfinite(nis)) {
    window_.push_back(NisSample{t_s, nis, dof});
    nis_sum_ += nis;
    dof_sum_ += dof;
  }
  while (!window_.empty() && window_.front().t_s < t_s - config_.nis_window_s) {
    nis_sum_ -= window_.front().nis;
    dof_sum_ -= window_.front().dof;
    window_.pop_front();
  }
  if (window_.empty()) nis_sum_ = 0.0, dof_sum_ = 0;  // no drift of the running sums
}

double ConsistencyMonitor::nisAverage() const { return dof_sum_ > 0 ? nis_sum_ / dof_sum_ : 0.0; }

void ConsistencyMonitor::rewind(const Timers& timers, double t_s) {
  timers_ = timers;
  while (!window_.empty() && window_.back().t_s >= t_s) {
    nis_sum_ -= window_.back().nis;
    dof_sum_ -= window_.back().dof;
    window_.pop_back();
  }
  if (window_.empty()) nis_sum_ = 0.0, dof_sum_ = 0;
}

void ConsistencyMonitor::clear() {
  timers_ = Timers();
  window_.clear();
  nis_sum_ = 0.0;
  dof_sum_ = 0;
}

}  // namespace core
}  // namespace dkff_localization
