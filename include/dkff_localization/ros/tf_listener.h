// The node's TF input in place of tf2_ros::TransformListener: /tf and /tf_static into the buffer from a
// callback queue and thread of their own, as that listener does, and a call after each /tf_static message is
// in the buffer, so that the static-extrinsics cache (transform_cache.h) is invalidated after the change and
// never before it.
#pragma once

#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <tf2/buffer_core.h>
#include <tf2_msgs/TFMessage.h>

#include <functional>
#include <memory>

namespace dkff_localization {

class TfListener {
 public:
  /// `static_changed` runs on the listener's thread after the transforms of a /tf_static message were set.
  TfListener(tf2::BufferCore& buffer, ros::NodeHandle nh, std::function<void()> static_changed);
  ~TfListener();  ///< stops the thread: no call after it returns

 private:
  void onMessage(const ros::MessageEvent<const tf2_msgs::TFMessage>& event, bool is_static);

  tf2::BufferCore& buffer_;
  std::function<void()> static_changed_;
  ros::CallbackQueue queue_;
  ros::NodeHandle nh_;
  ros::Subscriber tf_sub_, static_sub_;
  std::unique_ptr<ros::AsyncSpinner> spinner_;
  ros::Time last_update_;
};

}  // namespace dkff_localization
