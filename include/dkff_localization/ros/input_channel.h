// The message side of an input type (its registry entry's `channel`, input_registry.h): which message class
// it subscribes and which LocalizerCore entry point takes its messages, for the node's subscriptions
// (Localizer) and the bag replay (serialized bytes: no rosbag here) alike, so that neither switches on the type.
#pragma once

#include <ros/node_handle.h>
#include <ros/serialization.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <typeinfo>

#include "dkff_localization/ros/localizer_core.h"

namespace dkff_localization {

/// The node's side of a subscription callback: runs `deliver(core, now_s)` for message `seq` / `stamp_s`
/// of input `input` (under the node's lock, with its receive time).
using MessageGate = std::function<void(std::size_t input, std::uint32_t seq, double stamp_s,
                                       const std::function<void(LocalizerCore&, double now_s)>& deliver)>;

class InputChannel {
 public:
  virtual ~InputChannel() = default;
  /// Subscribes the input's topic; every message passes through `gate`.
  virtual ros::Subscriber subscribe(ros::NodeHandle& nh, std::size_t input, const InputParams& in,
                                    const MessageGate& gate) const = 0;
  /// The ROS data type of its messages ("sensor_msgs/NavSatFix").
  virtual std::string dataType() const = 0;
  virtual std::string md5Sum() const = 0;  ///< of that message definition
  /// Deserializes a message of dataType() (a bag's bytes, dkff_replay) and hands it to `core`.
  virtual void feed(LocalizerCore& core, std::size_t input, const std::uint8_t* data, std::uint32_t size,
                    double now_s) const = 0;
  /// Hands `msg` (of C++ type `type`) to `core`; false when that is not the type's message class.
  virtual bool deliver(LocalizerCore& core, std::size_t input, const void* msg, const std::type_info& type,
                       double now_s) const = 0;
};

template <class M>
class TypedInputChannel : public InputChannel {
 public:
  using Add = void (LocalizerCore::*)(std::size_t, const M&, double);
  explicit TypedInputChannel(Add add) : add_(add) {}

  ros::Subscriber subscribe(ros::NodeHandle& nh, std::size_t input, const InputParams& in,
                            const MessageGate& gate) const override {
    // By shared pointer: from a publisher in the same nodelet manager the message arrives without a copy.
    using Ptr = boost::shared_ptr<const M>;
    const Add add = add_;
    boost::function<void(const Ptr&)> cb = [input, add, gate](const Ptr& m) {
      gate(input, m->header.seq, m->header.stamp.toSec(),
           [&](LocalizerCore& core, double now_s) { (core.*add)(input, *m, now_s); });
    };
    return nh.subscribe<M>(in.topic, in.queue_size, cb, ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  }

  std::string dataType() const override { return ros::message_traits::datatype<M>(); }
  std::string md5Sum() const override { return ros::message_traits::md5sum<M>(); }

  void feed(LocalizerCore& core, std::size_t input, const std::uint8_t* data, std::uint32_t size,
            double now_s) const override {
    M msg;
    ros::serialization::IStream stream(const_cast<std::uint8_t*>(data), size);  // IStream only reads
    ros::serialization::deserialize(stream, msg);
    (core.*add_)(input, msg, now_s);
  }

  bool deliver(LocalizerCore& core, std::size_t input, const void* msg, const std::type_info& type,
               double now_s) const override {
    if (type != typeid(M)) return false;
    (core.*add_)(input, *static_cast<const M*>(msg), now_s);
    return true;
  }

 private:
  Add add_;
};

/// The channel of messages of class M that `add` takes (&LocalizerCore::addGps, or
/// &LocalizerCore::addConverted<M, &convertX> for a type whose converter needs nothing but the message).
template <class M>
std::shared_ptr<const InputChannel> inputChannel(void (LocalizerCore::*add)(std::size_t, const M&, double)) {
  return std::make_shared<TypedInputChannel<M>>(add);
}

/// Hands `msg` to input `input` of `core` through its type's channel; false (and nothing done) when M is not
/// the message class of that input's type.
bool deliverMessage(LocalizerCore& core, std::size_t input, const void* msg, const std::type_info& type, double now_s);
template <class M>
bool deliverMessage(LocalizerCore& core, std::size_t input, const M& msg, double now_s) {
  return deliverMessage(core, input, &msg, typeid(M), now_s);
}

}  // namespace dkff_localization
