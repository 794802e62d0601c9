#include "dkff_localization/ros/input_channel.h"
#include "dkff_localization/ros/input_registry.h"
#include "dkff_localization/ros/localizer.h"

#include <dkff_localization/GetMapRegion.h>
#include <geometry_msgs/TransformStamped.h>
#include <tf2_msgs/TFMessage.h>

#include <boost/function.hpp>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>

#include "dkff_localization/ros/diagnostics.h"
#include "dkff_localization/ros/message_checks.h"
#include "dkff_localization/ros/time_offset_seeds.h"

namespace dkff_localization {

namespace {

/// [s] of output during which TF waits for an odom -> base_link transform before publishing map -> base_link.
constexpr double kOdomGraceS = 1.0;

geometry_msgs::TransformStamped toTransformMsg(const core::Isometry3& T, const ros::Time& stamp,
                                               const std::string& parent, const std::string& child) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.translation.x = T.translation().x();
  t.transform.translation.y = T.translation().y();
  t.transform.translation.z = T.translation().z();
  const Eigen::Quaterniond q(T.linear());
  t.transform.rotation.w = q.w();
  t.transform.rotation.x = q.x();
  t.transform.rotation.y = q.y();
  t.transform.rotation.z = q.z();
  return t;
}

core::Isometry3 poseToIsometry(const geometry_msgs::Pose& p) {
  core::Isometry3 T = core::Isometry3::Identity();
  T.linear() = Eigen::Quaterniond(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z)
                   .normalized()
                   .toRotationMatrix();
  T.translation() = core::Vector3(p.position.x, p.position.y, p.position.z);
  return T;
}

XmlRpc::XmlRpcValue privateParameters(const ros::NodeHandle& pnh) {
  XmlRpc::XmlRpcValue tree;
  pnh.getParam(pnh.getNamespace(), tree);  // absent namespace -> invalid value -> "inputs missing"
  return tree;
}

}  // namespace

