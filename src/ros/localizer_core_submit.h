// LocalizerCore::submitMessage, the template every add<Input>() goes through, shared by localizer_core.cpp,
// localizer_core_inputs.cpp and the channels of input_registry.cpp (addConverted).
#pragma once

#include <memory>
#include <string>

#include "dkff_localization/ros/input_guard.h"
#include "dkff_localization/ros/input_registry.h"
#include "dkff_localization/ros/localizer_core.h"

namespace dkff_localization {

template <class Msg>
bool LocalizerCore::admit(InputSlot& slot, const Msg& msg, double now_s) {
  const std::size_t n = arraySize(msg);
  // Only a sensor frame is a lever arm (traits.sensor_frame: not odometry's odom frame, nor a pose's world).
  std::string problem =
      slot.info->traits.sensor_frame ? sensorFrameProblem(msg.header.frame_id, params_) : std::string();
  if (n > static_cast<std::size_t>(params_.robustness.max_array_size)) {
    // Dropped whole, before any copy or conversion: a huge array would block the callback and the memory.
    ++slot.stats.too_large;
    problem = std::to_string(n) + " elements, more than robustness/max_array_size = " +
              std::to_string(params_.robustness.max_array_size);
    ++slot.stats.invalid, slot.stats.last_problem = problem;
    warn(slot, WarnKind::kTooLarge, "message dropped: " + problem, now_s);
    return false;
  }
  if (!problem.empty()) {
    ++slot.stats.invalid, slot.stats.last_problem = problem;
    warn(slot, WarnKind::kRejected, "message rejected: " + problem, now_s);
    return false;
  }
  // The same message twice would be fused twice (an overconfident estimate without a sign).
  if (slot.duplicates.seenBefore(msg.header.stamp.toSec(), messageHash(msg))) {
    ++slot.stats.dropped_duplicate;
    slot.stats.last_problem = "duplicate of a message within the out-of-order window";
    warn(slot, WarnKind::kDuplicate, "message dropped: " + slot.stats.last_problem, now_s);
    return false;
  }
  return true;
}

template <class Msg, class Fn>
void LocalizerCore::submitMessage(std::size_t input, const Msg& msg, double now_s, Fn convert) {
  InputSlot& slot = inputs_.at(input);
  const double stamp_s = msg.header.stamp.toSec();
  received(slot, stamp_s, now_s);
  if (!admit(slot, msg, now_s)) return;
  const std::string stamp_problem = stampProblem(stamp_s, now_s);
  if (!stamp_problem.empty()) {
    apply(input, Conversion::invalid(stamp_problem), now_s);
    return;
  }
  // Before the conversion, so that a link's backlog costs no conversions; but GPS fixes and yaw rates are
  // converted all the same: they make the track a lost heading is re-initialized from (heading_loss.cpp).
  const bool late = droppedAsLate(slot, stamp_s, now_s);
  if (late && !feedsTrack(slot)) return;
  Conversion c = convert(msg, context(slot));
  if (late) return feedTrack(slot, c, stamp_s + slot.params.time_offset_s);
  if (c.status == Conversion::Status::kNotReady && c.stamp_s <= 0.0) c.stamp_s = stamp_s;
  if (c.status == Conversion::Status::kWaitForTransform && now_s - stamp_s < params_.transform_timeout_s) {
    // Keep a copy and retry at the next update: a transform is often just a little behind.
    auto copy = std::make_shared<const Msg>(msg);
    slot.pending.push_back({stamp_s, now_s, [copy, convert](const InputContext& ctx) { return convert(*copy, ctx); }});
    ++slot.stats.delayed;
    return;
  }
  apply(input, std::move(c), now_s);
}

template <class M, Conversion (*Convert)(const M&, const InputContext&)>
void LocalizerCore::addConverted(std::size_t input, const M& msg, double now_s) {
  submitMessage(input, msg, now_s, Convert);
}

}  // namespace dkff_localization
