// LocalizerCore: how the estimate starts (configured pose, GPS track, pose request), restarts (reset,
// re-initialization from GPS) and is kept from map associations it cannot make yet (docs/ROBUSTNESS.md).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "dkff_localization/ros/association_guard.h"
#include "dkff_localization/ros/input_registry.h"
#include "dkff_localization/ros/localizer_core.h"
#include "dkff_localization/ros/message_checks.h"
#include "dkff_localization/ros/road_surface.h"

namespace dkff_localization {

void LocalizerCore::maybeInitializeAtPose(double stamp_s) {
  if (auto s = initializer_.atConfiguredPose(stamp_s)) initialize(*s, "at the configured initialization.pose");
}

void LocalizerCore::initialize(const InitialState& s, const std::string& how) {
  if (!s.x.allFinite() || !s.P.allFinite()) {
    log(LogLevel::kError, "initial state is not finite; not initializing");
    return;
  }
  if (time_offsets_) {
    // The online offsets start at their priors, uncorrelated with the vehicle state.
    core::Vector x;
    core::Matrix P;
    time_offsets_->augment(s.x, s.P, x, P);
    dkff_->initialize(s.stamp_s, x, P);
  } else {
    dkff_->initialize(s.stamp_s, s.x, s.P);
  }
  const auto& idx = stateIndex();
  std::ostringstream msg;
  msg << "initialized " << how << " at t = " << s.stamp_s << " s: x = " << s.x(idx.x) << ", y = " << s.x(idx.y)
      << ", yaw = " << s.x(idx.yaw) << " rad";
  log(LogLevel::kInfo, msg.str());
}

void LocalizerCore::applyRoadSurface(InitialState& s) const {
  const InitializationParams& ip = params_.initialization;
  const core::StateIndex& idx = time_offsets_ ? time_offsets_->base().index() : dkff_->motionModel().index();
  const MapSnapshotConstPtr map = map_cache_.get();
  if (!ip.road_from_map || idx.z < 0 || !map) return;
  RoadSurfaceQuery q;
  q.position_m = core::Vector3(s.x(idx.x), s.x(idx.y), s.x(idx.z));
  q.z_tolerance_m = 3.0 * std::sqrt(std::max(s.P(idx.z, idx.z), 0.0)) + 1.0;
  q.yaw_rad = s.x(idx.yaw);
  q.radius_m = ip.road_radius_m;
  q.types = ip.road_polyline_types;
  const auto road = roadSurfaceAt(*map, q);
  if (!road) return;
  // base_link is on the ground: the road height is its height, independent of the GPS fix.
  auto replace = [&s](int i, double value, double variance) {
    s.x(i) = value;
    s.P.row(i).setZero();
    s.P.col(i).setZero();
    s.P(i, i) = variance;
  };
  replace(idx.z, road->z_m, road->z_variance_m2);
  if (road->has_alpha && idx.alpha >= 0) {
    replace(idx.alpha, road->alpha_rad, road->alpha_variance_rad2);
    if (idx.vz >= 0) s.x(idx.vz) = std::hypot(s.x(idx.vx), s.x(idx.vy)) * std::tan(road->alpha_rad);
  }
  std::ostringstream msg;
  msg << "road surface from " << road->polylines << " map polyline(s): z = " << road->z_m << " m, "
      << (road->has_alpha ? "climb angle = " + std::to_string(road->alpha_rad) + " rad" : "no grade");
  log(LogLevel::kInfo, msg.str());
}

bool LocalizerCore::setPose(const geometry_msgs::PoseWithCovarianceStamped& msg, std::string* problem) {
  const std::string frame = normalizeFrame(msg.header.frame_id);
  if (!frame.empty() && frame != params_.map_frame) {
    if (problem) *problem = "pose frame '" + frame + "' is not the map frame '" + params_.map_frame + "'";
    return false;
  }
  const double stamp_s = msg.header.stamp.isZero() ? std::max(last_now_s_, 0.0) : msg.header.stamp.toSec();
  auto s = initializer_.fromPose(stamp_s, msg.pose, problem);
  if (!s) return false;
  // A stamp the clock never reaches would hold every measurement back as late; one from long ago would
  // predict over measurements that are gone; an absurd position or covariance never comes back.
  const std::string refused = poseRequestProblem(*s, initializer_.stateIndex(), last_now_s_, params_);
  if (!refused.empty()) {
    if (problem) *problem = refused;
    return false;
  }
  initialize(*s, "from a pose request");
  return true;
}

double LocalizerCore::filterTime() const { return initialized() ? dkff_->time() : -1.0; }

void LocalizerCore::holdUnassociable(InputSlot& slot, Conversion& c, double t_s, double now_s) {
  if (!slot.info->traits.map_relative) return;
  const AssociationLimits limits{params_.robustness.association_sigmas, slot.params.max_range_m};
  if (limits.sigmas <= 0.0 || c.measurements.empty()) return;
  // The uncertainty at the measurement's time: after an outage the filter time is that of the last
  // measurement before it, and its covariance knows nothing of the silence since.
  core::Vector x;
  core::Matrix P;
  predictedAt(t_s, x, P);
  std::string problem;
  auto keep = c.measurements.begin();
  for (auto& m : c.measurements) {
    std::string why = associationProblem(m, x, P, stateIndex(), limits);
    if (why.empty()) {
      if (&*keep != &m) *keep = std::move(m);  // never a self-move (it would empty the candidates)
      ++keep;
    } else {
      ++slot.stats.waiting;
      problem = std::move(why);
    }
  }
  c.measurements.erase(keep, c.measurements.end());
  if (!problem.empty()) {
    slot.stats.last_problem = "waiting for association: " + problem;
    warn(slot, WarnKind::kWaiting, slot.stats.last_problem, now_s);
  }
}

void LocalizerCore::checkReinitialization(double now_s) {
  // Map features fused meanwhile support the estimate against the GPS (a GPS offset, not a lost filter):
  // no re-initialization while any map-relative input was fused within reinitialize_after.
  bool map_supported = false;
  for (auto& slot : inputs_) {
    const std::uint64_t used = dkff_->stats(slot.filter_id).used;
    if (used != slot.used_seen) slot.used_seen = used, slot.used_changed_s = now_s;
    map_supported = map_supported || (slot.info->traits.map_relative &&
                                      now_s - slot.used_changed_s < params_.robustness.reinitialize_after_s);
  }
  // A lost heading re-initializes from the track since the loss (heading_loss.cpp), never across the gap.
  if (map_supported || heading_lost_since_s_) return;
  for (auto& slot : inputs_) {
    if (!slot.reinit) continue;
    const core::LocalFilterStats& f = dkff_->stats(slot.filter_id);
    std::string why;
    auto s = slot.reinit->check(now_s, f.used, f.rejected_gate, f.excluded, &why);
    if (!s) continue;
    reinitialize(slot, *s, why, now_s);
    return;
  }
}

void LocalizerCore::reinitialize(InputSlot& slot, InitialState s, const std::string& why, double now_s,
                                 const std::string& how) {
  applyRoadSurface(s);
  ++reinitializations_, ++slot.stats.reinitializations;
  last_reinitialization_s_ = now_s;
  log(LogLevel::kError, "re-initializing from input '" + slot.params.name + "': " + why);
  dkff_->reset();  // also the exclusion monitors: the new estimate starts with every input admitted
  initialize(s, how);
  heading_lost_since_s_.reset();
  for (auto& other : inputs_) {
    if (other.reinit) other.reinit->reset();
  }
}

}  // namespace dkff_localization