Localizer::Localizer(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {
  std::vector<std::string> unused;
  const LocalizerParams params = loadLocalizerParams(privateParameters(pnh_), &unused);
  for (const auto& key : unused) ROS_WARN("dkff_localization: unknown parameter %s ignored (misspelled?)", key.c_str());

  tf_buffer_ = std::make_shared<tf2_ros::Buffer>();
  core_ = std::make_unique<LocalizerCore>(
      params, tf_buffer_, [this](LocalizerCore::LogLevel level, const std::string& text) { logFromCore(level, text); });
  tf_listener_ = std::make_unique<TfListener>(*tf_buffer_, nh_, [this] {
    std::lock_guard<FairMutex> lock(mutex_);
    core_->staticTransformsChanged();
  });

  core_->setWaitForInputs(params.wait_for_inputs == "always" ||
                          (params.wait_for_inputs == "auto" && ros::Time::isSimTime()));
  odom_pub_ = nh_.advertise<nav_msgs::Odometry>(names::kOdometryOutput, 10);
  tf_pub_ = nh_.advertise<tf2_msgs::TFMessage>("/tf", 100);
  pose_pub_ = nh_.advertise<geometry_msgs::PoseWithCovarianceStamped>(names::kPoseOutput, 10);
  status_pub_ = pnh_.advertise<LocalFilterStatusArray>(names::kLocalFilters, 10);
  subscribeInputs();
  using PoseCallback = boost::function<void(const geometry_msgs::PoseWithCovarianceStampedConstPtr&)>;
  initial_pose_sub_ = nh_.subscribe(names::kInitialPose, 1,
                                    PoseCallback([this](const auto& m) { onPoseTopic(m, names::kInitialPose); }));
  set_pose_sub_ = nh_.subscribe(names::kSetPose, 1,
                                PoseCallback([this](const auto& m) { onPoseTopic(m, names::kSetPose); }));
  set_pose_srv_ = pnh_.advertiseService(names::kSetPose, &Localizer::onSetPose, this);
  reset_srv_ = pnh_.advertiseService(names::kReset, &Localizer::onReset, this);
  save_offsets_srv_ = pnh_.advertiseService(names::kSaveTimeOffsets, &Localizer::onSaveTimeOffsets, this);

  if (params.map.source == "topic") {
    map_sub_ = nh_.subscribe(names::kMap, 1, &Localizer::onMap, this);
  } else if (params.map.source == "service") {
    region_client_ = nh_.serviceClient<GetMapRegion>(names::kMapRegionService);
    // A steady timer: a ros::Timer polls the clock every millisecond under use_sim_time (roscpp's
    // TimerManager), and this check needs no sim time.
    ros::SteadyTimerOptions options(ros::WallDuration(params.map.request_period_s),
                                    boost::bind(&Localizer::onMapRegionTimer, this, boost::placeholders::_1),
                                    &map_queue_);
    region_timer_ = nh_.createSteadyTimer(options);
    map_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &map_queue_);
    map_spinner_->start();
  }

  diagnostics_ = std::make_unique<diagnostic_updater::Updater>(nh_, pnh_, pnh_.getNamespace());
  diagnostics_->setHardwareID("dkff_localization");
  diagnostics_->add("filter", [this](diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<FairMutex> lock(mutex_);
    fillFilterDiagnostics(*core_, ros::Time::now().toSec(), stat);
  });
  for (std::size_t i = 0; i < params.inputs.size(); ++i) {
    diagnostics_->add("input " + params.inputs[i].name, [this, i](diagnostic_updater::DiagnosticStatusWrapper& stat) {
      std::lock_guard<FairMutex> lock(mutex_);
      fillInputDiagnostics(*core_, i, ros::Time::now().toSec(), stat);
    });
  }

  // The fusion ticks in the inputs' queue, after the callbacks before it; the output ticks on its own thread.
  ros::NodeHandle output_nh(nh_);
  output_nh.setCallbackQueue(&output_queue_);
  if (ros::Time::isSimTime()) {
    // Ticks from /clock itself: roscpp's ros::Timer wakes every millisecond of wall time under sim time to
    // look at the clock (3 % of a core idle); this callback runs once per clock message and works on ticks only.
    clock_sub_ = nh_.subscribe("/clock", 10, &Localizer::onClock, this, ros::TransportHints().tcpNoDelay());
    output_clock_sub_ =
        output_nh.subscribe("/clock", 10, &Localizer::onOutputClock, this, ros::TransportHints().tcpNoDelay());
  } else {
    timer_ = nh_.createTimer(ros::Duration(1.0 / params.frequency_hz), &Localizer::onTimer, this);
    output_timer_ = output_nh.createTimer(ros::Duration(1.0 / params.frequency_hz), &Localizer::onOutputTimer, this);
  }
  output_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &output_queue_);
  output_spinner_->start();
  ROS_INFO("dkff_localization: %s model, %s profile, %zu inputs, output at %.1f Hz", params.model.c_str(),
           params.carProfile() ? "car" : "skid", params.inputs.size(), params.frequency_hz);
}

Localizer::~Localizer() {
  output_spinner_->stop();  // before the members its callbacks use
  output_clock_sub_.shutdown();
  output_timer_.stop();
  tf_listener_.reset();
  if (map_spinner_) map_spinner_->stop();
  region_timer_.stop();
  timer_.stop();
  // Seed the next run (issue 8): the offsets as they are at shutdown.
  const std::string& path = core_->params().time_offsets_file;
  if (path.empty()) return;
  std::string error;
  std::lock_guard<FairMutex> lock(mutex_);
  try {
    if (!writeTimeOffsetSeeds(*core_, path, ros::Time::now().toSec(), &error)) {
      std::cerr << "[ERROR] dkff_localization: time offsets not saved: " << error << std::endl;
    }
  } catch (const std::exception& e) {  // a destructor must not throw (e.g. the clock after shutdown)
    std::cerr << "[ERROR] dkff_localization: time offsets not saved: " << e.what() << std::endl;
  }
}

