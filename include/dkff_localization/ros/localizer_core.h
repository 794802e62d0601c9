// The localizer without ROS I/O: owns the core Dkff (one local filter per configured input), turns messages
// into measurements, orders them in time, initializes, and produces the outputs. It takes messages and a tf2
// buffer, so the same class serves the nodelet, the standalone node (through Localizer) and an offline bag
// reader. Not thread-safe: the caller serializes calls.
#pragma once

#include <dkff_localization/HdMap.h>
#include <dkff_localization/LocalFilterStatusArray.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <tf2/buffer_core.h>

#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "dkff_localization/core/dkff.h"
#include "dkff_localization/core/time_offset.h"
#include "dkff_localization/ros/geodetic.h"
#include "dkff_localization/ros/initializer.h"
#include "dkff_localization/ros/input_guard.h"
#include "dkff_localization/ros/input_watermark.h"
#include "dkff_localization/ros/inputs.h"
#include "dkff_localization/ros/map_cache.h"
#include "dkff_localization/ros/parameters.h"
#include "dkff_localization/ros/reinitializer.h"
#include "dkff_localization/ros/transform_cache.h"

namespace dkff_localization {

/// Per-input counters beyond the core's LocalFilterStats (for /diagnostics and ~local_filters).
struct InputStats {
  std::uint64_t messages = 0;          ///< received
  std::uint64_t invalid = 0;           ///< messages or detections rejected by validation, or TF never came
  std::uint64_t not_ready = 0;         ///< skipped: no map / CameraInfo / estimate / GPS origin yet
  std::uint64_t delayed = 0;           ///< waited for a transform
  std::uint64_t dropped_duplicate = 0;  ///< exact copies (stamp and content) of a message within the window
  std::uint64_t too_large = 0;         ///< arrays beyond robustness.max_array_size (also counted invalid)
  std::uint64_t dropped_late = 0;      ///< older than the fusion's release - out_of_order_window (backlogs)
  std::uint64_t waiting = 0;           ///< map-relative measurements held back: estimate too uncertain to associate
  std::uint64_t no_map_candidate = 0;  ///< detections (map_id 0) with no map element in range: not fused
  std::uint64_t reinitializations = 0;  ///< GPS inputs: re-initializations from this input's track
  std::deque<double> receive_times_s;  ///< receive times inside the diagnostics window (rate)
  double last_stamp_s = 0.0;
  double last_lag_s = 0.0;             ///< receive time - stamp of the last message [s]
  std::string last_problem;
};

struct InputTypeInfo;  // input_registry.h

/// How many calibration states an input estimates (its type's traits.calibrations: speed scale, gyro bias: 1;
/// GPS bias: 2 or 3).
int numCalibrationStates(const InputParams& in);
/// The vehicle motion model of the parameters (Filter3D or Filter2D with their profile).
std::shared_ptr<const core::MotionModel> makeVehicleModel(const LocalizerParams& p);

class LocalizerCore {
 public:
  enum class LogLevel { kInfo, kWarn, kError };
  using LogSink = std::function<void(LogLevel, const std::string&)>;

  /// Throws ParameterError / std::invalid_argument for parameters the core refuses.
  LocalizerCore(const LocalizerParams& params, std::shared_ptr<const tf2::BufferCore> tf, LogSink log = {});
  ~LocalizerCore();

  const LocalizerParams& params() const { return params_; }
  const core::StateIndex& stateIndex() const;
  std::size_t numInputs() const { return inputs_.size(); }
  const InputStats& inputStats(std::size_t input) const { return inputs_.at(input).stats; }
  const core::LocalFilterStats& filterStats(std::size_t input) const;
  const core::DkffStatistics& dkffStatistics() const;

  // Messages, by input index (the position in params().inputs). now_s: receive time [s] (ROS clock).
  void addGps(std::size_t input, const sensor_msgs::NavSatFix& msg, double now_s);
  void addOdometry(std::size_t input, const nav_msgs::Odometry& msg, double now_s);
  void addImu(std::size_t input, const sensor_msgs::Imu& msg, double now_s);
  void addSteering(std::size_t input, const SteeringAngle& msg, double now_s);
  void addRoadHeight(std::size_t input, const RoadHeight& msg, double now_s);
  void addPointDetections(std::size_t input, const PointDetectionArray& msg, double now_s);
  void addCameraPoints(std::size_t input, const ImagePointArray& msg, double now_s);
  void addCameraLines(std::size_t input, const ImageLineArray& msg, double now_s);
  void addCameraInfo(std::size_t input, const sensor_msgs::CameraInfo& msg);
  // The input types of src/ros/localizer_core_inputs.cpp.
  void addPose(std::size_t input, const geometry_msgs::PoseWithCovarianceStamped& msg, double now_s);
  /// map_road_height: an odometry message clocks a road height from the map (map_road_height_input.cpp).
  void addMapRoadHeight(std::size_t input, const nav_msgs::Odometry& msg, double now_s);
  /// A type whose converter needs only the message and the context (twist, gnss_heading, gps_velocity, ...):
  /// its registry entry's channel is &addConverted<M, &convertX> (defined in localizer_core_submit.h; any
  /// type's messages also go through deliverMessage, input_channel.h).
  template <class M, Conversion (*Convert)(const M&, const InputContext&)>
  void addConverted(std::size_t input, const M& msg, double now_s);

