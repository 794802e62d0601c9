// Configuration and statistics of one local filter of the DKFF (one per input). Included by dkff.h.
#pragma once

#include <cstdint>
#include <string>

namespace dkff_localization {
namespace core {

struct LocalFilterConfig {
  std::string name;
  double gate_probability =
      0.999;               ///< chi-square quantile of the per-measurement Mahalanobis gate; <= 0 disables
  int max_iterations = 1;  ///< iterated linearization about the local posterior (1 = plain EKF update)
  bool fault_exclusion = true;             ///< exclude the filter while it is inconsistent with the master
  double consistency_probability = 0.999;  ///< chi-square quantile of the local-vs-master test
  double exclusion_time_s = 2.0;           ///< [s] continuously inconsistent this long -> excluded
  double readmission_time_s = 2.0;         ///< [s] continuously consistent this long -> re-admitted
  double nis_window_s = 5.0;               ///< [s] window of the running average NIS
  /// [s] excluded this long while no other filter supports the master in the states this one observes (e.g. a
  /// GPS with only odometry besides it): the master covariance is inflated along this filter's measurements
  /// and it is re-admitted, so that a persistent offset is eventually accepted; <= 0: never.
  double max_exclusion_time_s = 10.0;

  /// Empty when usable, else a message naming the first bad field.
  std::string validate() const;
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

  // Added by the implementation (details of the counters above).
  std::uint64_t rejected_ambiguous = 0;  ///< the part of rejected_gate that was an ambiguous association
  std::uint64_t excluded_count = 0;      ///< measurements that passed the gate while the filter was excluded
  int consistency_dof = 0;               ///< degrees of freedom of `consistency`
  double consistency_threshold = 0.0;    ///< chi-square quantile `consistency` was compared with
  std::uint64_t exclusions = 0;          ///< how often the filter was excluded
  std::uint64_t forced_readmissions =
      0;  ///< re-admissions by max_exclusion_time_s (master covariance inflated)
};

}  // namespace core
}  // namespace dkff_localization