void Localizer::subscribeInputs() {
  const auto& inputs = core_->params().inputs;
  sequence_gaps_.assign(inputs.size(), SequenceGaps());
  const MessageGate gate = [this](std::size_t input, std::uint32_t seq, double stamp_s,
                                  const std::function<void(LocalizerCore&, double)>& deliver) {
    std::lock_guard<FairMutex> lock(mutex_);
    countSequence(input, seq);
    deliver(*core_, receiveTime(stamp_s));
  };
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    subscribers_.push_back(inputType(inputs[i].type).channel->subscribe(nh_, i, inputs[i], gate));
    if (!inputs[i].camera_info_topic.empty()) {
      using InfoPtr = sensor_msgs::CameraInfoConstPtr;
      boost::function<void(const InfoPtr&)> cb = [this, i](const InfoPtr& m) {
        std::lock_guard<FairMutex> lock(mutex_);
        core_->addCameraInfo(i, *m);
      };
      subscribers_.push_back(nh_.subscribe<sensor_msgs::CameraInfo>(inputs[i].camera_info_topic, 1, cb));
    }
  }
}

double Localizer::receiveTime(double stamp_s) {
  const double clock_s = ros::Time::now().toSec();
  if (!ros::Time::isSimTime()) return clock_s;
  // A fast or loaded `rosbag play` publishes /clock behind its messages (by seconds at -r 100). A message close
  // to the newest plausible stamp of any input is bag time, not a sensor clock running ahead: its receive time
  // is at least that stamp. One far ahead of the clock and of every other message still counts as ahead.
  const double reference_s = std::max(clock_s, newest_stamp_s_);
  // Before the first /clock (0) every stamp is plausible: the data starts the reference.
  if (clock_s <= 0.0 || stamp_s <= reference_s + core_->params().time_jump_threshold_s) {
    newest_stamp_s_ = std::max(newest_stamp_s_, stamp_s);
  }
  return std::max(clock_s, std::min(stamp_s, reference_s));
}

void Localizer::countSequence(std::size_t input, std::uint32_t seq) {
  SequenceGaps& g = sequence_gaps_[input];
  // header.seq counts up per publisher: a step of more than one is messages lost on the way. A restart (seq
  // going back), a bag loop, or a publisher that leaves seq at 0 count nothing.
  if (g.seen && seq > g.last && seq - g.last > 1) g.missed += seq - g.last - 1;
  g.seen = true;
  g.last = seq;
}

bool Localizer::dueTick(double t_s, double& next_s) {
  // On the grid of output periods, as dkff_replay ticks; a clock that went back (a bag loop) starts again.
  const double period_s = 1.0 / core_->params().frequency_hz;
  std::lock_guard<FairMutex> lock(mutex_);  // a nodelet manager may run two clock callbacks at once
  if (t_s < next_s && next_s - t_s <= period_s) return false;
  next_s = (std::floor(t_s / period_s) + 1.0) * period_s;
  return true;
}

void Localizer::onClock(const rosgraph_msgs::ClockConstPtr& msg) {
  if (dueTick(msg->clock.toSec(), next_tick_s_)) fuse(msg->clock);
}

void Localizer::onOutputClock(const rosgraph_msgs::ClockConstPtr& msg) {
  if (dueTick(msg->clock.toSec(), next_output_tick_s_)) output(msg->clock);
}

void Localizer::onTimer(const ros::TimerEvent&) { fuse(ros::Time::now()); }

void Localizer::onOutputTimer(const ros::TimerEvent&) { output(ros::Time::now()); }

void Localizer::fuse(const ros::Time& now) {
  if (now.isZero()) return;  // use_sim_time without /clock yet
  std::lock_guard<FairMutex> lock(mutex_);
  core_->update(now.toSec());
}

void Localizer::output(const ros::Time& now) {
  if (now.isZero()) return;
  {
    std::lock_guard<FairMutex> lock(mutex_);
    publishStatus(now);
    publish(now);
  }
  diagnostics_->update();
}

