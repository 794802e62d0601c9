// The ROS I/O around LocalizerCore: parameters from the private namespace, one subscription per configured
// input (and its CameraInfo), the map (latched topic or region service), initialpose, ~set_pose, ~reset and
// ~save_time_offsets (also written to time_offsets_file on shutdown),
// and at `frequency` Hz: odometry/filtered, TF map->odom (or map->base_link), ~local_filters and /diagnostics.
// Used by the nodelet and the standalone node alike.
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <dkff_localization/SetPose.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <std_srvs/Empty.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "dkff_localization/ros/localizer_core.h"

namespace dkff_localization {

/// Topic and service names (relative, remappable; DESIGN.md section 5).
namespace names {
constexpr const char* kOdometryOutput = "odometry/filtered";
constexpr const char* kLocalFilters = "local_filters";  ///< private (~)
constexpr const char* kMap = "map";
constexpr const char* kMapRegionService = "get_map_region";
constexpr const char* kInitialPose = "initialpose";
constexpr const char* kSetPose = "set_pose";  ///< private (~)
constexpr const char* kReset = "reset";       ///< private (~)
constexpr const char* kSaveTimeOffsets = "save_time_offsets";  ///< private (~), docs/LATENCY.md
}  // namespace names

class Localizer {
 public:
  /// Loads the parameters from pnh's namespace; throws ParameterError (naming the key) when they are bad.
  Localizer(ros::NodeHandle nh, ros::NodeHandle pnh);
  ~Localizer();
  /// The validated parameters (the node reads master_watchdog* from them).
  const LocalizerParams& params() const { return core_->params(); }

 private:
  void subscribeInputs();
  void onTimer(const ros::TimerEvent& e);
  void publish(const ros::Time& now);
  void onMap(const HdMapConstPtr& msg);
  void onMapRegionTimer(const ros::TimerEvent& e);
  void onInitialPose(const geometry_msgs::PoseWithCovarianceStampedConstPtr& msg);
  bool onSetPose(SetPose::Request& req, SetPose::Response& res);
  bool onReset(std_srvs::Empty::Request& req, std_srvs::Empty::Response& res);
  /// Writes the time offsets to time_offsets_file (if set) and returns them as YAML in the message.
  bool onSaveTimeOffsets(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  void logFromCore(LocalizerCore::LogLevel level, const std::string& text);

  ros::NodeHandle nh_, pnh_;
  std::shared_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;

  std::mutex mutex_;  ///< serializes every call into core_ (nodelet callbacks run on several threads)
  std::unique_ptr<LocalizerCore> core_;

  std::vector<ros::Subscriber> subscribers_;
  ros::Subscriber map_sub_, initial_pose_sub_;
  ros::Publisher odom_pub_, status_pub_;
  ros::ServiceServer set_pose_srv_, reset_srv_, save_offsets_srv_;
  ros::Timer timer_;
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;

  // The region service is called from its own queue and thread, so a slow map server never blocks fusion.
  ros::CallbackQueue map_queue_;
  std::unique_ptr<ros::AsyncSpinner> map_spinner_;
  ros::ServiceClient region_client_;
  ros::Timer region_timer_;

  ros::Time last_output_stamp_;  ///< tf2 rejects a transform repeated with the same stamp
  ros::Time first_output_stamp_;  ///< start of the grace period for odom -> base_link to appear
  bool odom_mode_ = false;        ///< map -> odom was published: never switch to map -> base_link after
};

}  // namespace dkff_localization