  /// A whole map (the latched `map` topic) or a region around region_center_m (`get_map_region`).
  void setMap(const HdMap& msg, const core::Vector3& region_center_m = core::Vector3::Zero());
  const MapCache& mapCache() const { return map_cache_; }

  /// Re-initializes at a pose (frame: the map frame or empty; stamp 0 = the last update time).
  bool setPose(const geometry_msgs::PoseWithCovarianceStamped& msg, std::string* problem);
  /// Forgets the estimate; it starts again as configured (initialization.mode).
  void reset(const std::string& why);
  /// Re-initializations from GPS so far and the time of the last one [s] (-1: none).
  std::uint64_t reinitializations() const { return reinitializations_; }
  double lastReinitializationS() const { return last_reinitialization_s_; }
  /// Filter time [s]: the stamp of the newest measurement processed (-1 before initialization).
  double filterTime() const;

  /// Retries delayed messages, detects a jump back in time (reset), fuses everything up to now_s (with
  /// setWaitForInputs: only as far as every delivering input has reached, input_watermark.h).
  void update(double now_s);
  void setWaitForInputs(bool wait) { wait_for_inputs_ = wait; }
  /// The owner of the tf2 buffer calls this after it put a /tf_static message into it: the sensor extrinsics
  /// of static chains are looked up once (transform_cache.h) until then.
  void staticTransformsChanged() { transforms_.invalidate(); }
  const StaticTransformCache& transformCache() const { return transforms_; }

  bool initialized() const;
  /// The fused estimate predicted to max(t_s, filter time); false before initialization.
  bool estimate(double t_s, core::Vector& x, core::Matrix& P) const;
  /// Odometry at max(t_s, filter time); false before initialization.
  bool odometry(double t_s, nav_msgs::Odometry& out) const;
  /// An input's current time offset [s] (time_offset + the online estimate) and the estimate's standard
  /// deviation [s] (0 for a fixed offset; the prior's before initialization).
  void timeOffset(std::size_t input, double& offset_s, double& stddev_s) const;
  /// An input's online calibration (core/calibration.h, localizer_calibration.cpp): the odometry speed scale
  /// factor 1 + s [-] or the IMU yaw-rate bias b [rad/s], and its standard deviation (the prior's before
  /// initialization). False when the input estimates none.
  bool calibration(std::size_t input, double& value, double& stddev) const;
  /// A GPS input's estimated position error (east, north, up [m]; up 0 without use_altitude) and its
  /// standard deviation. False when the input estimates none.
  bool positionBias(std::size_t input, core::Vector3& bias_m, core::Vector3& stddev_m) const;
  /// ~local_filters content.
  LocalFilterStatusArray filterStatus(const ros::Time& stamp) const;

 private:
  using Converter = std::function<Conversion(const InputContext&)>;
  struct Pending {
    double stamp_s;
    double received_s;
    Converter convert;
  };
  struct InputSlot {
    InputParams params;
    const InputTypeInfo* info = nullptr;  ///< its type's registry entry (input_registry.h)
    int filter_id = -1;
    std::optional<core::PinholeIntrinsics> intrinsics;
    std::shared_ptr<const image_geometry::PinholeCameraModel> raw_camera;  ///< rectified: false
    std::deque<Pending> pending;  ///< waiting for a transform
    InputStats stats;
    int offset_state = -1;  ///< state index of its online time offset (docs/MODEL.md); -1: none
    DuplicateFilter duplicates{0.0};  ///< messages seen within the out-of-order window
    std::optional<Reinitializer> reinit;  ///< GPS inputs: its track and inconsistency timer
    std::uint64_t used_seen = 0;          ///< the local filter's `used` at the last check ...
    double used_changed_s = -1e300;       ///< ... and when it last grew [s]
    int calibration_state = -1;  ///< first state index of its calibration (calibration.h); -1: none
    int num_calibration_states = 0;  ///< 1 (speed scale, gyro bias) or 2-3 (GPS east, north, up bias)
    std::shared_ptr<PoseDifferencer> differencer;  ///< differential pose inputs: the previous pose
    std::shared_ptr<MapRoadHeightTrack> road_track;  ///< map_road_height inputs: the last fused position
  };

