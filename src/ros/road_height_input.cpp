// dkff_localization/RoadHeight -> RoadHeight model (paper eq 10): h = c0 d^2/2 + c1 d^3/6.
#include <cmath>

#include "dkff_localization/core/measurements/road_height.h"
#include "dkff_localization/ros/inputs.h"
#include "dkff_localization/ros/message_checks.h"

namespace dkff_localization {

Conversion convertRoadHeight(const RoadHeight& msg, const InputContext& ctx) {
  Conversion c;
  c.stamp_s = msg.header.stamp.toSec();
  const std::string frame = normalizeFrame(msg.header.frame_id);
  // Eq 10 is relative to the vehicle's grade line at base_link: another frame would need a model of its own.
  if (!frame.empty() && frame != ctx.base_frame) {
    return Conversion::invalid("header.frame_id must be " + ctx.base_frame + " (got '" + frame + "')");
  }
  if (!std::isfinite(msg.distance) || !(msg.distance > 0.0)) return Conversion::invalid("distance must be > 0");
  if (!std::isfinite(msg.height)) return Conversion::invalid("height not finite");
  if (!std::isfinite(msg.variance) || !(msg.variance > 0.0)) return Conversion::invalid("variance must be > 0");
  auto model = std::make_shared<core::RoadHeight>(msg.distance);
  if (!model->valid() || !model->supports(ctx.idx)) {
    return Conversion::invalid("road height needs the 3d model (vertical clothoid states)");
  }
  core::Measurement m;
  m.candidates.push_back(model);
  m.z = core::Vector::Constant(1, msg.height);
  m.R = core::Matrix::Constant(1, 1, msg.variance);
  c.measurements.push_back(std::move(m));
  return c;
}

}  // namespace dkff_localization