void Localizer::publishStatus(const ros::Time& now) {
  // Its readers are monitors: a few times a second, on the output tick at or after the due time. A clock that
  // went back (a bag loop) starts the schedule again.
  const ros::Duration period(1.0 / core_->params().local_filters_frequency_hz);
  if (now < next_status_time_ && next_status_time_ - now <= period) return;
  next_status_time_ = now + period;
  if (status_pub_.getNumSubscribers() == 0) return;
  auto status = boost::make_shared<LocalFilterStatusArray>(core_->filterStatus(now));
  for (std::size_t i = 0; i < status->filters.size() && i < sequence_gaps_.size(); ++i) {
    status->filters[i].dropped_queue = sequence_gaps_[i].missed;
  }
  status_pub_.publish(status);
}

void Localizer::publish(const ros::Time& now) {
  const LocalizerParams& p = core_->params();
  // Published by shared pointer and not changed after: a subscriber in the same nodelet manager shares it.
  const auto out = boost::make_shared<nav_msgs::Odometry>();
  if (!core_->odometry(now.toSec(), *out)) return;
  const nav_msgs::Odometry& odom = *out;
  // The sim clock may not have advanced since the last tick: publish each stamp once (a clock jump back
  // resets the filter and is let through).
  if (odom.header.stamp == last_output_stamp_) return;
  last_output_stamp_ = odom.header.stamp;
  odom_pub_.publish(out);
  if (pose_pub_.getNumSubscribers() > 0) {
    const auto pose = boost::make_shared<geometry_msgs::PoseWithCovarianceStamped>();
    pose->header = odom.header;
    pose->pose = odom.pose;
    pose_pub_.publish(pose);
  }
  if (!p.publish_tf) return;

  const core::Isometry3 map_T_base = poseToIsometry(odom.pose.pose);
  if (first_output_stamp_.isZero() || odom.header.stamp < first_output_stamp_) first_output_stamp_ = odom.header.stamp;
  // REP-105: when base_link's parent is odom, publish map -> odom so that map -> odom -> base_link = estimate.
  std::string parent;
  const bool odom_parent = !p.odom_frame.empty() && tf_buffer_->_getParent(p.base_frame, ros::Time(0), parent) &&
                           parent == p.odom_frame;
  if (!odom_parent && !p.odom_frame.empty()) {
    // Never give base_link a second parent: after map -> odom, or while odom -> base_link may still come
    // (the first kOdomGraceS of output), publish nothing rather than map -> base_link.
    if (odom_mode_) {
      ROS_WARN_THROTTLE(5.0, "dkff_localization: %s -> %s disappeared; not publishing TF", p.odom_frame.c_str(),
                        p.base_frame.c_str());
      return;
    }
    if ((odom.header.stamp - first_output_stamp_).toSec() < kOdomGraceS) return;
  }
  if (odom_parent) {
    odom_mode_ = true;
    core::Isometry3 odom_T_base;
    std::string error;
    if (!lookupTransform(*tf_buffer_, p.odom_frame, p.base_frame, odom.header.stamp, odom_T_base, &error) &&
        !lookupTransform(*tf_buffer_, p.odom_frame, p.base_frame, ros::Time(0), odom_T_base, &error)) {
      ROS_WARN_THROTTLE(5.0, "dkff_localization: no %s -> %s transform: %s", p.odom_frame.c_str(),
                        p.base_frame.c_str(), error.c_str());
      return;
    }
    sendTransform(
        toTransformMsg(map_T_base * odom_T_base.inverse(), odom.header.stamp, p.map_frame, p.odom_frame));
  } else {
    sendTransform(toTransformMsg(map_T_base, odom.header.stamp, p.map_frame, p.base_frame));
  }
}