  InputContext context(const InputSlot& slot) const;
  void received(InputSlot& slot, double stamp_s, double now_s);
  /// Why a stamp is unusable (empty when it is fine): ahead of the clock.
  std::string stampProblem(double stamp_s, double now_s) const;
  /// Array size, world frame and duplicate checks before conversion; false when the message is dropped.
  template <class Msg>
  bool admit(InputSlot& slot, const Msg& msg, double now_s);
  /// Drops the map-relative measurements of c that cannot be associated at the estimate predicted to their
  /// time t_s (association_guard.h).
  void holdUnassociable(InputSlot& slot, Conversion& c, double t_s, double now_s);
  /// Re-initializes from a GPS track when the estimate has stayed inconsistent with it (reinitializer.h).
  void checkReinitialization(double now_s);
  /// True when c must not be fused because the heading is lost at t_s (robustness.max_heading_stddev): it
  /// waits (counted), or a GPS fix re-initializes from the track since the loss once it can; a direct heading
  /// measurement in c re-initializes the heading and the rest of c is fused (src/ros/heading_loss.cpp).
  bool holdWhileHeadingLost(InputSlot& slot, Conversion& c, double t_s, double now_s);
  /// Resets the filter and starts it again at s, an ERROR naming the input and why (re-initialization).
  void reinitialize(InputSlot& slot, InitialState s, const std::string& why, double now_s,
                    const std::string& how = "from the GPS track (re-initialization)");
  /// Converts now or, when a transform is missing, keeps a copy and retries at the next update().
  template <class Msg, class Fn>
  void submitMessage(std::size_t input, const Msg& msg, double now_s, Fn convert);
  void apply(std::size_t input, Conversion c, double now_s);
  /// Counts and drops a message older than the watermark's release - out_of_order_window (input_watermark.h).
  bool droppedAsLate(InputSlot& slot, double stamp_s, double now_s);
  /// Whether an input's messages feed the re-initialization's track (GPS fixes, yaw rates), late ones too.
  static bool feedsTrack(const InputSlot& slot);
  /// A message's yaw rate for the re-initializations' GPS tracks, late ones too (a fix goes in at its conversion).
  void feedTrack(const InputSlot& slot, const Conversion& c, double t_s);
  /// Wraps a measurement of the slot's input for the augmented state: its time offset, its calibration.
  void wrapForAugmentedState(const InputSlot& slot, core::Measurement& m) const;
  /// The vehicle model augmented with the inputs' online time offsets and calibrations; null when none.
  static std::shared_ptr<const core::AugmentedMotionModel> makeAugmentedModel(const LocalizerParams& p);
  void maybeInitializeAtPose(double stamp_s);
  /// The yaw rate [rad/s] a measurement of the slot's input carries, if its type fuses one (yaw_rate_row).
  static std::optional<double> yawRateOf(const InputSlot& slot, const core::Measurement& m);
  void initialize(const InitialState& s, const std::string& how);
  /// GPS initialization, 3d: height and climb angle from the map's road surface (road_surface.h), if any.
  void applyRoadSurface(InitialState& s) const;
  /// dkff_->predicted(max(t_s, filter time)), computed once for a time and filter state: the camera and lidar
  /// inputs of one frame share a stamp, and the filter changes only in update().
  void predictedAt(double t_s, core::Vector& x, core::Matrix& P) const;
  void warn(const InputSlot& slot, WarnKind kind, const std::string& problem, double now_s);
  void log(LogLevel level, const std::string& text) const;

  LocalizerParams params_;
  std::shared_ptr<const tf2::BufferCore> tf_;
  mutable StaticTransformCache transforms_;  ///< a cache: the converters' lookups through const context()
  LogSink log_;
  /// The augmented motion model when an input estimates its time offset or a calibration online, else null
  /// (declared before dkff_, which is built from it).
  std::shared_ptr<const core::TimeOffsetMotionModel> time_offsets_;
  std::unique_ptr<core::Dkff> dkff_;
  std::vector<InputSlot> inputs_;
  Initializer initializer_;
  GeodeticConverter geodetic_;
  MapCache map_cache_;
  double last_now_s_ = -1.0;
  WarningThrottle throttle_;  ///< per input and kind of problem
  std::uint64_t reinitializations_ = 0;
  double last_reinitialization_s_ = -1.0;
  std::optional<double> heading_lost_since_s_;  ///< stamp at which the yaw stddev passed max_heading_stddev
  double heading_track_from_s_ = 0.0;  ///< the start of that silence: GPS fixes since then make the track
  std::set<double> received_stamps_;  ///< stamps handed to the filter, not fused yet (heading_loss.cpp)
  InputWatermark watermark_;
  bool wait_for_inputs_ = false;
  /// predictedAt()'s last answer and what it was computed from (compared exactly: the same inputs give the
  /// same prediction, so the estimate does not change).
  struct Prediction {
    bool valid = false;
    double t_s = 0.0, filter_time_s = 0.0;
    core::Vector filter_x, x;
    core::Matrix filter_P, P;
  };
  mutable Prediction prediction_;
};

}  // namespace dkff_localization
