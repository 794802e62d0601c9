// Offline replay of a bag through LocalizerCore (the code the nodelet runs), as fast as the CPU allows: the
// bag's messages in record-time order; TF from /tf and /tf_static into a tf2 buffer; the HdMap from the `map`
// topic (of this bag or of a separate map bag); outputs at the configured `frequency` of bag time, exactly
// as the node's timer would produce them.
#pragma once

#include <dkff_localization/HdMap.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <tf2/buffer_core.h>

#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "dkff_localization/ros/localizer_core.h"

namespace dkff_localization {
namespace replay {

struct ReplayOptions {
  std::string input_bag;
  std::string map_bag;       ///< optional: take the HdMap from here instead of input_bag
  std::string output_bag;    ///< optional: odometry/filtered, ~local_filters and copied topics
  std::string estimate_csv;  ///< optional: evaluation/recorder.py CSV (stamp, x, y, z, yaw, cov)
  std::string status_csv;    ///< optional: local filter statuses at status_period_s
  std::string node_name = "dkff_localization";  ///< namespace of ~local_filters in the output bag
  std::vector<std::string> copy_topics = {"ground_truth/odom", "gps/fix", "map"};
  double status_period_s = 1.0;  ///< [s] bag time between rows of status_csv
  bool time_core = false;        ///< measure ReplayResult::core_s (thread CPU around every localizer call)
};

struct ReplayResult {
  double bag_duration_s = 0.0;  ///< [s] record time from the first to the last message
  double wall_s = 0.0;          ///< [s] whole replay, bag reading and writing included
  double core_s = 0.0;          ///< [s] CPU spent inside LocalizerCore (messages, update, outputs); time_core
  std::size_t messages = 0;     ///< input messages given to the localizer
  std::size_t estimates = 0;    ///< odometry/filtered outputs
  std::uint64_t epochs = 0;     ///< fusion epochs run (re-filtered ones counted again)
  std::uint64_t refilters = 0;  ///< rewinds for out-of-order measurements
  bool had_map = false;
};

class BagReplay {
 public:
  /// Throws ParameterError for bad parameters, rosbag::BagException for unreadable bags.
  BagReplay(const LocalizerParams& params, ReplayOptions options);
  ~BagReplay();

  ReplayResult run();

 private:
  /// What the replay does with the messages of one connection, worked out once per connection.
  struct Route {
    bool tf = false, tf_static = false, map = false, copy = false;
    std::vector<std::size_t> inputs, infos;  ///< indices into params_.inputs
    std::vector<std::size_t> mistyped;       ///< of `inputs`: the connection's type (or MD5) is not the channel's
  };
  /// A connection the replay reads: an input, its CameraInfo, TF, the map, or a --copy topic.
  bool wanted(const rosbag::ConnectionInfo& c) const;
  Route routeOf(const std::string& topic, const std::string& datatype, const std::string& md5sum) const;
  void onMessage(const rosbag::MessageInstance& m, double now_s);
  void addInput(std::size_t i, const rosbag::MessageInstance& m, double now_s, bool mistyped);
  void emitOutputs(double t_s);
  void writeStatusCsv(double t_s);
  std::optional<HdMap> readMap(const std::string& path) const;

  LocalizerParams params_;
  ReplayOptions options_;
  std::vector<std::string> input_topics_, info_topics_;  ///< per input, normalized (info: "" = none)
  std::vector<std::uint8_t> message_bytes_;  ///< an input message's serialized bytes, for its type's channel
  std::shared_ptr<tf2::BufferCore> tf_;
  std::unique_ptr<LocalizerCore> core_;
  /// Keyed by the address of the connection's topic (MessageInstance::getTopic() refers to the bag's own
  /// ConnectionInfo, one per connection): no string is built or compared per message.
  std::unordered_map<const std::string*, Route> routes_;
  /// Only with --output: each rosbag::Bag constructs an encryptor plugin loader (a rospack crawl).
  std::unique_ptr<rosbag::Bag> out_;
  std::string status_topic_;  ///< <node_name>/local_filters in the output bag
  bool writing_bag_ = false;
  std::FILE* estimate_csv_ = nullptr;
  std::FILE* status_csv_ = nullptr;
  double next_status_s_ = -1.0;
  ReplayResult result_;
};

/// Topic names compare without their leading '/' (rosbag record keeps root-relative names as '/name').
std::string normalizeTopic(const std::string& topic);

}  // namespace replay
}  // namespace dkff_localization
