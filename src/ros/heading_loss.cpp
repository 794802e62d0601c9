// LocalizerCore: the wait while the heading is lost (docs/ROBUSTNESS.md, multi-host link cut). After seconds
// without any input the prediction's yaw stddev grows without bound (18 rad after 10 s of the demo drive): the
// covariance then says nothing a linearized update can use. The position's uncertainty is almost entirely
// that of the heading, so the first GPS fix (through the predicted position-yaw correlation) or map feature
// collapses the yaw variance around the predicted, wrong heading, and the estimate drives off confidently.
// Only direct heading or pose measurements are fused then; the rest waits (its yaw rates still feed the
// track) for a re-initialization from the GPS track driven since, and the output is the prediction meanwhile.
#include <cmath>
#include <sstream>

#include "dkff_localization/ros/localizer_core.h"

namespace dkff_localization {

namespace {
/// Every model but a direct heading or pose measurement depends on the heading: GPS position through the
/// prediction's position-yaw correlation, the map features and the road height through the position, and
/// odometry, steering and the IMU through the map-frame velocity of the state (paper eq 5), whose direction
/// is the stale one from before the outage (body-frame speeds then pin the yaw to it).
/// An IMU that fuses its orientation's yaw measures the heading directly, like a dual-antenna GNSS heading.
/// [s] the shortest silence after which a yaw stddev over the limit counts as a lost heading.
constexpr double kMinSilenceForHeadingLoss_s = 0.5;

bool dependsOnHeading(const InputParams& p) {
  if (p.type == InputType::kImu && p.use_orientation_yaw) return false;
  return p.type != InputType::kPose && p.type != InputType::kGnssHeading;
}
}  // namespace

bool LocalizerCore::holdWhileHeadingLost(InputSlot& slot, const Conversion& c, double t_s, double now_s) {
  const double max_yaw_stddev_rad = params_.robustness.max_heading_stddev_rad;
  if (max_yaw_stddev_rad <= 0.0) return false;
  // The prediction from the filter time is the real uncertainty only when nothing received is still queued
  // between it and t_s (a loaded node fuses in batches, seconds behind): only a silence loses the heading.
  const bool silence = newest_measurement_s_ <= dkff_->time() + 1e-6;
  newest_measurement_s_ = std::max(newest_measurement_s_, t_s);
  if (!silence && !heading_lost_since_s_) return false;
  // A yaw stddev over the limit without a silence is the configured prior (initialization or set_pose), not a
  // loss: from a fused heading it takes seconds of prediction to pass the limit. Checked before the prediction,
  // which would otherwise run for nearly every message of a node that keeps up.
  if (!heading_lost_since_s_ && t_s - dkff_->time() < kMinSilenceForHeadingLoss_s) return false;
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
    std::ostringstream s;
    s << "heading lost: yaw stddev " << yaw_stddev_rad << " rad at t = " << t_s << " s, "
      << t_s - dkff_->time() << " s after the last fused measurement; inputs wait for a "
      << "re-initialization from the GPS track";
    log(LogLevel::kError, s.str());
  }
  if (!dependsOnHeading(slot.params)) return false;
  if (slot.reinit) {
    std::string problem;
    if (auto s = slot.reinit->trackSince(*heading_lost_since_s_, &problem)) {
      std::ostringstream why;
      why << "the heading was lost (yaw stddev above " << max_yaw_stddev_rad << " rad since t = "
          << *heading_lost_since_s_ << " s)";
      reinitialize(slot, *s, why.str(), now_s);
      return true;  // this fix ended the track: it is not fused a second time
    }
  }
  slot.stats.waiting += c.measurements.size();
  std::ostringstream why;
  why << "waiting for the heading: yaw stddev " << yaw_stddev_rad << " rad > robustness.max_heading_stddev ("
      << (slot.reinit ? "re-initialization from this input's track" : "GPS re-initialization or a pose request")
      << ")";
  slot.stats.last_problem = why.str();
  warn(slot, WarnKind::kWaiting, slot.stats.last_problem, now_s);
  return true;
}

}  // namespace dkff_localization
