// The ROS I/O around LocalizerCore: parameters from the private namespace, one subscription per configured
// input (and its CameraInfo), the map (latched topic or region service), initialpose, ~set_pose, ~reset and
// ~save_time_offsets (also written to time_offsets_file on shutdown),
// at `frequency` Hz: odometry/filtered and TF map->odom (or map->base_link); at `local_filters_frequency` Hz
// ~local_filters; /diagnostics at the updater's period. Used by the nodelet and the standalone node alike:
// inputs arrive as shared pointers and odometry goes out as one, so a nodelet manager passes them without
// serializing (docs/PERFORMANCE.md).
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <dkff_localization/SetPose.h>
#include <ros/callback_queue.h>
#include <geometry_msgs/TransformStamped.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <std_srvs/Empty.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "dkff_localization/ros/fair_mutex.h"
#include "dkff_localization/ros/localizer_core.h"
#include "dkff_localization/ros/tf_listener.h"

namespace dkff_localization {

/// Topic and service names (relative, remappable; docs/NODE.md).
namespace names {
constexpr const char* kOdometryOutput = "odometry/filtered";
constexpr const char* kPoseOutput = "pose";  ///< the pose of odometry/filtered (robot_localization's `pose`)
constexpr const char* kLocalFilters = "local_filters";  ///< private (~)
constexpr const char* kMap = "map";
constexpr const char* kMapRegionService = "get_map_region";
constexpr const char* kInitialPose = "initialpose";
constexpr const char* kSetPose = "set_pose";  ///< private (~) service; also a topic, as in robot_localization
constexpr const char* kReset = "reset";       ///< private (~)
constexpr const char* kSaveTimeOffsets = "save_time_offsets";  ///< private (~), docs/NODE.md
}  // namespace names

class Localizer {
 public:
  /// Loads the parameters from pnh's namespace; throws ParameterError (naming the key) when they are bad.
  Localizer(ros::NodeHandle nh, ros::NodeHandle pnh);
  ~Localizer();
  /// The validated parameters (the node reads master_watchdog* from them).
  const LocalizerParams& params() const { return core_->params(); }

 private:
  /// One subscription per input, through its type's channel (input_registry.h).
  void subscribeInputs();
  void onTimer(const ros::TimerEvent& e);
  void onOutputTimer(const ros::TimerEvent& e);
  void onClock(const rosgraph_msgs::ClockConstPtr& msg);
  void onOutputClock(const rosgraph_msgs::ClockConstPtr& msg);
  /// Whether sim time t_s [s] is on or past the grid tick next_s of the output period (advances it).
  bool dueTick(double t_s, double& next_s);
  /// One fusion tick (with the inputs' callbacks, in their order): fuse up to `now`.
  void fuse(const ros::Time& now);
  /// One output tick (on its own thread): publish the estimate at `now`, ~local_filters and diagnostics.
  void output(const ros::Time& now);
  void publish(const ros::Time& now);
  void publishStatus(const ros::Time& now);
  void sendTransform(const geometry_msgs::TransformStamped& t);
  /// The receive time [s] given to the core: the clock; with use_sim_time not behind the newest plausible
  /// stamp of the inputs (a replay's /clock lags its messages).
  double receiveTime(double stamp_s);
  /// Counts messages missed before input `input`'s callback: gaps in header.seq (docs/NODE.md).
  void countSequence(std::size_t input, std::uint32_t seq);
  void onMap(const HdMapConstPtr& msg);
  void onMapRegionTimer(const ros::SteadyTimerEvent& e);
  /// initialpose and the set_pose topic: the same path as the ~set_pose service; `source` names it in warnings.
  void onPoseTopic(const geometry_msgs::PoseWithCovarianceStampedConstPtr& msg, const char* source);
  bool onSetPose(SetPose::Request& req, SetPose::Response& res);
  bool onReset(std_srvs::Empty::Request& req, std_srvs::Empty::Response& res);
  /// Writes the time offsets to time_offsets_file (if set) and returns them as YAML in the message.
  bool onSaveTimeOffsets(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  void logFromCore(LocalizerCore::LogLevel level, const std::string& text);

  ros::NodeHandle nh_, pnh_;
  std::shared_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<TfListener> tf_listener_;  ///< started after core_ and stopped first (it calls into core_)

  FairMutex mutex_;  ///< serializes every call into core_ (nodelet callbacks run on several threads), in turn
  std::unique_ptr<LocalizerCore> core_;

  std::vector<ros::Subscriber> subscribers_;
  ros::Subscriber map_sub_, initial_pose_sub_, set_pose_sub_;
  ros::Publisher odom_pub_, pose_pub_, status_pub_, tf_pub_;
  ros::ServiceServer set_pose_srv_, reset_srv_, save_offsets_srv_;
  ros::Timer timer_, output_timer_;  ///< fusion and output ticks on system time
  ros::Subscriber clock_sub_, output_clock_sub_;  ///< fusion and output ticks with use_sim_time
  double next_tick_s_ = 0.0, next_output_tick_s_ = 0.0;  ///< [s] sim time of the next fusion / output tick
  // The output has its own queue and thread: a burst of input callbacks (a link's backlog) or a long fusion in
  // the inputs' queue does not delay it; it waits only for the mutex, which each callback holds briefly.
  ros::CallbackQueue output_queue_;
  std::unique_ptr<ros::AsyncSpinner> output_spinner_;
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;

  // The region service is called from its own queue and thread, so a slow map server never blocks fusion.
  ros::CallbackQueue map_queue_;
  std::unique_ptr<ros::AsyncSpinner> map_spinner_;
  ros::ServiceClient region_client_;
  ros::SteadyTimer region_timer_;

  /// Per input: the last header.seq seen and the messages missing between consecutive ones (a subscriber or
  /// publisher queue overflowed, or the transport lost them).
  struct SequenceGaps {
    bool seen = false;
    std::uint32_t last = 0;
    std::uint64_t missed = 0;
  };
  std::vector<SequenceGaps> sequence_gaps_;
  double newest_stamp_s_ = 0.0;  ///< [s] the newest header stamp not far ahead of the clock or of the others
  ros::Time next_status_time_;  ///< ~local_filters goes out at the first output tick at or after this

  ros::Time last_output_stamp_;  ///< tf2 rejects a transform repeated with the same stamp
  ros::Time first_output_stamp_;  ///< start of the grace period for odom -> base_link to appear
  bool odom_mode_ = false;        ///< map -> odom was published: never switch to map -> base_link after
};

}  // namespace dkff_localization
