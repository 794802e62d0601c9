#include "dkff_localization/ros/input_watermark.h"

#include <algorithm>
#include <cmath>

namespace dkff_localization {

namespace {
constexpr double kPeriodSmoothing = 0.1;  ///< weight of a new interval in the period estimate
}  // namespace

InputWatermark::InputWatermark(std::size_t inputs, double wall_s, double patience_s)
    : inputs_(inputs), patience_s_(patience_s) {
  reset(wall_s);
}

void InputWatermark::received(std::size_t input, double t_s, double wall_s) {
  if (input >= inputs_.size() || !std::isfinite(t_s)) return;
  if (!started_) {
    // Data flows: the others' patience counts from now (the node may have waited long for the bag).
    for (Input& other : inputs_) other.arrival_wall_s = wall_s;
    started_ = true;
  }
  Input& in = inputs_[input];
  in.arrival_wall_s = wall_s;
  if (t_s <= in.newest_s) return;  // out of order or a repeat: the newest stays
  if (std::isfinite(in.newest_s)) {
    const double interval_s = t_s - in.newest_s;
    in.period_s = in.period_s > 0.0 ? (1.0 - kPeriodSmoothing) * in.period_s + kPeriodSmoothing * interval_s
                                    : interval_s;
  }
  in.newest_s = t_s;
}

double InputWatermark::fuseUntil(double now_s, double wall_s) const {
  double limit_s = now_s;
  for (const Input& in : inputs_) {
    if (wall_s - in.arrival_wall_s > patience_s_) continue;
    // Its next measurement is due about one period after its newest: everything before half of that is safe
    // against the timing jitter of its stamps.
    limit_s = std::min(limit_s, in.newest_s + 0.5 * in.period_s);  // -inf + 0 before its first
  }
  return limit_s;
}

bool InputWatermark::silent(double wall_s) const {
  return std::all_of(inputs_.begin(), inputs_.end(),
                     [&](const Input& in) { return wall_s - in.arrival_wall_s > patience_s_; });
}

void InputWatermark::released(double until_s) {
  if (std::isfinite(until_s)) released_s_ = std::max(released_s_, until_s);
}

void InputWatermark::reset(double wall_s) {
  for (Input& in : inputs_) {
    in = Input();
    in.arrival_wall_s = wall_s;
  }
  started_ = false;
  released_s_ = -std::numeric_limits<double>::infinity();
}

}  // namespace dkff_localization
