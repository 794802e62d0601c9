// LocalizerCore: the wait while the heading is lost (docs/ROBUSTNESS.md, multi-host link cut). After seconds
// without any input the prediction's yaw stddev grows far beyond what a linearized update can use (18 rad after
// 10 s of the demo drive; a car's real heading after 10 s unobserved is unknown to a radian or more too). The
// position's uncertainty is then almost entirely that of the heading, so the first GPS fix (through the
// predicted position-yaw correlation) or map feature collapses the yaw variance around the predicted, wrong
// heading, and the estimate drives off confidently. A direct heading measurement then re-initializes the
// heading; the rest waits (its yaw rates still feed the track) for a re-initialization from the GPS track driven since, which
// needs only as much track as the heading's accuracy asks (reinitializer.cpp); the output is the prediction
// meanwhile.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <sstream>

#include "dkff_localization/ros/localizer_core.h"

namespace dkff_localization {

namespace {
/// [s] the shortest silence after which a yaw stddev over the limit counts as a lost heading.
constexpr double kMinSilenceForHeadingLoss_s = 0.5;
/// Bound of the stamps kept while queued in the filter (a 1 kHz IMU seconds behind needs thousands).
constexpr std::size_t kMaxReceivedStamps = 100000;

/// The row of a measurement that measures the heading directly (a pose, a dual-antenna GNSS heading, an IMU
/// orientation's yaw), or -1, asked of its own model at the predicted state x: the row that turns one to one
/// with the heading when the yaw and the map-frame velocity turn together (as the prediction turns them, paper
/// eq 5). Every other measurement waits, the body-frame ones too: odometry speeds and IMU yaw rates fused right
/// after a 10 s silence collapsed the 17.6 rad yaw stddev to 0.006-0.04 rad at a heading 1.2-2.1 rad wrong
/// (scripts/link_cut_replay, docs/ROBUSTNESS.md), although a body-frame h is unchanged by that turn: the
/// linearization at such a covariance does not hold.
int headingRow(const core::Measurement& m, const core::Vector& x, const core::StateIndex& idx) {
  if (m.candidates.size() != 1) return -1;  // associated by the position
  const core::MeasurementModel& model = *m.candidates.front();
  core::Vector h0, h, r;
  core::Matrix H;
  if (!model.evaluate(x, idx, h0, H) || !h0.allFinite()) return -1;
  std::uint32_t rows = ~0u;  // the rows that follow both turns (two: one proportional to the yaw by chance is not)
  for (const double turn_rad : {0.3, -0.7}) {
    core::Vector xs = x;
    xs(idx.yaw) = core::wrapAngle(x(idx.yaw) + turn_rad);
    const double c = std::cos(turn_rad), s = std::sin(turn_rad);
    xs(idx.vx) = c * x(idx.vx) - s * x(idx.vy);
    xs(idx.vy) = s * x(idx.vx) + c * x(idx.vy);
    if (!model.evaluate(xs, idx, h, H)) return -1;
    model.residualInto(h, h0, r);
    std::uint32_t follows = 0;
    for (int i = 0; i < r.size() && i < 32; ++i) {
      if (std::abs(std::abs(r(i)) - std::abs(turn_rad)) < 1e-9) follows |= 1u << i;
    }
    rows &= follows;
  }
  for (int i = 0; i < 32; ++i) {
    if (rows & (1u << i)) return i;
  }
  return -1;
}

/// Whether a stream of such measurements keeps the heading known: its H touches the horizontal motion
/// (position, horizontal velocity, yaw or yaw rate). A steering angle (phi) or a road height (z) does not, so
/// they do not fill a silence (live, a steering backlog that covered the whole link cut hid it, and GPS was
/// fused at a heading unobserved for 10 s).
bool informsHeading(const core::Measurement& m, const core::Vector& x, const core::StateIndex& idx) {
  if (m.candidates.empty()) return false;
  core::Vector h;
  core::Matrix H;
  if (!m.candidates.front()->evaluate(x, idx, h, H) || !H.allFinite()) return false;
  for (const int col : {idx.x, idx.y, idx.vx, idx.vy, idx.yaw, idx.yaw_rate}) {
    if (col >= 0 && col < H.cols() && H.col(col).cwiseAbs().maxCoeff() > 0.0) return true;
  }
  return false;
}

/// The predicted state (x, P at stamp_s) with the heading of a direct heading measurement m (row `row`): the
/// yaw moved by the measurement's innovation with its variance, the velocity turned with it, and P reduced to
/// its diagonal. A linear update would go through the prediction's position-yaw correlation, meaningless at a
/// lost heading: it moved the position tens of metres with a tight covariance
/// (test_heading_loss.cpp, ADirectHeadingMeasurementReinitializesTheLostHeading). The marginals are what is known.
InitialState withMeasuredHeading(double stamp_s, const core::Vector& x, const core::Matrix& P,
                                 const core::StateIndex& idx, const core::Measurement& m, int row) {
  const core::MeasurementModel& model = *m.candidates.front();
  core::Vector h, r;
  core::Matrix H;
  model.evaluate(x, idx, h, H);
  model.residualInto(m.z, h, r);
  const double turn_rad = r(row);
  InitialState s;
  s.stamp_s = stamp_s;
  s.x = x.head(idx.size);
  s.P = P.topLeftCorner(idx.size, idx.size).diagonal().asDiagonal();
  s.x(idx.yaw) = core::wrapAngle(x(idx.yaw) + turn_rad);
  const double c = std::cos(turn_rad), sn = std::sin(turn_rad);
  s.x(idx.vx) = c * x(idx.vx) - sn * x(idx.vy);
  s.x(idx.vy) = sn * x(idx.vx) + c * x(idx.vy);
  s.P(idx.vx, idx.vx) = s.P(idx.vy, idx.vy) = 0.5 * (P(idx.vx, idx.vx) + P(idx.vy, idx.vy));  // turned
  s.P(idx.yaw, idx.yaw) = m.R(row, row);
  return s;
}
}  // namespace

bool LocalizerCore::holdWhileHeadingLost(InputSlot& slot, Conversion& c, double t_s, double now_s) {
  const double max_yaw_stddev_rad = params_.robustness.max_heading_stddev_rad;
  if (max_yaw_stddev_rad <= 0.0) return false;
  // The silence before t_s: since the newest measurement that informs the heading received with an earlier
  // stamp (fused, or still
  // queued: a loaded node fuses in batches, seconds behind, and the prediction from the filter time would
  // overstate the uncertainty), or since the filter time. Not "while nothing newer was received": after a
  // link cut the inputs' backlogs arrive out of step (one input's present messages while another's from the
  // cut are still coming), and the hole in the streams is the silence (multihost_link_cut: missed that way,
  // the odometry and IMU after the hole collapsed the heading, 12-43 m off with a 0.2-0.6 m stddev).
  // A yaw stddev over the limit without a silence is the configured prior (initialization or set_pose), not a
  // loss: from a fused heading it takes seconds of prediction to pass the limit.
  const double filter_s = dkff_->time();
  received_stamps_.erase(received_stamps_.begin(), received_stamps_.lower_bound(filter_s));
  double previous_s = filter_s;
  if (auto it = received_stamps_.lower_bound(t_s); it != received_stamps_.begin()) {
    previous_s = std::max(previous_s, *std::prev(it));
  }
  const bool informs = std::any_of(c.measurements.begin(), c.measurements.end(), [&](const core::Measurement& m) {
    return informsHeading(m, dkff_->state(), stateIndex());
  });
  if (informs) received_stamps_.insert(t_s);
  if (received_stamps_.size() > kMaxReceivedStamps) received_stamps_.erase(received_stamps_.begin());
  if (!heading_lost_since_s_ && t_s - previous_s < kMinSilenceForHeadingLoss_s) return false;
  // A backlog's message from before the hole is fused as usual and does not end the loss, although its short
  // prediction stays below the limit (live, ending it there let the messages after the hole in again: 118-300 m
  // off with a 15 m stddev). From before the hole: not after its start. Another connection's message inside
  // the hole but before the one that revealed it waits as well (live, with the older part of the backlog
  // dropped as late, odometry and IMU from the hole's last 0.04 s were fused at its 20 rad yaw stddev, and the
  // estimate drove off 7-151 m with a 0.4 m stddev).
  if (heading_lost_since_s_ && t_s < heading_track_from_s_) return false;
  // A hole after measurements still queued (a backlog): the filter fuses those first, so that the prediction
  // spans the hole only (judged from the filter time, a 0.7 s hole inside a live backlog read as 12.6 rad).
  if (!heading_lost_since_s_ && previous_s > dkff_->time() + 1e-6) dkff_->processUntil(previous_s);
  core::Vector x;
  core::Matrix P;
  predictedAt(t_s, x, P);
  const double yaw_stddev_rad = std::sqrt(std::max(P(stateIndex().yaw, stateIndex().yaw), 0.0));
  if (!(yaw_stddev_rad > max_yaw_stddev_rad)) {
    heading_lost_since_s_.reset();  // a pose request or a heading measurement brought it back
    return false;
  }
  if (!heading_lost_since_s_) {
    heading_lost_since_s_ = t_s;
    heading_track_from_s_ = previous_s + 1e-6;  // after the last stamp before the silence: never across it
    std::ostringstream s;
    s << "heading lost: yaw stddev " << yaw_stddev_rad << " rad at t = " << t_s << " s, "
      << t_s - previous_s << " s after the measurement before it; inputs wait for a "
      << "re-initialization from the GPS track";
    log(LogLevel::kError, s.str());
  }
  // A direct heading measurement re-initializes the heading (withMeasuredHeading); the rest of its message is
  // fused after it. Everything else waits.
  for (auto it = c.measurements.begin(); it != c.measurements.end(); ++it) {
    const int row = headingRow(*it, x, stateIndex());
    if (row < 0) continue;
    InitialState s = withMeasuredHeading(std::max(t_s, dkff_->time()), x, P, stateIndex(), *it, row);
    c.measurements.erase(it);
    std::ostringstream why;
    why << "the heading was lost (yaw stddev above " << max_yaw_stddev_rad << " rad since t = "
        << *heading_lost_since_s_ << " s); heading from its measurement, the rest from the prediction";
    reinitialize(slot, s, why.str(), now_s, "from a heading measurement (re-initialization)");
    return c.measurements.empty();
  }
  if (slot.reinit) {
    std::string problem;
    // The fixes of the silence count (a link's backlog: dropped as late, but they still feed the track), and
    // the track is the newest one: live, the first 0.5 s after a 10 s cut left only 0.6-1.1 s of the 2 s
    // the fusion has to be back in, most of it waiting for the TCP retransmission.
    if (auto s = slot.reinit->trackSince(heading_track_from_s_, &problem)) {
      std::ostringstream why;
      why << "the heading was lost (yaw stddev above " << max_yaw_stddev_rad << " rad since t = "
          << *heading_lost_since_s_ << " s)";
      reinitialize(slot, *s, why.str(), now_s);
      return true;  // this fix ended the track: it is not fused a second time
    }
  }
  const std::size_t held = c.measurements.size();
  slot.stats.waiting += held;
  std::ostringstream why;
  why << "waiting for the heading: yaw stddev " << yaw_stddev_rad << " rad > robustness.max_heading_stddev ("
      << (slot.reinit ? "re-initialization from this input's track" : "GPS re-initialization or a pose request")
      << ")";
  slot.stats.last_problem = why.str();
  warn(slot, WarnKind::kWaiting, slot.stats.last_problem, now_s);
  return true;
}

}  // namespace dkff_localization
