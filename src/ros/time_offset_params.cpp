// Per-input time-offset parameters (issue 8, docs/LATENCY.md). Flat keys on the input so that a misspelled
// one is reported like every other input key.
#include <cmath>

#include "dkff_localization/ros/parameters.h"

namespace dkff_localization {

void loadTimeOffsetParams(const ParamReader& r, InputParams& p) {
  p.time_offset_s = r.getDouble("time_offset", p.time_offset_s);
  if (!std::isfinite(p.time_offset_s) || std::abs(p.time_offset_s) > 10.0) {
    r.fail("time_offset", "must be a finite number of seconds in [-10, 10]");
  }
  p.estimate_time_offset = r.getBool("estimate_time_offset", p.estimate_time_offset);
  core::TimeOffsetConfig& c = p.time_offset_estimation;
  // The estimated part d is a correction to time_offset: its prior mean is 0 (seed a run with the last
  // estimate through time_offset), so the first-order time shift is only taken over the correction.
  c.prior_s = 0.0;
  c.prior_stddev_s = r.getPositive("time_offset_stddev", c.prior_stddev_s);
  c.bound_s = r.getPositive("time_offset_bound", c.bound_s);
  c.process_noise_s2_per_s = r.getNonNegative("time_offset_process_noise", c.process_noise_s2_per_s);
  if (c.bound_s < c.prior_stddev_s) r.fail("time_offset_bound", "must be >= time_offset_stddev");
}

}  // namespace dkff_localization