void Localizer::sendTransform(const geometry_msgs::TransformStamped& t) {
  // By shared pointer, as odometry: the node's own TF listener (and one in the same nodelet manager) takes it
  // without serializing it (tf2_ros::TransformBroadcaster publishes by value).
  auto msg = boost::make_shared<tf2_msgs::TFMessage>();
  msg->transforms.push_back(t);
  tf_pub_.publish(msg);
}

void Localizer::onMap(const HdMapConstPtr& msg) {
  std::lock_guard<FairMutex> lock(mutex_);
  core_->setMap(*msg);
  ROS_INFO("dkff_localization: map with %zu polylines and %zu landmarks", msg->polylines.size(),
           msg->landmarks.size());
}

void Localizer::onMapRegionTimer(const ros::SteadyTimerEvent&) {
  const MapParams& mp = core_->params().map;
  core::Vector3 center;
  {
    std::lock_guard<FairMutex> lock(mutex_);
    core::Vector x;
    core::Matrix P;
    if (!core_->estimate(ros::Time::now().toSec(), x, P)) return;  // no estimate: nowhere to ask for
    const auto& idx = core_->stateIndex();
    center = core::Vector3(x(idx.x), x(idx.y), idx.z >= 0 ? x(idx.z) : 0.0);
    if (!core_->mapCache().needsRegion(center, mp.refresh_distance_m)) return;
  }
  if (!region_client_.exists()) {
    ROS_WARN_THROTTLE(10.0, "dkff_localization: map service %s not available; running without map",
                      region_client_.getService().c_str());
    return;
  }
  GetMapRegion srv;
  srv.request.center.x = center.x();
  srv.request.center.y = center.y();
  srv.request.center.z = center.z();
  srv.request.radius = mp.region_radius_m;
  if (!region_client_.call(srv)) {
    ROS_WARN_THROTTLE(10.0, "dkff_localization: call to %s failed", region_client_.getService().c_str());
    return;
  }
  std::lock_guard<FairMutex> lock(mutex_);
  core_->setMap(srv.response.map, center);
}

void Localizer::onPoseTopic(const geometry_msgs::PoseWithCovarianceStampedConstPtr& msg, const char* source) {
  std::lock_guard<FairMutex> lock(mutex_);
  std::string problem;
  if (!core_->setPose(*msg, &problem)) ROS_WARN("dkff_localization: %s ignored: %s", source, problem.c_str());
}

bool Localizer::onSetPose(SetPose::Request& req, SetPose::Response& res) {
  std::lock_guard<FairMutex> lock(mutex_);
  std::string problem;
  res.success = core_->setPose(req.pose, &problem);
  res.message = res.success ? "pose set" : problem;
  return true;
}

bool Localizer::onReset(std_srvs::Empty::Request&, std_srvs::Empty::Response&) {
  std::lock_guard<FairMutex> lock(mutex_);
  core_->reset("~reset service called");
  return true;
}

bool Localizer::onSaveTimeOffsets(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  std::lock_guard<FairMutex> lock(mutex_);
  const double now_s = ros::Time::now().toSec();
  res.message = timeOffsetSeedsYaml(*core_, now_s);
  const std::string& path = core_->params().time_offsets_file;
  if (path.empty()) {
    res.success = false;
    res.message = "time_offsets_file is not set; the offsets:\n" + res.message;
    return true;
  }
  std::string error;
  res.success = writeTimeOffsetSeeds(*core_, path, now_s, &error);
  res.message = res.success ? "saved to " + path + "\n" + res.message : error;
  return true;
}

void Localizer::logFromCore(LocalizerCore::LogLevel level, const std::string& text) {
  switch (level) {
    case LocalizerCore::LogLevel::kInfo:
      ROS_INFO("dkff_localization: %s", text.c_str());
      break;
    case LocalizerCore::LogLevel::kWarn:
      ROS_WARN("dkff_localization: %s", text.c_str());
      break;
    case LocalizerCore::LogLevel::kError:
      ROS_ERROR("dkff_localization: %s", text.c_str());
      break;
  }
}

}  // namespace dkff_localization
