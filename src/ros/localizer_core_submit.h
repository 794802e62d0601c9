// LocalizerCore::submitMessage, the template every add<Input>() goes through, shared by localizer_core.cpp
// and localizer_core_inputs.cpp.
#pragma once

#include <memory>

#include "dkff_localization/ros/localizer_core.h"

namespace dkff_localization {

template <class Msg, class Fn>
void LocalizerCore::submitMessage(std::size_t input, const Msg& msg, double now_s, Fn convert) {
  InputSlot& slot = inputs_.at(input);
  const double stamp_s = msg.header.stamp.toSec();
  received(slot, stamp_s, now_s);
  const std::string stamp_problem = stampProblem(slot, stamp_s, now_s);
  if (!stamp_problem.empty()) {
    apply(input, Conversion::invalid(stamp_problem), now_s);
    return;
  }
  Conversion c = convert(msg, context(slot));
  if (c.status == Conversion::Status::kWaitForTransform && now_s - stamp_s < params_.transform_timeout_s) {
    // Keep a copy and retry at the next update: a transform is often just a little behind.
    auto copy = std::make_shared<const Msg>(msg);
    slot.pending.push_back({stamp_s, now_s, [copy, convert](const InputContext& ctx) { return convert(*copy, ctx); }});
    ++slot.stats.delayed;
    return;
  }
  apply(input, std::move(c), now_s);
}

}  // namespace dkff_localization
