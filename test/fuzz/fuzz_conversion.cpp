// The ROS layer's half of the fuzz target: parameter trees with wrong-typed values through
// loadLocalizerParams, then LocalizerCore (the localizer without ROS I/O) fed random messages of every input
// type of the registry (input_registry.h), CameraInfo, maps, poses, resets and clock jumps. Properties:
// parameter errors are ParameterError naming a key; nothing else throws; once initialized the estimate is
// finite (the node never publishes NaN).
#include <tf2/exceptions.h>

#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "dkff_localization/ros/input_channel.h"
#include "dkff_localization/ros/input_registry.h"
#include "dkff_localization/ros/localizer_core.h"
#include "dkff_localization/ros/param_reader.h"
#include "fuzz_input.h"

namespace dkff_fuzz {

namespace dl = dkff_localization;

namespace {

const char* const kFrames[] = {"gps", "imu",  "lidar",   "camera_optical", "base_link",
                               "",    "/gps", "unknown", "broken",         "odom"};

std::string randomFrame(FuzzInput& in) { return kFrames[in.byte() % (sizeof(kFrames) / sizeof(kFrames[0]))]; }

/// A wrong-typed (or out-of-range) parameter value.
XmlRpc::XmlRpcValue wrongValue(FuzzInput& in) {
  switch (in.byte() % 7) {
    case 0:
      return XmlRpc::XmlRpcValue("not a number");
    case 1:
      return XmlRpc::XmlRpcValue(in.range(-5, 5));
    case 2:
      return XmlRpc::XmlRpcValue(in.special());
    case 3:
      return XmlRpc::XmlRpcValue(in.flag());
    case 4: {
      XmlRpc::XmlRpcValue a;
      a.setSize(in.range(0, 3));
      for (int i = 0; i < a.size(); ++i) a[i] = in.real(-1, 1);
      return a;
    }
    case 5: {
      XmlRpc::XmlRpcValue s;
      s["x"] = 1.0;
      return s;
    }
    default:
      return XmlRpc::XmlRpcValue("");
  }
}

/// Replaces the value of a random key somewhere in the tree (structs and arrays of structs).
void mutate(FuzzInput& in, XmlRpc::XmlRpcValue& v, int depth) {
  if (v.getType() == XmlRpc::XmlRpcValue::TypeArray && v.size() > 0) {
    mutate(in, v[in.range(0, v.size() - 1)], depth + 1);
    return;
  }
  if (v.getType() != XmlRpc::XmlRpcValue::TypeStruct || v.size() == 0) return;
  int k = in.range(0, v.size() - 1);
  auto it = v.begin();
  while (k-- > 0) ++it;
  const bool descend = depth < 3 && (it->second.getType() == XmlRpc::XmlRpcValue::TypeStruct ||
                                     it->second.getType() == XmlRpc::XmlRpcValue::TypeArray);
  if (descend && in.flag()) {
    mutate(in, it->second, depth + 1);
  } else {
    it->second = wrongValue(in);
  }
}

/// An input of every configurable type of the registry that the model takes (road_height: 3d only), its
/// required keys given (string keys: camera_info_topic), the rest at the defaults.
XmlRpc::XmlRpcValue validInputs(bool is3d) {
  XmlRpc::XmlRpcValue inputs;
  inputs.setSize(0);
  for (const auto& info : dl::inputTypes()) {
    if (!info.configurable) continue;
    XmlRpc::XmlRpcValue v;
    v["name"] = info.name;
    v["type"] = info.name;
    v["topic"] = info.name;
    for (const auto& key : info.keys) {
      const dl::ParamSpec& spec = key.spec;
      if (spec.required && spec.type == dl::ParamType::kString) v[spec.key] = info.name + "/" + spec.key;
    }
    if (info.name == "gps") v["velocity_topic"] = "gps/velocity";  // adds the gps_velocity input
    try {
      dl::loadInputParams(dl::ParamReader(v, "~inputs"), is3d);
    } catch (const dl::ParameterError&) {
      continue;  // a type this model cannot take
    }
    inputs[inputs.size()] = v;
  }
  return inputs;
}

/// The entry of input `name` in the tree's inputs.
XmlRpc::XmlRpcValue& entry(XmlRpc::XmlRpcValue& t, const std::string& name) {
  for (int i = 0; i < t["inputs"].size(); ++i) {
    if (static_cast<std::string>(t["inputs"][i]["name"]) == name) return t["inputs"][i];
  }
  throw std::logic_error("the fuzzer's tree has no input " + name);
}

XmlRpc::XmlRpcValue validTree(FuzzInput& in, bool is3d) {
  XmlRpc::XmlRpcValue t;
  t["model"] = is3d ? "3d" : "2d";
  t["initialization"]["mode"] = in.flag() ? "pose" : "gps";
  t["initialization"]["pose"].setSize(4);
  for (int i = 0; i < 4; ++i) t["initialization"]["pose"][i] = in.real(-20, 20);
  t["map"]["source"] = "topic";
  if (in.flag()) {
    t["gps_origin"]["projection"] = in.flag() ? "utm" : "local_cartesian";
    t["gps_origin"]["latitude"] = 49.0;
    t["gps_origin"]["longitude"] = 8.4;
  }
  t["out_of_order_window"] = in.real(0.2, 1.0);
  t["transform_timeout"] = 0.1;
  t["inputs"] = validInputs(is3d);
  entry(t, "imu")["use_orientation_yaw"] = in.flag();
  entry(t, "imu")["use_orientation_pitch"] = is3d && in.flag();
  entry(t, "pose")["differential"] = in.flag();
  return t;
}

/// base_link -> every sensor frame ("unknown" and "broken" stay unknown to TF; "odom" is a frame with no
/// transform to base_link in this buffer).
void fillTransforms(tf2::BufferCore& tf) {
  auto add = [&tf](const std::string& parent, const std::string& child, double x, double qw, double qx,
                   double qy, double qz) {
    geometry_msgs::TransformStamped t;
    t.header.frame_id = parent;
    t.child_frame_id = child;
    t.transform.translation.x = x;
    t.transform.rotation.w = qw, t.transform.rotation.x = qx, t.transform.rotation.y = qy,
    t.transform.rotation.z = qz;
    tf.setTransform(t, "fuzz", true);
  };
  add("base_link", "gps", 0.5, 1, 0, 0, 0);
  add("base_link", "imu", 0.0, 1, 0, 0, 0);
  add("base_link", "lidar", 1.0, 1, 0, 0, 0);
  add("base_link", "camera_optical", 1.5, 0.5, -0.5, 0.5, -0.5);  // optical z = base x
}

double stampNear(FuzzInput& in, double now_s) {
  switch (in.byte() % 10) {
    case 0:
      return 0.0;
    case 1:
      return now_s + in.real(1.0, 1e6);  // far future
    case 2:
      return std::max(0.0, now_s - in.real(1.0, 1e6));  // far past
    default:
      return std::max(0.0, now_s - in.real(0.0, 0.3));
  }
}

void setHeader(FuzzInput& in, std_msgs::Header& h, double now_s, const std::string& frame) {
  const double t = stampNear(in, now_s);
  h.stamp.sec = static_cast<std::uint32_t>(t);
  h.stamp.nsec = in.byte() % 64 == 0 ? 2000000000u : static_cast<std::uint32_t>((t - std::floor(t)) * 1e9);
  h.frame_id = in.flag() ? frame : randomFrame(in);
}

template <std::size_t N>
void fillCovariance(FuzzInput& in, boost::array<double, N>& c, int n, double variance) {
  for (auto& v : c) v = 0.0;
  switch (in.byte() % 6) {
    case 0:
      c[0] = -1.0;  // ROS: not provided
      break;
    case 1:
      break;  // all zero: unknown
    case 2:
      for (auto& v : c) v = in.value(-1, 1);
      break;
    default:
      for (int i = 0; i < n; ++i) c[i * n + i] = in.value(0.0, variance);
  }
}

double coord(FuzzInput& in, double lo, double hi) { return in.value(lo, hi); }

// Random messages per message class (not per input type: a type on a class below needs nothing here), handed
// to the input through its registry channel (deliverMessage). `frame`: a frame TF knows for that class.
template <class M>
void deliver(dl::LocalizerCore& lc, std::size_t i, const M& m, double now_s) {
  FUZZ_CHECK(dl::deliverMessage(lc, i, m, now_s), "the generator's message class is the input type's");
}

void navSatFix(FuzzInput& in, dl::LocalizerCore& lc, std::size_t i, double now_s) {
  sensor_msgs::NavSatFix m;
  setHeader(in, m.header, now_s, "gps");
  m.status.status = static_cast<std::int8_t>(in.range(-2, 2));
  m.latitude = 49.0 + coord(in, -1e-3, 1e-3);
  m.longitude = 8.4 + coord(in, -1e-3, 1e-3);
  m.altitude = coord(in, -10, 100);
  m.position_covariance_type = static_cast<std::uint8_t>(in.range(0, 4));
  fillCovariance(in, m.position_covariance, 3, 10.0);
  deliver(lc, i, m, now_s);
}

void odometry(FuzzInput& in, dl::LocalizerCore& lc, std::size_t i, double now_s) {
  nav_msgs::Odometry m;
  setHeader(in, m.header, now_s, "odom");
  m.child_frame_id = in.flag() ? "base_link" : randomFrame(in);
  m.twist.twist.linear.x = coord(in, -30, 30);
  m.twist.twist.linear.y = coord(in, -1, 1);
  m.twist.twist.angular.z = coord(in, -1, 1);
  fillCovariance(in, m.twist.covariance, 6, 0.1);
  deliver(lc, i, m, now_s);
}

void imu(FuzzInput& in, dl::LocalizerCore& lc, std::size_t i, double now_s) {
  sensor_msgs::Imu m;
  setHeader(in, m.header, now_s, in.flag() ? "imu" : "gps");
  m.orientation.w = coord(in, -1, 1), m.orientation.z = coord(in, -1, 1);
  m.angular_velocity.y = coord(in, -0.2, 0.2), m.angular_velocity.z = coord(in, -1, 1);
  m.linear_acceleration.x = coord(in, -3, 3), m.linear_acceleration.z = coord(in, 9, 10.5);
  fillCovariance(in, m.orientation_covariance, 3, 0.01);
  fillCovariance(in, m.angular_velocity_covariance, 3, 0.01);
  fillCovariance(in, m.linear_acceleration_covariance, 3, 0.1);
  deliver(lc, i, m, now_s);
}

void steering(FuzzInput& in, dl::LocalizerCore& lc, std::size_t i, double now_s) {
  dl::SteeringAngle m;
  setHeader(in, m.header, now_s, "base_link");
  m.angle = coord(in, -0.6, 0.6);
  m.variance = coord(in, -1e-3, 1e-2);
  deliver(lc, i, m, now_s);
}

void roadHeight(FuzzInput& in, dl::LocalizerCore& lc, std::size_t i, double now_s) {
  dl::RoadHeight m;
  setHeader(in, m.header, now_s, "base_link");
  m.distance = coord(in, -10, 100);
  m.height = coord(in, -5, 5);
  m.variance = coord(in, -1e-2, 1.0);
  deliver(lc, i, m, now_s);
}

void pointDetections(FuzzInput& in, dl::LocalizerCore& lc, std::size_t i, double now_s) {
  dl::PointDetectionArray m;
  setHeader(in, m.header, now_s, "lidar");
  m.detections.resize(in.range(0, 6));
  for (auto& d : m.detections) {
    d.map_id = in.flag() ? 0 : in.range(0, 12);
    d.position.x = coord(in, -60, 60), d.position.y = coord(in, -30, 30), d.position.z = coord(in, -2, 5);
    fillCovariance(in, d.covariance, 3, 1.0);
  }
  deliver(lc, i, m, now_s);
}

void imagePoints(FuzzInput& in, dl::LocalizerCore& lc, std::size_t i, double now_s) {
  dl::ImagePointArray m;
  setHeader(in, m.header, now_s, "camera_optical");
  m.points.resize(in.range(0, 6));
  for (auto& p : m.points) {
    p.map_id = in.flag() ? 0 : in.range(0, 12);
    p.u = coord(in, -100, 1400), p.v = coord(in, -100, 800);
    fillCovariance(in, p.covariance, 2, 25.0);
  }
  deliver(lc, i, m, now_s);
}

void imageLines(FuzzInput& in, dl::LocalizerCore& lc, std::size_t i, double now_s) {
  dl::ImageLineArray m;
  setHeader(in, m.header, now_s, "camera_optical");
  m.lines.resize(in.range(0, 6));
  for (auto& l : m.lines) {
    l.map_id = in.flag() ? 0 : in.range(0, 12);
    l.rho = coord(in, -50, 800), l.gamma = coord(in, -4, 4);
    fillCovariance(in, l.covariance, 2, 4.0);
    if (in.flag()) {
      for (auto& e : l.endpoints) e = coord(in, -100, 1400);
    }
  }
  deliver(lc, i, m, now_s);
}

void pose(FuzzInput& in, dl::LocalizerCore& lc, std::size_t i, double now_s) {
  geometry_msgs::PoseWithCovarianceStamped m;
  setHeader(in, m.header, now_s, "map");
  m.pose.pose.position.x = coord(in, -50, 50), m.pose.pose.position.y = coord(in, -50, 50);
  m.pose.pose.orientation.w = coord(in, -1, 1), m.pose.pose.orientation.z = coord(in, -1, 1);
  fillCovariance(in, m.pose.covariance, 6, 1.0);
  deliver(lc, i, m, now_s);
}

void twist(FuzzInput& in, dl::LocalizerCore& lc, std::size_t i, double now_s) {
  geometry_msgs::TwistWithCovarianceStamped m;
  setHeader(in, m.header, now_s, in.flag() ? "base_link" : "gps");
  m.twist.twist.linear.x = coord(in, -30, 30), m.twist.twist.linear.y = coord(in, -30, 30);
  m.twist.twist.linear.z = coord(in, -1, 1), m.twist.twist.angular.z = coord(in, -1, 1);
  fillCovariance(in, m.twist.covariance, 6, 0.1);
  deliver(lc, i, m, now_s);
}

using Generator = void (*)(FuzzInput&, dl::LocalizerCore&, std::size_t, double);

/// The generator of a ROS data type; a type on a class without one fails the fuzzer at its first run.
Generator generatorOf(const std::string& data_type) {
  static const std::map<std::string, Generator> generators = {
      {ros::message_traits::datatype<sensor_msgs::NavSatFix>(), &navSatFix},
      {ros::message_traits::datatype<nav_msgs::Odometry>(), &odometry},
      {ros::message_traits::datatype<sensor_msgs::Imu>(), &imu},
      {ros::message_traits::datatype<dl::SteeringAngle>(), &steering},
      {ros::message_traits::datatype<dl::RoadHeight>(), &roadHeight},
      {ros::message_traits::datatype<dl::PointDetectionArray>(), &pointDetections},
      {ros::message_traits::datatype<dl::ImagePointArray>(), &imagePoints},
      {ros::message_traits::datatype<dl::ImageLineArray>(), &imageLines},
      {ros::message_traits::datatype<geometry_msgs::PoseWithCovarianceStamped>(), &pose},
      {ros::message_traits::datatype<geometry_msgs::TwistWithCovarianceStamped>(), &twist},
  };
  const auto it = generators.find(data_type);
  FUZZ_CHECK(it != generators.end(), "every input type's message class has a generator here");
  return it->second;
}

void addMessage(FuzzInput& in, dl::LocalizerCore& lc, double now_s) {
  const std::size_t i = in.byte() % lc.numInputs();
  generatorOf(dl::inputType(lc.params().inputs[i].type).channel->dataType())(in, lc, i, now_s);
}

dl::HdMap randomMap(FuzzInput& in) {
  dl::HdMap m;
  m.header.frame_id = in.byte() % 8 == 0 ? randomFrame(in) : "map";
  m.projection = in.byte() % 4 == 0 ? std::string(in.flag() ? "" : "mercator") : "utm";
  m.origin_latitude = in.value(48.9, 49.1), m.origin_longitude = in.value(8.3, 8.5);
  m.polylines.resize(in.range(0, 6));
  for (auto& p : m.polylines) {
    p.id = in.range(0, 12);
    p.type = in.flag() ? "line_thin" : "road_border";
    p.points.resize(in.range(0, 5));
    for (auto& q : p.points) q.x = coord(in, -100, 100), q.y = coord(in, -100, 100), q.z = coord(in, -1, 3);
  }
  m.landmarks.resize(in.range(0, 8));
  for (auto& l : m.landmarks) {
    l.id = in.range(0, 12);
    l.position.x = coord(in, -100, 100), l.position.y = coord(in, -100, 100), l.position.z = coord(in, 0, 6);
  }
  return m;
}

sensor_msgs::CameraInfo randomCameraInfo(FuzzInput& in) {
  sensor_msgs::CameraInfo c;
  c.header.frame_id = "camera_optical";
  c.width = in.range(0, 2000), c.height = in.range(0, 1500);
  const double f = in.byte() % 8 == 0 ? 0.0 : in.value(100, 2000);
  c.K = {f, 0, in.value(0, 1280), 0, f, in.value(0, 720), 0, 0, 1};
  c.P = {f, 0, c.K[2], 0, 0, f, c.K[5], 0, 0, 0, 1, 0};
  c.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  c.distortion_model = in.flag() ? "plumb_bob" : "";
  if (!c.distortion_model.empty()) c.D = {in.value(-0.1, 0.1), 0, 0, 0, 0};
  return c;
}

void checkEstimate(const dl::LocalizerCore& lc, double now_s) {
  if (!lc.initialized()) return;
  dl::core::Vector x;
  dl::core::Matrix P;
  FUZZ_CHECK(lc.estimate(now_s, x, P), "an initialized localizer has a finite estimate");
  nav_msgs::Odometry odom;
  FUZZ_CHECK(lc.odometry(now_s, odom), "odometry available when initialized");
  const auto& p = odom.pose.pose;
  const double values[] = {p.position.x,
                           p.position.y,
                           p.position.z,
                           p.orientation.w,
                           p.orientation.x,
                           p.orientation.y,
                           p.orientation.z,
                           odom.twist.twist.linear.x,
                           odom.twist.twist.angular.z};
  for (double v : values) FUZZ_CHECK(std::isfinite(v), "odometry/filtered finite");
  for (double v : odom.pose.covariance) FUZZ_CHECK(std::isfinite(v), "pose covariance finite");
  for (double v : odom.twist.covariance) FUZZ_CHECK(std::isfinite(v), "twist covariance finite");
}

}  // namespace

void fuzzConversion(FuzzInput& in) {
  const bool is3d = in.flag();
  XmlRpc::XmlRpcValue tree = validTree(in, is3d);
  const int mutations = in.byte() % 4 == 0 ? in.range(1, 2) : 0;
  for (int k = 0; k < mutations; ++k) mutate(in, tree, 0);
  dl::LocalizerParams params;
  try {
    params = dl::loadLocalizerParams(tree, nullptr);
  } catch (const dl::ParameterError& e) {
    FUZZ_CHECK(mutations > 0, e.what());  // the unmutated tree is valid
    FUZZ_CHECK(!e.key().empty() && e.key()[0] == '~', "a parameter error names the key");
    return;
  }
  auto tf = std::make_shared<tf2::BufferCore>();
  fillTransforms(*tf);
  dl::LocalizerCore lc(params, tf);
  double now_s = 1000.0 + in.real(0, 100);
  for (int op = 0; op < 300 && !in.exhausted(); ++op) {
    switch (in.byte() % 12) {
      case 0:
        lc.setMap(randomMap(in));
        break;
      case 1:
        for (std::size_t i = 0; i < lc.numInputs(); ++i) {
          if (!lc.params().inputs[i].camera_info_topic.empty()) lc.addCameraInfo(i, randomCameraInfo(in));
        }
        break;
      case 2: {
        geometry_msgs::PoseWithCovarianceStamped p;
        setHeader(in, p.header, now_s, "map");
        p.pose.pose.position.x = coord(in, -50, 50), p.pose.pose.position.y = coord(in, -50, 50);
        p.pose.pose.orientation.w = coord(in, -1, 1), p.pose.pose.orientation.z = coord(in, -1, 1);
        fillCovariance(in, p.pose.covariance, 6, 1.0);
        std::string problem;
        lc.setPose(p, &problem);
        break;
      }
      case 3:
        if (in.byte() % 8 == 0) lc.reset("fuzz");
        now_s = in.byte() % 8 == 0 ? std::max(1.0, now_s - in.real(0, 50)) : now_s + in.real(0, 1.0);
        lc.update(now_s);
        checkEstimate(lc, now_s);
        break;
      default:
        addMessage(in, lc, now_s);
        break;
    }
  }
  lc.update(now_s + 0.1);
  checkEstimate(lc, now_s + 0.1);
  (void)lc.filterStatus(ros::Time(now_s));
}

}  // namespace dkff_fuzz
