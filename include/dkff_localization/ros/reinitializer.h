// "Never lost for good" (docs/ROBUSTNESS.md): when the fused estimate stays inconsistent with a GPS input
// (its fixes gated or its filter excluded for robustness.reinitialize_after seconds) while the fixes agree
// with each other (a straight or gently curved track), the filter is re-initialized from the GPS track the
// way it started (Initializer, gps mode: position from the last fix, heading from the track).
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "dkff_localization/ros/initializer.h"

namespace dkff_localization {

class Reinitializer {
 public:
  /// after_s: robustness.reinitialize_after (0 = never); idx: the vehicle state (without time offsets).
  Reinitializer(const InitializationParams& params, const core::StateIndex& idx, double after_s);

  /// Forgets the track and the inconsistency timer (a reset or a new initialization).
  void reset();
  /// A yaw rate [rad/s] of an odometry or IMU input (carries the track's heading to its end).
  void addYawRate(double stamp_s, double yaw_rate_radps);
  /// A GPS fix in the map frame (every fix, whether the filter fuses it or not).
  void addFix(double stamp_s, const GpsFixInMap& fix);

  /// After an update, with the GPS local filter's counters: returns the state to re-initialize at when the
  /// filter has been inconsistent with GPS (new fixes gated or excluded, none used) for after_s and the
  /// track of fixes is self-consistent; `why` then says so.
  std::optional<InitialState> check(double now_s, std::uint64_t used, std::uint64_t rejected_gate, bool excluded,
                                    std::string* why);

  /// The state from the newest track made of fixes stamped since_s or later (the heading was lost at since_s:
  /// older fixes belong to the track before it), if it is self-consistent and heading_distance long or, when
  /// shorter, its line fit already gives the heading to initialization.yaw_stddev.
  std::optional<InitialState> trackSince(double since_s, std::string* problem) const {
    return fromTrack(since_s, problem);
  }

  /// Seconds the estimate has been inconsistent with GPS so far (0 when consistent).
  double inconsistentFor(double now_s) const { return inconsistent_since_s_ ? now_s - *inconsistent_since_s_ : 0.0; }

 private:
  struct Fix {
    double stamp_s;
    GpsFixInMap fix;
  };
  /// The state from the newest track at least heading_distance long (of fixes stamped since_s or later), if
  /// its fixes agree with each other.
  std::optional<InitialState> fromTrack(double since_s, std::string* problem) const;

  InitializationParams params_;
  core::StateIndex idx_;
  double after_s_;
  std::deque<Fix> fixes_;
  std::deque<std::pair<double, double>> yaw_rates_;
  std::uint64_t last_used_ = 0, last_rejected_ = 0;
  std::optional<double> inconsistent_since_s_;
};

}  // namespace dkff_localization
