// Checks of input messages and pose requests before they reach the filter (input_guard.h).
#include "dkff_localization/ros/input_guard.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "dkff_localization/ros/message_checks.h"

namespace dkff_localization {

std::uint64_t hashBytes(const std::uint8_t* data, std::size_t size) {
  // FNV-1a's step on 8 bytes at a time (a byte at a time was 3 % of a replay). Each step is a bijection of
  // the running hash, so two messages that differ in one word never collide; the last shift spreads the high
  // bits into the low ones that pick the set's bucket.
  std::uint64_t h = 1469598103934665603ull;
  std::size_t i = 0;
  for (; i + 8 <= size; i += 8) {
    std::uint64_t word;
    std::memcpy(&word, data + i, 8);
    h = (h ^ word) * 1099511628211ull;
  }
  for (; i < size; ++i) h = (h ^ data[i]) * 1099511628211ull;
  return h ^ (h >> 29);
}

std::uint64_t DuplicateFilter::key(double stamp_s, std::uint64_t hash) {
  return hash ^ (std::hash<double>()(stamp_s) * 0x9E3779B97F4A7C15ull);
}

bool DuplicateFilter::seenBefore(double stamp_s, std::uint64_t hash) {
  const std::uint64_t k = key(stamp_s, hash);
  if (keys_.count(k) > 0) return true;
  if (stamp_s > newest_s_) newest_s_ = stamp_s;
  // Forget what the window has passed (the filter drops those as late anyway) and keep the bound.
  while (!order_.empty() && (order_.front().stamp_s < newest_s_ - window_s_ || order_.size() >= max_entries_)) {
    keys_.erase(keys_.find(order_.front().key));
    order_.pop_front();
  }
  order_.push_back({stamp_s, k});
  keys_.insert(k);
  return false;
}

void DuplicateFilter::clear() {
  order_.clear();
  keys_.clear();
  newest_s_ = -1e300;
}

WarningThrottle::WarningThrottle(std::size_t inputs, double period_s)
    : period_s_(period_s),
      last_s_((inputs + 1) * static_cast<std::size_t>(WarnKind::kCount), std::numeric_limits<double>::quiet_NaN()) {}

bool WarningThrottle::allow(std::size_t input, WarnKind kind, double now_s) {
  const std::size_t kinds = static_cast<std::size_t>(WarnKind::kCount);
  const std::size_t i = std::min(input, last_s_.size() / kinds - 1) * kinds + static_cast<std::size_t>(kind);
  double& last = last_s_[i];
  // A clock that went back (bag loop) warns again at once.
  if (!std::isnan(last) && now_s - last < period_s_ && now_s >= last) return false;
  last = now_s;
  return true;
}

std::string sensorFrameProblem(const std::string& frame_id, const LocalizerParams& params) {
  const std::string f = normalizeFrame(frame_id);
  if (f.empty()) return std::string();  // each converter has its own rule for an empty frame
  if (f == params.map_frame || (!params.odom_frame.empty() && f == params.odom_frame)) {
    return "header.frame_id '" + f + "' is a world frame, not a sensor frame";
  }
  return std::string();
}

std::string poseRequestProblem(const InitialState& s, const core::StateIndex& idx, double now_s,
                               const LocalizerParams& params) {
  std::ostringstream why;
  if (now_s > 0.0 && s.stamp_s > now_s + params.time_jump_threshold_s) {
    why << "stamp " << s.stamp_s - now_s << " s ahead of the clock (more than time_jump_threshold = "
        << params.time_jump_threshold_s << " s); stamp it now or with 0";
    return why.str();
  }
  if (now_s > 0.0 && s.stamp_s < now_s - params.dkff.out_of_order_window_s) {
    why << "stamp " << now_s - s.stamp_s << " s older than the clock (more than out_of_order_window = "
        << params.dkff.out_of_order_window_s << " s): the measurements since then are gone; stamp it now or with 0";
    return why.str();
  }
  const RobustnessParams& r = params.robustness;
  const double distance_m = std::hypot(std::hypot(s.x(idx.x), s.x(idx.y)), idx.z >= 0 ? s.x(idx.z) : 0.0);
  if (!(distance_m <= r.max_distance_from_map_origin_m)) {
    why << "position " << distance_m << " m from the map origin (more than robustness/max_distance_from_map_origin = "
        << r.max_distance_from_map_origin_m << " m)";
    return why.str();
  }
  const double max_var = r.max_pose_position_stddev_m * r.max_pose_position_stddev_m;
  for (int i : {idx.x, idx.y, idx.z}) {
    if (i >= 0 && !(s.P(i, i) <= max_var)) {
      why << "position stddev " << std::sqrt(s.P(i, i)) << " m (more than robustness/max_pose_position_stddev = "
          << r.max_pose_position_stddev_m << " m)";
      return why.str();
    }
  }
  if (!(s.P(idx.yaw, idx.yaw) <= M_PI * M_PI)) {
    why << "yaw stddev " << std::sqrt(s.P(idx.yaw, idx.yaw)) << " rad (more than pi)";
    return why.str();
  }
  return std::string();
}

}  // namespace dkff_localization
