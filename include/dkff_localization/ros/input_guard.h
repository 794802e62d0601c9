// Checks every input message passes before conversion (docs/ROBUSTNESS.md): exact duplicates over the
// out-of-order window, array sizes, sensor frames that are world frames, and bounded warning throttling;
// and the checks of a pose request (set_pose, initialpose) against the clock and the map.
#pragma once

#include <dkff_localization/ImageLineArray.h>
#include <dkff_localization/ImagePointArray.h>
#include <dkff_localization/PointDetectionArray.h>
#include <ros/serialization.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <deque>
#include <string>
#include <unordered_set>
#include <vector>

#include "dkff_localization/ros/initializer.h"
#include "dkff_localization/ros/parameters.h"

namespace dkff_localization {

/// FNV-1a's multiply-xor over the bytes, a 64-bit word per step.
std::uint64_t hashBytes(const std::uint8_t* data, std::size_t size);

/// Hash of a message's serialized form (header stamp and every field) without header.seq, which a publisher
/// sets anew for every message it sends (a relay re-sending a message gives it a new seq): two messages with
/// the same hash and stamp are taken for the same message sent twice.
template <class Msg>
std::uint64_t messageHash(const Msg& msg) {
  const std::uint32_t n = ros::serialization::serializationLength(msg);
  // One buffer per thread, grown to the largest message: no allocation per message.
  thread_local std::vector<std::uint8_t> buffer;
  if (buffer.size() < n) buffer.resize(n);
  ros::serialization::OStream stream(buffer.data(), n);
  ros::serialization::serialize(stream, msg);
  // The header is the first field of every input message: its seq (uint32, little endian) comes first.
  const std::uint32_t seq = msg.header.seq;
  if (n >= 4 && std::memcmp(buffer.data(), &seq, 4) == 0) std::memset(buffer.data(), 0, 4);
  return hashBytes(buffer.data(), n);
}

/// Elements of an array message (0 for the others): those have a bound (robustness.max_array_size).
inline std::size_t arraySize(const PointDetectionArray& m) { return m.detections.size(); }
inline std::size_t arraySize(const ImagePointArray& m) { return m.points.size(); }
inline std::size_t arraySize(const ImageLineArray& m) { return m.lines.size(); }
template <class Msg>
std::size_t arraySize(const Msg&) {
  return 0;
}

/// The messages of one input seen within a time window, by stamp and content: a message sent again (a
/// relay replaying its buffer, a driver re-publishing) is recognized over the whole out-of-order window,
/// not only among the last few stamps. Memory: at most max_entries (the oldest are forgotten first).
class DuplicateFilter {
 public:
  explicit DuplicateFilter(double window_s, std::size_t max_entries = 100000)
      : window_s_(window_s), max_entries_(max_entries) {}
  /// True when (stamp, hash) was seen within the window before stamp_s; else remembers it.
  bool seenBefore(double stamp_s, std::uint64_t hash);
  void clear();
  std::size_t size() const { return order_.size(); }

 private:
  struct Entry {
    double stamp_s;
    std::uint64_t key;
  };
  static std::uint64_t key(double stamp_s, std::uint64_t hash);
  double window_s_;
  std::size_t max_entries_;
  double newest_s_ = -1e300;
  std::deque<Entry> order_;  ///< in arrival order, for forgetting
  std::unordered_multiset<std::uint64_t> keys_;
};

/// What a warning is about: the throttle is keyed by (input, kind), never by the text (which may name a
/// frame or a number and so would make a new key per message).
enum class WarnKind {
  kRejected,
  kNoTransform,
  kWaiting,
  kItemsRejected,
  kDroppedByFilter,
  kDuplicate,
  kTooLarge,
  kCameraInfo,
  kNoCandidate,
  kCount
};

/// One warning per (input, kind) per period [s] of the ROS clock; memory fixed by the inputs and kinds.
class WarningThrottle {
 public:
  WarningThrottle(std::size_t inputs, double period_s);
  /// True when a warning of this kind for this input may be logged at now_s (and records it).
  bool allow(std::size_t input, WarnKind kind, double now_s);

 private:
  double period_s_;
  std::vector<double> last_s_;  ///< inputs x kinds; NaN = never
};

/// Why a sensor frame id is unusable (empty when fine): a world frame (map, odom) taken as a sensor frame
/// would turn the vehicle's position into a lever arm hundreds of metres long.
std::string sensorFrameProblem(const std::string& frame_id, const LocalizerParams& params);

/// Why a pose request is refused (empty when accepted): a stamp more than time_jump_threshold ahead of the
/// clock or older than the out-of-order window (now_s > 0 only), a position beyond
/// robustness.max_distance_from_map_origin, a position stddev beyond robustness.max_pose_position_stddev or a
/// yaw stddev beyond pi. `s` is the state fromPose() built.
std::string poseRequestProblem(const InitialState& s, const core::StateIndex& idx, double now_s,
                               const LocalizerParams& params);

}  // namespace dkff_localization
