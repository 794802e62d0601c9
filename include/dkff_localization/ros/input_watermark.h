// How far the filter may fuse so that no input's next message arrives older than what is fused: up to just
// before the next message due from each input that is still delivering. With it the estimate does not depend
// on how messages of different topics interleave on the way (a fast `rosbag play`, a loaded machine): every
// measurement is fused in time order, as dkff_replay fuses a bag (docs/PERFORMANCE.md, "Any replay
// speed"). Without it the filter fuses up to the clock and re-filters late measurements within
// out_of_order_window, which keeps the output's latency lowest on live data.
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

namespace dkff_localization {

class InputWatermark {
 public:
  /// patience_s [s of wall time]: an input from which nothing arrived for this long has stopped (or did not
  /// start with the first message of any input) and no longer holds the fusion back. Wall time, not stamps: a stamp cannot tell a
  /// stopped input from a delayed one.
  InputWatermark(std::size_t inputs, double wall_s, double patience_s = 0.5);

  /// A measurement time t_s [s] (its stamp with the time offset) of input `input`, arrived at wall_s [s].
  void received(std::size_t input, double t_s, double wall_s);
  /// now_s, or earlier: half a period after the newest measurement of each input still delivering at wall_s
  /// (-infinity while one that has delivered nothing yet may still start).
  double fuseUntil(double now_s, double wall_s) const;
  /// Whether nothing arrived from any input for the patience at wall_s (a total silence: a link cut).
  bool silent(double wall_s) const;
  /// The fusion was released up to until_s [s] (fuseUntil, or the clock after a total silence).
  void released(double until_s);
  /// Whether a measurement at t_s arrives late: more than window_s before the furthest release. Nothing that
  /// old is fused any more, so it is dropped before it is converted: after a link cut the connections deliver
  /// the cut's TCP backlog, seconds of every input, in one burst (multihost_link_cut: 2.2 s without output
  /// while it was converted and fused, and a GPS backlog fused without the odometry's was confidently wrong).
  bool late(double t_s, double window_s) const { return t_s < released_s_ - window_s; }
  /// Forgets every input and the release, as at construction at wall_s.
  void reset(double wall_s);

 private:
  struct Input {
    double newest_s = -std::numeric_limits<double>::infinity();
    double period_s = 0.0;  ///< smoothed interval between its measurement times; 0 = not known yet
    double arrival_wall_s = 0.0;  ///< when its newest message arrived (before the first: the start)
  };
  std::vector<Input> inputs_;
  bool started_ = false;  ///< a message of any input since the construction or reset
  double released_s_ = -std::numeric_limits<double>::infinity();  ///< the furthest release [s]
  double patience_s_;
};

}  // namespace dkff_localization
