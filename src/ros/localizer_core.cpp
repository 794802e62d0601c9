#include "dkff_localization/ros/localizer_core.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "dkff_localization/core/filter2d.h"
#include "dkff_localization/core/filter3d.h"
#include "dkff_localization/ros/camera_rectification.h"
#include "dkff_localization/ros/input_registry.h"
#include "dkff_localization/ros/message_checks.h"
#include "dkff_localization/ros/road_surface.h"
#include "dkff_localization/ros/state_output.h"
#include "localizer_core_submit.h"

namespace dkff_localization {

namespace {

constexpr double kWarnPeriodS = 5.0;  ///< one warning per input and problem per this period [s]

double steadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::shared_ptr<const core::MotionModel> makeModel(const LocalizerParams& p) {
  if (p.is3d()) return std::make_shared<core::Filter3D>(p.motion);
  return std::make_shared<core::Filter2D>(p.motion);
}

}  // namespace

std::shared_ptr<const core::MotionModel> makeVehicleModel(const LocalizerParams& p) { return makeModel(p); }


LocalizerCore::LocalizerCore(const LocalizerParams& params, std::shared_ptr<const tf2::BufferCore> tf,
                             LogSink log)
    : params_(params),
      tf_(std::move(tf)),
      log_(std::move(log)),
      time_offsets_(makeAugmentedModel(params)),
      dkff_(std::make_unique<core::Dkff>(
          time_offsets_ ? std::shared_ptr<const core::MotionModel>(time_offsets_) : makeModel(params), params.dkff)),
      initializer_(params.initialization,
                   time_offsets_ ? time_offsets_->base().index() : dkff_->motionModel().index()),
      throttle_(params.inputs.size(), kWarnPeriodS),
      watermark_(params.inputs.size(), steadySeconds()) {
  if (!tf_) throw std::invalid_argument("LocalizerCore needs a tf2 buffer");
  int offsets = 0, calibrations = 0;  // in input order, as makeAugmentedModel() appends them
  for (const auto& in : params_.inputs) {
    InputSlot slot;
    slot.params = in;
    // Duplicates are looked for over twice the out-of-order window (older copies are dropped as late).
    slot.duplicates = DuplicateFilter(std::max(2.0 * params_.dkff.out_of_order_window_s, 1.0));
    slot.info = &inputType(in.type);
    if (slot.info->traits.gps_track) {
      slot.reinit.emplace(params_.initialization, initializer_.stateIndex(), params_.robustness.reinitialize_after_s);
    }
    // centralized: one local filter for every input, i.e. a centralized EKF (docs/EVALUATION.md).
    const bool shared = params_.centralized && !inputs_.empty();
    slot.filter_id = shared ? inputs_.front().filter_id : dkff_->addLocalFilter(in.filter);
    if (in.estimate_time_offset) slot.offset_state = time_offsets_->offsetIndex(offsets++);
    slot.num_calibration_states = numCalibrationStates(in);
    if (slot.num_calibration_states > 0) slot.calibration_state = time_offsets_->calibrationIndex(calibrations);
    calibrations += slot.num_calibration_states;
    inputs_.push_back(std::move(slot));
  }
  if (!params_.gps_origin.projection.empty()) {
    std::string error;
    if (!geodetic_.configure(params_.gps_origin, &error)) throw ParameterError("~gps_origin", error);
  }
}

LocalizerCore::~LocalizerCore() = default;

const core::StateIndex& LocalizerCore::stateIndex() const { return dkff_->motionModel().index(); }

const core::LocalFilterStats& LocalizerCore::filterStats(std::size_t input) const {
  return dkff_->stats(inputs_.at(input).filter_id);
}

const core::DkffStatistics& LocalizerCore::dkffStatistics() const { return dkff_->statistics(); }

bool LocalizerCore::initialized() const { return dkff_->initialized(); }

void LocalizerCore::log(LogLevel level, const std::string& text) const {
  if (log_) log_(level, text);
}

void LocalizerCore::warn(const InputSlot& slot, WarnKind kind, const std::string& problem, double now_s) {
  if (!throttle_.allow(static_cast<std::size_t>(&slot - inputs_.data()), kind, now_s)) return;
  log(LogLevel::kWarn, "input '" + slot.params.name + "' (" + slot.params.topic + "): " + problem);
}

InputContext LocalizerCore::context(const InputSlot& slot) const {
  InputContext ctx;
  ctx.params = &slot.params;
  ctx.tf = tf_.get();
  ctx.transforms = &transforms_;
  ctx.base_frame = params_.base_frame;
  ctx.map_frame = params_.map_frame;
  ctx.idx = stateIndex();
  ctx.state = dkff_->initialized() ? &dkff_->state() : nullptr;
  ctx.covariance = dkff_->initialized() ? &dkff_->covariance() : nullptr;
  ctx.map = map_cache_.get();
  ctx.geodetic = &geodetic_;
  ctx.intrinsics = slot.intrinsics;
  ctx.raw_camera = slot.raw_camera;
  return ctx;
}

void LocalizerCore::received(InputSlot& slot, double stamp_s, double now_s) {
  InputStats& s = slot.stats;
  ++s.messages;
  s.last_stamp_s = stamp_s;
  s.last_lag_s = now_s - stamp_s;
  s.receive_times_s.push_back(now_s);
  while (!s.receive_times_s.empty() &&
         (s.receive_times_s.front() < now_s - params_.diagnostics_window_s || s.receive_times_s.front() > now_s)) {
    s.receive_times_s.pop_front();
  }
}

std::string LocalizerCore::stampProblem(double stamp_s, double now_s) const {
  // A stamp far ahead of the clock (a sensor with a wrong clock) would wait in the filter's queue forever;
  // now_s = 0: no clock yet (use_sim_time before /clock), nothing to compare with.
  if (now_s > 0.0 && stamp_s > now_s + params_.time_jump_threshold_s) {
    std::ostringstream s;
    s << "stamp " << stamp_s - now_s << " s ahead of the clock (more than time_jump_threshold)";
    return s.str();
  }
  return std::string();
}

bool LocalizerCore::droppedAsLate(InputSlot& slot, double stamp_s, double now_s) {
  const double t_s = stamp_s + slot.params.time_offset_s;
  if (!initialized() || !watermark_.late(t_s, params_.dkff.out_of_order_window_s)) return false;
  ++slot.stats.dropped_late;
  std::ostringstream s;
  s << "message dropped as late: its time " << t_s << " s is more than out_of_order_window before the time "
    << "the fusion was released to (a backlog delivered after a silence, e.g. a link cut)";
  warn(slot, WarnKind::kDroppedByFilter, s.str(), now_s);
  return true;
}

bool LocalizerCore::feedsTrack(const InputSlot& slot) {
  const auto& row_of = slot.info->traits.yaw_rate_row;
  return slot.info->traits.gps_track || (row_of && row_of(slot.params) >= 0);
}

void LocalizerCore::feedTrack(const InputSlot& slot, const Conversion& c, double t_s) {
  if (c.status != Conversion::Status::kOk || c.measurements.empty() || !initialized()) return;
  if (auto w = yawRateOf(slot, c.measurements.front())) {
    for (auto& other : inputs_) {
      if (other.reinit) other.reinit->addYawRate(t_s, *w);
    }
  }
}

void LocalizerCore::apply(std::size_t input, Conversion c, double now_s) {
  InputSlot& slot = inputs_.at(input);
  switch (c.status) {
    case Conversion::Status::kInvalid:
      ++slot.stats.invalid;
      slot.stats.last_problem = c.problem;
      warn(slot, WarnKind::kRejected, "message rejected: " + c.problem, now_s);
      return;
    case Conversion::Status::kWaitForTransform:
      ++slot.stats.invalid;
      slot.stats.last_problem = "no transform: " + c.problem;
      warn(slot, WarnKind::kNoTransform,
           "message dropped, transform unavailable for " + std::to_string(params_.transform_timeout_s) +
               " s: " + c.problem,
           now_s);
      return;
    case Conversion::Status::kNotReady:
      ++slot.stats.not_ready;
      slot.stats.last_problem = c.problem;
      warn(slot, WarnKind::kWaiting, "waiting: " + c.problem, now_s);
      // It has reached its stamp all the same: the fusion need not wait its patience for it (camera lines
      // before their CameraInfo held the start-up back by 0.5 s).
      if (c.stamp_s > 0.0) watermark_.received(input, c.stamp_s + slot.params.time_offset_s, steadySeconds());
      return;
    case Conversion::Status::kOk:
      break;
  }
  if (c.rejected_items > 0) {
    slot.stats.invalid += c.rejected_items;
    slot.stats.last_problem = c.problem;
    warn(slot, WarnKind::kItemsRejected, std::to_string(c.rejected_items) + " item(s) rejected: " + c.problem, now_s);
  }
  if (c.no_candidate_items > 0) {
    slot.stats.no_map_candidate += c.no_candidate_items;
    warn(slot, WarnKind::kNoCandidate, std::to_string(c.no_candidate_items) + " detection(s) without a map "
         "element in range (max_range, polyline_types) at the estimate: not fused", now_s);
  }
  // The fixed time offset applies before ordering: the measurement describes the vehicle at stamp + offset.
  const double t_s = c.stamp_s + slot.params.time_offset_s;
  if (c.measurements.empty()) {
    // A valid message with nothing to fuse (no landmark in view) still shows that the input has reached its
    // stamp: without it the fusion would wait the watermark's patience for this input (0.5 s of prediction
    // in every stretch without landmarks).
    if (c.stamp_s > 0.0) watermark_.received(input, t_s, steadySeconds());
    return;
  }
  if (!initialized() && params_.initialization.mode == "pose") maybeInitializeAtPose(t_s);
  feedTrack(slot, c, t_s);  // the yaw rate, for a re-initialization's GPS track
  if (!initialized()) {
    // The GPS track's heading is that of its middle: the measured yaw rate carries it to the track's end.
    if (auto w = yawRateOf(slot, c.measurements.front())) initializer_.addYawRate(t_s, *w);
    return;
  }
  holdUnassociable(slot, c, t_s, now_s);
  watermark_.received(input, t_s, steadySeconds());  // also without waiting: silent() needs the arrivals
  if (holdWhileHeadingLost(slot, c, t_s, now_s)) return;
  for (auto& m : c.measurements) {
    wrapForAugmentedState(slot, m);
    if (!dkff_->addMeasurement(slot.filter_id, t_s, std::move(m))) {
      std::ostringstream s;
      s << "measurement dropped by the filter (time " << t_s << " s, filter time " << dkff_->time()
        << " s: older than out_of_order_window, or invalid)";
      warn(slot, WarnKind::kDroppedByFilter, s.str(), now_s);
    }
  }
}

std::optional<double> LocalizerCore::yawRateOf(const InputSlot& slot, const core::Measurement& m) {
  const auto& row_of = slot.info->traits.yaw_rate_row;
  const int row = row_of ? row_of(slot.params) : -1;
  if (row < 0 || row >= m.z.size()) return std::nullopt;
  return m.z(row);
}

void LocalizerCore::addGps(std::size_t input, const sensor_msgs::NavSatFix& msg, double now_s) {
  Reinitializer* reinit = inputs_.at(input).reinit ? &*inputs_.at(input).reinit : nullptr;
  submitMessage(input, msg, now_s, [this, reinit](const sensor_msgs::NavSatFix& m, const InputContext& ctx) {
    GpsFixInMap track_fix;  // every fix feeds the track a re-initialization would start from
    if (reinit && initialized() && gpsFixToMap(m, ctx, track_fix).status == Conversion::Status::kOk) {
      reinit->addFix(m.header.stamp.toSec(), track_fix);
    }
    if (initialized() || params_.initialization.mode != "gps") return convertGps(m, ctx);
    // Not initialized yet: the fix feeds the initializer (and is not fused a second time).
    GpsFixInMap fix;
    Conversion c = gpsFixToMap(m, ctx, fix);
    c.stamp_s = m.header.stamp.toSec();
    if (c.status == Conversion::Status::kOk) {
      if (auto s = initializer_.addGpsFix(c.stamp_s, fix)) {
        applyRoadSurface(*s);
        initialize(*s, "from the GPS track");
      }
    }
    return c;
  });
}

void LocalizerCore::addOdometry(std::size_t input, const nav_msgs::Odometry& msg, double now_s) {
  submitMessage(input, msg, now_s, &convertOdometry);
}

void LocalizerCore::addImu(std::size_t input, const sensor_msgs::Imu& msg, double now_s) {
  const bool heading_source = inputs_.at(input).params.name == params_.initialization.heading_from_imu;
  submitMessage(input, msg, now_s, [this, heading_source](const sensor_msgs::Imu& m, const InputContext& ctx) {
    if (heading_source && initializer_.needsImuAttitude()) {
      double yaw = 0.0, alpha = 0.0;
      std::string problem;
      if (imuAttitude(m, ctx, yaw, alpha, &problem)) {
        initializer_.setImuAttitude(yaw, alpha);
      } else {
        log(LogLevel::kWarn, "initialization.heading_from_imu: no usable orientation: " + problem);
      }
    }
    return convertImuInput(m, ctx);
  });
}

void LocalizerCore::addSteering(std::size_t input, const SteeringAngle& msg, double now_s) {
  submitMessage(input, msg, now_s, &convertSteering);
}

void LocalizerCore::addRoadHeight(std::size_t input, const RoadHeight& msg, double now_s) {
  submitMessage(input, msg, now_s, &convertRoadHeight);
}

void LocalizerCore::addPointDetections(std::size_t input, const PointDetectionArray& msg, double now_s) {
  submitMessage(input, msg, now_s, &convertPointDetections);
}

void LocalizerCore::addCameraPoints(std::size_t input, const ImagePointArray& msg, double now_s) {
  submitMessage(input, msg, now_s, &convertCameraPoints);
}

void LocalizerCore::addCameraLines(std::size_t input, const ImageLineArray& msg, double now_s) {
  submitMessage(input, msg, now_s, &convertCameraLines);
}

void LocalizerCore::addCameraInfo(std::size_t input, const sensor_msgs::CameraInfo& msg) {
  InputSlot& slot = inputs_.at(input);
  std::string problem;
  auto k = intrinsicsFromCameraInfo(msg, &problem);
  std::shared_ptr<const image_geometry::PinholeCameraModel> raw;  // rectified: false: rectifies the detections
  if (!k || (!slot.params.rectified && !(raw = rawCameraModel(msg, &problem)))) {
    ++slot.stats.invalid;
    slot.stats.last_problem = "camera_info: " + problem;
    warn(slot, WarnKind::kCameraInfo, "CameraInfo rejected: " + problem, last_now_s_);
    return;
  }
  slot.intrinsics = k;
  slot.raw_camera = raw;
}

void LocalizerCore::setMap(const HdMap& msg, const core::Vector3& region_center_m) {
  const std::string frame = normalizeFrame(msg.header.frame_id);
  if (!frame.empty() && frame != params_.map_frame) {
    log(LogLevel::kWarn, "map ignored: its frame '" + frame + "' is not map_frame '" + params_.map_frame + "'");
    return;
  }
  auto snapshot = std::make_shared<const MapSnapshot>(msg);
  if (snapshot->skipped() > 0) {
    log(LogLevel::kWarn, "map: " + std::to_string(snapshot->skipped()) +
                             " element(s) skipped (id 0, duplicate id, non-finite or too few points)");
  }
  if (!snapshot->origin().projection.empty() && snapshot->origin() != geodetic_.origin()) {
    // A map with an unusable projection must not take away the one in use.
    GeodeticConverter candidate;
    std::string error;
    if (!candidate.configure(snapshot->origin(), &error)) {
      log(LogLevel::kWarn, "map projection unusable (" + error + "); " +
                               (geodetic_.configured() ? "keeping the one in use" : "GPS cannot be converted"));
    } else {
      const bool had_origin = geodetic_.configured();
      geodetic_ = candidate;
      if (had_origin && initialized()) reset("the map's projection/origin differs from the one in use");
    }
  }
  map_cache_.set(snapshot, region_center_m);
}

void LocalizerCore::reset(const std::string& why) {
  dkff_->reset();
  initializer_.reset();
  for (auto& slot : inputs_) {
    slot.pending.clear(), slot.duplicates.clear();
    if (slot.reinit) slot.reinit->reset();
  }
  watermark_.reset(steadySeconds());
  log(LogLevel::kWarn, "reset: " + why);
}

void LocalizerCore::update(double now_s) {
  if (last_now_s_ >= 0.0 && now_s < last_now_s_ - params_.time_jump_threshold_s) {
    std::ostringstream s;
    s << "time jumped back from " << last_now_s_ << " s to " << now_s << " s (bag loop?)";
    reset(s.str());
    for (auto& slot : inputs_) slot.stats.receive_times_s.clear();
  }
  last_now_s_ = now_s;

  for (std::size_t i = 0; i < inputs_.size(); ++i) {
    auto& pending = inputs_[i].pending;
    std::deque<Pending> keep;
    while (!pending.empty()) {
      Pending item = std::move(pending.front());
      pending.pop_front();
      Conversion c = item.convert(context(inputs_[i]));
      if (c.status == Conversion::Status::kWaitForTransform && now_s - item.stamp_s < params_.transform_timeout_s) {
        keep.push_back(std::move(item));
      } else {
        apply(i, std::move(c), now_s);
      }
    }
    inputs_[i].pending = std::move(keep);
  }

  if (!initialized()) return;
  const double wall_s = steadySeconds();
  const double until_s = wait_for_inputs_ ? watermark_.fuseUntil(now_s, wall_s) : now_s;
  // What the watermark releases is final; without it the filter fuses up to the clock whatever has arrived,
  // and only a total silence closes the past (a sensor's usual latency must not count as late).
  if (wait_for_inputs_ || watermark_.silent(wall_s)) watermark_.released(until_s);
  dkff_->processUntil(until_s);
  if (!dkff_->state().allFinite() || !dkff_->covariance().allFinite()) {
    log(LogLevel::kError, "the estimate became non-finite");
    reset("non-finite estimate");
    return;
  }
  checkReinitialization(now_s);
}

void LocalizerCore::predictedAt(double t_s, core::Vector& x, core::Matrix& P) const {
  Prediction& c = prediction_;
  const double t = std::max(t_s, dkff_->time());
  const core::Vector& fx = dkff_->state();
  const core::Matrix& fP = dkff_->covariance();
  if (!(c.valid && c.t_s == t && c.filter_time_s == dkff_->time() && c.filter_x.size() == fx.size() &&
        c.filter_P.rows() == fP.rows() && c.filter_x == fx && c.filter_P == fP)) {
    dkff_->predicted(t, c.x, c.P);
    c.valid = true, c.t_s = t, c.filter_time_s = dkff_->time();
    c.filter_x = fx, c.filter_P = fP;
  }
  x = c.x, P = c.P;
}

bool LocalizerCore::estimate(double t_s, core::Vector& x, core::Matrix& P) const {
  if (!initialized()) return false;
  predictedAt(t_s, x, P);
  return x.allFinite() && P.allFinite();
}

bool LocalizerCore::odometry(double t_s, nav_msgs::Odometry& out) const {
  core::Vector x;
  core::Matrix P;
  if (!estimate(t_s, x, P)) return false;
  ros::Time stamp;
  stamp.fromSec(std::max(t_s, dkff_->time()));
  out = toOdometry(x, P, stateIndex(), stamp, params_.map_frame, params_.base_frame, params_.unmodelled_variance);
  return true;
}

LocalFilterStatusArray LocalizerCore::filterStatus(const ros::Time& stamp) const {
  LocalFilterStatusArray out;
  out.header.stamp = stamp;
  out.header.frame_id = params_.map_frame;
  for (const auto& slot : inputs_) {
    const core::LocalFilterStats& s = dkff_->stats(slot.filter_id);
    LocalFilterStatus f;
    f.name = slot.params.name;
    f.type = inputTypeName(slot.params.type);
    if (s.last_stamp_s > 0.0) f.last_stamp.fromSec(s.last_stamp_s);
    f.used = s.used;
    f.rejected_gate = s.rejected_gate;
    f.rejected_invalid = s.rejected_invalid + slot.stats.invalid;
    f.dropped_late = s.dropped_late + slot.stats.dropped_late;
    f.nis = s.nis;
    f.nis_average = s.nis_average;
    f.consistency = s.consistency;
    f.excluded = s.excluded;
    f.dropped_duplicate = slot.stats.dropped_duplicate;
    f.waiting = slot.stats.waiting;
    f.no_map_candidate = slot.stats.no_map_candidate;
    f.reinitializations = slot.stats.reinitializations;
    const std::size_t i = static_cast<std::size_t>(&slot - inputs_.data());
    timeOffset(i, f.time_offset, f.time_offset_stddev);
    f.speed_scale = 1.0;
    double value = 0.0, stddev = 0.0;
    if (calibration(i, value, stddev)) {
      (slot.params.estimate_scale ? f.speed_scale : f.gyro_bias) = value;
      (slot.params.estimate_scale ? f.speed_scale_stddev : f.gyro_bias_stddev) = stddev;
    }
    out.filters.push_back(f);
  }
  return out;
}

}  // namespace dkff_localization
