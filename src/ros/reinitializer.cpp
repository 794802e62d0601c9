// Re-initialization from a self-consistent GPS track while the estimate disagrees with it (reinitializer.h).
#include "dkff_localization/ros/reinitializer.h"

#include <cmath>
#include <limits>
#include <sstream>

namespace dkff_localization {

namespace {
/// [m] the tightest curve a track may follow and still count as self-consistent (its sagitta L^2 / (8 r) is
/// allowed as deviation from the fitted line, besides three fix standard deviations).
constexpr double kMinCurveRadiusM = 10.0;
/// [s] the longest interval between consecutive fixes of one track (10 Hz GPS losing a few fixes stays within).
constexpr double kMaxFixGapS = 1.0;
}  // namespace

Reinitializer::Reinitializer(const InitializationParams& params, const core::StateIndex& idx, double after_s)
    : params_(params), idx_(idx), after_s_(after_s) {
  params_.heading_from_imu.clear();  // the heading comes from the track, never from a stale IMU attitude
}

void Reinitializer::reset() {
  fixes_.clear();
  yaw_rates_.clear();
  inconsistent_since_s_.reset();
}

void Reinitializer::addYawRate(double stamp_s, double yaw_rate_radps) {
  if (after_s_ <= 0.0 || !std::isfinite(stamp_s) || !std::isfinite(yaw_rate_radps)) return;
  yaw_rates_.emplace_back(stamp_s, yaw_rate_radps);
  while (!yaw_rates_.empty() && yaw_rates_.front().first < stamp_s - params_.max_heading_time_s) yaw_rates_.pop_front();
}

void Reinitializer::addFix(double stamp_s, const GpsFixInMap& fix) {
  if (after_s_ <= 0.0) return;
  if (!fixes_.empty() && stamp_s <= fixes_.back().stamp_s) fixes_.clear();  // back in time: a new track
  fixes_.push_back({stamp_s, fix});
  while (fixes_.size() > 1 && fixes_.front().stamp_s < stamp_s - params_.max_heading_time_s) fixes_.pop_front();
}

std::optional<InitialState> Reinitializer::check(double now_s, std::uint64_t used, std::uint64_t rejected_gate,
                                                 bool excluded, std::string* why) {
  if (after_s_ <= 0.0) return std::nullopt;
  // Counters that changed at all (a reset of the filter starts them again).
  const bool fused = used != last_used_ && !excluded;
  const bool refused = rejected_gate != last_rejected_ || excluded;
  last_used_ = used, last_rejected_ = rejected_gate;
  if (fused) {
    inconsistent_since_s_.reset();
    return std::nullopt;
  }
  if (!refused) return std::nullopt;  // no new GPS verdict: the timer neither starts nor stops
  if (!inconsistent_since_s_) inconsistent_since_s_ = now_s;
  if (now_s - *inconsistent_since_s_ < after_s_) return std::nullopt;
  std::string problem;
  auto s = fromTrack(-std::numeric_limits<double>::infinity(), &problem);
  if (!s) return std::nullopt;
  if (why) {
    std::ostringstream t;
    t << "the estimate was inconsistent with GPS for " << now_s - *inconsistent_since_s_
      << " s (fixes gated or the GPS filter excluded) while the fixes agree with each other";
    *why = t.str();
  }
  reset();
  return s;
}

std::optional<InitialState> Reinitializer::fromTrack(double since_s, std::string* problem) const {
  std::size_t oldest = 0;
  while (oldest < fixes_.size() && fixes_[oldest].stamp_s < since_s) ++oldest;
  // Never across a hole in the fixes (a link cut's backlog may hold the cut's first and last seconds only): the
  // newest stretch without one.
  for (std::size_t i = fixes_.size(); i > oldest + 1; --i) {
    if (fixes_[i - 1].stamp_s - fixes_[i - 2].stamp_s > kMaxFixGapS) {
      oldest = i - 1;
      break;
    }
  }
  if (fixes_.size() - oldest < 3) return std::nullopt;
  // The newest suffix of the track that is heading_distance long.
  const core::Vector3& last = fixes_.back().fix.antenna_map_m;
  std::size_t first = fixes_.size();
  while (first > oldest && (fixes_[first - 1].fix.antenna_map_m - last).head<2>().norm() < params_.heading_distance_m) {
    --first;
  }
  // Shorter than heading_distance: the whole track since since_s, accepted when its heading is already known
  // to the initial yaw stddev (initialization.yaw_stddev) after a lost heading, where every metre costs time.
  // A re-initialization from an older estimate (check(), since_s = -inf) waited 8 s anyway: the full length.
  const bool short_track = first == oldest;
  if (short_track && !std::isfinite(since_s)) return std::nullopt;
  if (!short_track) --first;
  if (fixes_.size() - first < 3) return std::nullopt;

  // Self-consistency: every fix close to the chord of the track (up to a curve's sagitta and its noise).
  const core::Vector2 a = fixes_[first].fix.antenna_map_m.head<2>(), b = last.head<2>();
  const double length_m = (b - a).norm();
  if (!(length_m > 0.0)) return std::nullopt;  // standing: no heading in the track
  const core::Vector2 along = (b - a) / length_m;
  const double sagitta_m = length_m * length_m / (8.0 * kMinCurveRadiusM);
  for (std::size_t i = first; i < fixes_.size(); ++i) {
    const core::Vector2 d = fixes_[i].fix.antenna_map_m.head<2>() - a;
    const double across_m = std::abs(along.x() * d.y() - along.y() * d.x());
    const double sigma_m = std::sqrt(std::max(fixes_[i].fix.covariance_m2.topLeftCorner<2, 2>().trace(), 0.0));
    if (across_m > 3.0 * sigma_m + sagitta_m) {
      if (problem) *problem = "the GPS track is not self-consistent";
      return std::nullopt;
    }
  }
  Initializer init(params_, idx_);
  if (short_track) init.acceptShorterTrack(params_.yaw_stddev_rad);
  for (const auto& w : yaw_rates_) init.addYawRate(w.first, w.second);
  std::optional<InitialState> s;
  for (std::size_t i = first; i < fixes_.size(); ++i) {
    if (auto next = init.addGpsFix(fixes_[i].stamp_s, fixes_[i].fix)) s = next;
  }
  return s;
}

}  // namespace dkff_localization
