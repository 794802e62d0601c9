#include "bag_replay.h"

#include <dkff_localization/ImageLineArray.h>
#include <dkff_localization/ImagePointArray.h>
#include <dkff_localization/PointDetectionArray.h>
#include <dkff_localization/RoadHeight.h>
#include <dkff_localization/SteeringAngle.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <tf2_msgs/TFMessage.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "dkff_localization/ros/input_channel.h"
#include "dkff_localization/ros/input_registry.h"
#include "dkff_localization/ros/time_offset_seeds.h"
#include "estimate_csv.h"

namespace dkff_localization {
namespace replay {

namespace {

double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// Adds the thread CPU time of its scope to `*total` (null: not timed; the clock is a system call, two per
/// message were a tenth of the replay's time).
class CpuTimer {
 public:
  explicit CpuTimer(double* total) : total_(total), start_(total ? threadCpuSeconds() : 0.0) {}
  ~CpuTimer() {
    if (total_) *total_ += threadCpuSeconds() - start_;
  }

 private:
  double* total_;
  double start_;
};

const char* kHdMapType = "dkff_localization/HdMap";

}  // namespace

std::string normalizeTopic(const std::string& topic) {
  std::size_t i = 0;
  while (i < topic.size() && topic[i] == '/') ++i;
  return topic.substr(i);
}

BagReplay::BagReplay(const LocalizerParams& params, ReplayOptions options)
    : params_(params), options_(std::move(options)) {}

BagReplay::~BagReplay() {
  if (estimate_csv_ != nullptr) std::fclose(estimate_csv_);
  if (status_csv_ != nullptr) std::fclose(status_csv_);
  if (writing_bag_) out_->close();
}

std::optional<HdMap> BagReplay::readMap(const std::string& path) const {
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  rosbag::View view(bag);
  for (const rosbag::MessageInstance& m : view) {
    if (m.getDataType() != kHdMapType) continue;
    if (HdMap::ConstPtr map = m.instantiate<HdMap>()) return *map;
  }
  return std::nullopt;
}

ReplayResult BagReplay::run() {
  const auto wall_start = std::chrono::steady_clock::now();
  rosbag::Bag bag(options_.input_bag, rosbag::bagmode::Read);
  // Only the connections the localizer (or --copy) reads are decompressed and parsed: the inputs, their
  // CameraInfo, TF and the map; the outputs are stamped on the whole bag's time span, as before.
  rosbag::View all(bag);
  if (all.size() == 0) throw std::runtime_error(options_.input_bag + ": the bag has no messages");
  const double t_begin = all.getBeginTime().toSec(), t_end = all.getEndTime().toSec();
  result_.bag_duration_s = t_end - t_begin;
  input_topics_.clear();
  info_topics_.clear();
  for (const InputParams& in : params_.inputs) {
    input_topics_.push_back(normalizeTopic(in.topic));
    info_topics_.push_back(in.camera_info_topic.empty() ? std::string() : normalizeTopic(in.camera_info_topic));
  }
  rosbag::View view(bag, [this](const rosbag::ConnectionInfo* c) { return wanted(*c); });

  // The whole bag fits in the TF cache: a message may look up any transform of its time.
  tf_ = std::make_shared<tf2::BufferCore>(ros::Duration(result_.bag_duration_s + 60.0));
  core_ = std::make_unique<LocalizerCore>(params_, tf_,
                                          [](LocalizerCore::LogLevel level, const std::string& text) {
                                            if (level != LocalizerCore::LogLevel::kInfo)
                                              std::fprintf(stderr, "dkff_replay: %s\n", text.c_str());
                                          });
  // The bag is read in record order: nothing to wait for unless asked.
  core_->setWaitForInputs(params_.wait_for_inputs == "always");

  if (!options_.map_bag.empty()) {
    std::optional<HdMap> map = readMap(options_.map_bag);
    if (!map) throw std::runtime_error(options_.map_bag + ": no " + std::string(kHdMapType) + " message");
    core_->setMap(*map);
    result_.had_map = true;
  }
  if (!options_.output_bag.empty()) {
    out_ = std::make_unique<rosbag::Bag>(options_.output_bag, rosbag::bagmode::Write);
    status_topic_ = "/" + normalizeTopic(options_.node_name) + "/local_filters";
    writing_bag_ = true;
  }
  if (!options_.estimate_csv.empty()) {
    estimate_csv_ = std::fopen(options_.estimate_csv.c_str(), "w");
    if (estimate_csv_ == nullptr) throw std::runtime_error(options_.estimate_csv + ": cannot write");
    writeEstimateCsvHeader(estimate_csv_);
  }
  if (!options_.status_csv.empty()) {
    status_csv_ = std::fopen(options_.status_csv.c_str(), "w");
    if (status_csv_ == nullptr) throw std::runtime_error(options_.status_csv + ": cannot write");
    std::fprintf(
        status_csv_,
        "stamp_s,name,type,used,rejected_gate,rejected_invalid,dropped_late,nis,nis_average,consistency,"
        "excluded,time_offset_s,time_offset_stddev_s\n");
  }

  const double period_s = 1.0 / params_.frequency_hz;
  double next_tick_s = std::ceil(t_begin / period_s) * period_s;
  for (const rosbag::MessageInstance& m : view) {
    const double t = m.getTime().toSec();
    while (next_tick_s <= t) {
      emitOutputs(next_tick_s);
      next_tick_s += period_s;
    }
    onMessage(m, t);
  }
  emitOutputs(std::max(t_end, next_tick_s - period_s));
  // Like the node on shutdown: the time offsets at the end of the bag seed the next run (issue 8).
  std::string error;
  if (!params_.time_offsets_file.empty() &&
      !writeTimeOffsetSeeds(*core_, params_.time_offsets_file, t_end, &error)) {
    throw std::runtime_error("time offsets not saved: " + error);
  }
  result_.epochs = core_->dkffStatistics().epochs;
  result_.refilters = core_->dkffStatistics().refilters;
  result_.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result_;
}

bool BagReplay::wanted(const rosbag::ConnectionInfo& c) const {
  const Route r = routeOf(c.topic, c.datatype, c.md5sum);
  return r.tf || r.tf_static || r.map || r.copy || !r.inputs.empty() || !r.infos.empty();
}

BagReplay::Route BagReplay::routeOf(const std::string& raw_topic, const std::string& datatype,
                                    const std::string& md5sum) const {
  const std::string topic = normalizeTopic(raw_topic);
  Route r;
  r.tf = topic == "tf";
  r.tf_static = topic == "tf_static";
  r.map = datatype == kHdMapType && options_.map_bag.empty();
  for (std::size_t i = 0; i < params_.inputs.size(); ++i) {
    if (!info_topics_[i].empty() && info_topics_[i] == topic) r.infos.push_back(i);
    if (input_topics_[i] != topic) continue;
    r.inputs.push_back(i);
    // The type is the connection's: checked here once, not per message.
    const InputChannel& channel = *inputType(params_.inputs[i].type).channel;
    if (datatype != channel.dataType() || md5sum != channel.md5Sum()) r.mistyped.push_back(i);
  }
  if (!options_.output_bag.empty()) {
    for (const auto& copy : options_.copy_topics) r.copy = r.copy || normalizeTopic(copy) == topic;
  }
  return r;
}

void BagReplay::onMessage(const rosbag::MessageInstance& m, double now_s) {
  auto found = routes_.find(&m.getTopic());
  if (found == routes_.end()) {
    found = routes_.emplace(&m.getTopic(), routeOf(m.getTopic(), m.getDataType(), m.getMD5Sum())).first;
  }
  const Route& route = found->second;
  if (route.tf || route.tf_static) {
    if (tf2_msgs::TFMessage::ConstPtr tf = m.instantiate<tf2_msgs::TFMessage>()) {
      for (const auto& t : tf->transforms) {
        try {
          tf_->setTransform(t, "bag", route.tf_static);
        } catch (const std::exception&) {
          // A malformed transform (NaN, empty frame) is skipped, as the node's listener would.
        }
      }
      if (route.tf_static) core_->staticTransformsChanged();
    }
  } else if (route.map) {
    if (HdMap::ConstPtr map = m.instantiate<HdMap>()) {
      CpuTimer timer(options_.time_core ? &result_.core_s : nullptr);
      core_->setMap(*map);
      result_.had_map = true;
    }
  }
  for (std::size_t i : route.infos) {
    if (auto msg = m.instantiate<sensor_msgs::CameraInfo>()) {
      CpuTimer timer(options_.time_core ? &result_.core_s : nullptr);
      core_->addCameraInfo(i, *msg);
    }
  }
  for (std::size_t i : route.inputs) {
    addInput(i, m, now_s, std::find(route.mistyped.begin(), route.mistyped.end(), i) != route.mistyped.end());
  }
  if (writing_bag_ && route.copy) out_->write(m.getTopic(), m.getTime(), m);
}

namespace {

/// The stream rosbag copies a message's serialized bytes into (MessageInstance::write calls advance(size)
/// once): the record header is parsed once per message, where size() and an OStream of that size parse it
/// three times.
class GrowingBuffer {
 public:
  explicit GrowingBuffer(std::vector<std::uint8_t>& bytes) : bytes_(bytes) {}
  std::uint8_t* advance(std::uint32_t n) {
    if (bytes_.size() < n) bytes_.resize(n);  // the buffer only grows: no allocation per message
    size_ = n;
    return bytes_.data();
  }
  std::uint32_t size() const { return size_; }

