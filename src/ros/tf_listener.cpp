// The node's /tf and /tf_static subscriptions (tf_listener.h).
#include "dkff_localization/ros/tf_listener.h"

#include <boost/function.hpp>
#include <exception>

namespace dkff_localization {

TfListener::TfListener(tf2::BufferCore& buffer, ros::NodeHandle nh, std::function<void()> static_changed)
    : buffer_(buffer), static_changed_(std::move(static_changed)), nh_(nh) {
  nh_.setCallbackQueue(&queue_);
  using Event = ros::MessageEvent<const tf2_msgs::TFMessage>;
  // The queue sizes and transport of tf2_ros::TransformListener.
  tf_sub_ = nh_.subscribe<tf2_msgs::TFMessage>("/tf", 100, boost::function<void(const Event&)>(
                                                               [this](const Event& e) { onMessage(e, false); }),
                                               ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  static_sub_ = nh_.subscribe<tf2_msgs::TFMessage>(
      "/tf_static", 100, boost::function<void(const Event&)>([this](const Event& e) { onMessage(e, true); }));
  spinner_ = std::make_unique<ros::AsyncSpinner>(1, &queue_);
  spinner_->start();
}

TfListener::~TfListener() {
  spinner_->stop();
  tf_sub_.shutdown();
  static_sub_.shutdown();
}

void TfListener::onMessage(const ros::MessageEvent<const tf2_msgs::TFMessage>& event, bool is_static) {
  // A clock that went back (a bag played again) would leave transforms of the future in the buffer.
  const ros::Time now = ros::Time::now();
  if (now < last_update_) {
    ROS_WARN("dkff_localization: the clock jumped back by %.3f s; clearing the TF buffer",
             (last_update_ - now).toSec());
    buffer_.clear();
  }
  last_update_ = now;
  const std::string authority = event.getPublisherName();
  for (const auto& t : event.getConstMessage()->transforms) {
    try {
      buffer_.setTransform(t, authority, is_static);
    } catch (const std::exception& e) {
      ROS_ERROR_THROTTLE(5.0, "dkff_localization: transform %s -> %s refused: %s", t.header.frame_id.c_str(),
                         t.child_frame_id.c_str(), e.what());
    }
  }
  if (is_static && static_changed_) static_changed_();
}

}  // namespace dkff_localization