 private:
  std::vector<std::uint8_t>& bytes_;
  std::uint32_t size_ = 0;
};

}  // namespace

void BagReplay::addInput(std::size_t i, const rosbag::MessageInstance& m, double now_s, bool mistyped) {
  const InputParams& in = params_.inputs[i];
  CpuTimer timer(options_.time_core ? &result_.core_s : nullptr);
  // The registry's channel of the input's type (input_registry.cpp) takes the bag's serialized bytes.
  const InputChannel& channel = *inputType(in.type).channel;
  if (mistyped) {
    std::fprintf(stderr, "dkff_replay: %s is %s, not the type input '%s' expects; skipped\n",
                 m.getTopic().c_str(), m.getDataType().c_str(), in.name.c_str());
    return;
  }
  GrowingBuffer bytes(message_bytes_);
  m.write(bytes);
  channel.feed(*core_, i, message_bytes_.data(), bytes.size(), now_s);
  ++result_.messages;
}

void BagReplay::emitOutputs(double t_s) {
  nav_msgs::Odometry odom;
  LocalFilterStatusArray status;
  ros::Time stamp;
  stamp.fromSec(t_s);
  bool have_estimate = false;
  {
    CpuTimer timer(options_.time_core ? &result_.core_s : nullptr);
    core_->update(t_s);
    // The status is built only for a reader: the output bag, or the status CSV when a row is due.
    if (writing_bag_ || (status_csv_ != nullptr && t_s >= next_status_s_)) status = core_->filterStatus(stamp);
    // The estimate (a prediction to t_s and its covariance) likewise: without the CSV or the output bag only
    // the ticks with an estimate are counted (update() resets a non-finite one).
    have_estimate = writing_bag_ || estimate_csv_ != nullptr ? core_->odometry(t_s, odom) : core_->initialized();
  }
  if (writing_bag_) {
    out_->write(status_topic_, stamp, status);
    if (have_estimate) out_->write("/odometry/filtered", stamp, odom);
  }
  if (status_csv_ != nullptr && t_s >= next_status_s_) {
    next_status_s_ = t_s + options_.status_period_s;
    for (const auto& f : status.filters) {
      std::fprintf(status_csv_, "%.9f,%s,%s,%llu,%llu,%llu,%llu,%.6g,%.6g,%.6g,%d,%.6g,%.6g\n", t_s,
                   f.name.c_str(), f.type.c_str(), static_cast<unsigned long long>(f.used),
                   static_cast<unsigned long long>(f.rejected_gate),
                   static_cast<unsigned long long>(f.rejected_invalid),
                   static_cast<unsigned long long>(f.dropped_late), f.nis, f.nis_average, f.consistency,
                   f.excluded ? 1 : 0, f.time_offset, f.time_offset_stddev);
    }
  }
  if (!have_estimate) return;
  ++result_.estimates;
  if (estimate_csv_ != nullptr) writeEstimateRow(estimate_csv_, odom);
}

}  // namespace replay
}  // namespace dkff_localization
