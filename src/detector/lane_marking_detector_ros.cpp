#include "dkff_localization/detector/lane_marking_detector_ros.h"

#include <cv_bridge/cv_bridge.h>
#include <dkff_localization/ImageLineArray.h>
#include <image_geometry/pinhole_camera_model.h>
#include <sensor_msgs/image_encodings.h>
#include <tf2/LinearMath/Matrix3x3.h>

#include <ctime>
#include <exception>

#include "dkff_localization/detector/paint_width.h"
#include "dkff_localization/ros/param_reader.h"

namespace dkff_localization {
namespace detector {

namespace {

double threadCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

}  // namespace

DetectorNodeParams loadDetectorParams(const XmlRpc::XmlRpcValue& tree, std::vector<std::string>* unused_keys) {
  ParamReader r(tree, "~");
  DetectorNodeParams p;
  DetectorParams& d = p.detector;
  p.rectified = r.getBool("rectified", p.rectified);
  p.publish_debug_image = r.getBool("publish_debug_image", p.publish_debug_image);
  p.queue_size = r.getInt("queue_size", p.queue_size);
  if (p.queue_size < 1) r.fail("queue_size", "must be >= 1");
  p.mount_from_tf = r.getBool("mount_from_tf", p.mount_from_tf);
  p.base_frame = r.getString("base_frame", p.base_frame);
  if (p.mount_from_tf && p.base_frame.empty()) r.fail("base_frame", "must not be empty with mount_from_tf");
  d.roi_top_fraction = r.getInRange("roi_top_fraction", d.roi_top_fraction, 0.0, 0.99);
  d.roi_bottom_fraction = r.getInRange("roi_bottom_fraction", d.roi_bottom_fraction, 0.01, 1.0);
  if (d.roi_bottom_fraction <= d.roi_top_fraction) r.fail("roi_bottom_fraction", "must be > roi_top_fraction");
  d.max_marking_width_px = r.getInt("max_marking_width", d.max_marking_width_px);
  if (d.max_marking_width_px < 3 || d.max_marking_width_px > 1001) r.fail("max_marking_width", "must be in [3, 1001] px");
  d.max_marking_height_px = r.getInt("max_marking_height", d.max_marking_height_px);
  if (d.max_marking_height_px < 3 || d.max_marking_height_px > 1001) r.fail("max_marking_height", "must be in [3, 1001] px");
  d.min_contrast = r.getInRange("min_contrast", d.min_contrast, 0.0, 254.0);
  d.min_relative_contrast = r.getNonNegative("min_relative_contrast", d.min_relative_contrast);
  d.min_run_px = r.getInt("min_run", d.min_run_px);
  if (d.min_run_px < 1 || d.min_run_px > std::min(d.max_marking_width_px, d.max_marking_height_px)) {
    r.fail("min_run", "must be in [1, min(max_marking_width, max_marking_height)] px");
  }
  d.max_gap_rows = r.getInt("max_gap_rows", d.max_gap_rows);
  if (d.max_gap_rows < 0) r.fail("max_gap_rows", "must be >= 0");
  d.split_tolerance_px = r.getPositive("split_tolerance", d.split_tolerance_px);
  d.min_length_px = r.getPositive("min_length", d.min_length_px);
  d.min_points = r.getInt("min_points", d.min_points);
  if (d.min_points < 3) r.fail("min_points", "must be >= 3");
  d.merge_angle_rad = r.getInRange("merge_angle", d.merge_angle_rad, 0.0, 1.5);
  d.merge_distance_px = r.getNonNegative("merge_distance", d.merge_distance_px);
  d.merge_gap_px = r.getNonNegative("merge_gap", d.merge_gap_px);
  d.min_pixel_stddev_px = r.getPositive("min_pixel_stddev", d.min_pixel_stddev_px);
  d.residual_scale = r.getPositive("residual_scale", d.residual_scale);
  d.min_endpoint_stddev_px = r.getNonNegative("min_endpoint_stddev", d.min_endpoint_stddev_px);
  d.max_lines = r.getInt("max_lines", d.max_lines);
  if (d.max_lines < 1) r.fail("max_lines", "must be >= 1");
  d.camera_height_m = r.getNonNegative("camera_height", d.camera_height_m);
  d.camera_pitch_rad = r.getInRange("camera_pitch", d.camera_pitch_rad, -1.5, 1.5);
  d.min_paint_width_m = r.getPositive("min_paint_width", d.min_paint_width_m);
  d.max_paint_width_m = r.getPositive("max_paint_width", d.max_paint_width_m);
  if (d.max_paint_width_m < d.min_paint_width_m) r.fail("max_paint_width", "must be >= min_paint_width [m]");
  d.paint_width_factor = r.getInRange("paint_width_factor", d.paint_width_factor, 1.0, 100.0);
  d.paint_width_blur_px = r.getNonNegative("paint_width_blur", d.paint_width_blur_px);
  d.max_width_change = r.getNonNegative("max_width_change", d.max_width_change);
  try {
    d.validate();
  } catch (const std::invalid_argument& e) {
    throw ParameterError("~", e.what());
  }
  if (unused_keys) *unused_keys = r.unusedKeys();
  return p;
}

std::optional<CameraGeometry> cameraGeometry(const sensor_msgs::CameraInfo& msg, bool rectified,
                                             std::string* problem) {
  image_geometry::PinholeCameraModel model;
  try {
    if (!model.fromCameraInfo(msg)) {
      if (problem) *problem = "image_geometry rejected the CameraInfo";
      return std::nullopt;
    }
  } catch (const std::exception& e) {
    if (problem) *problem = std::string("image_geometry rejected the CameraInfo: ") + e.what();
    return std::nullopt;
  }
  CameraGeometry g;
  g.P = model.projectionMatrix();
  if (!(g.P(0, 0) > 0.0) || !(g.P(1, 1) > 0.0) || !std::isfinite(g.P(0, 2)) || !std::isfinite(g.P(1, 2))) {
    if (problem) *problem = "projection matrix P unusable (P[0], P[5] must be > 0)";
    return std::nullopt;
  }
  if (!rectified) {
    if (msg.distortion_model != "plumb_bob" && msg.distortion_model != "rational_polynomial" && !msg.D.empty()) {
      if (problem) *problem = "distortion_model '" + msg.distortion_model + "' unsupported (plumb_bob, rational_polynomial)";
      return std::nullopt;
    }
    g.rectify = true;
    g.K = model.fullIntrinsicMatrix();
    g.R = model.rotationMatrix();
    g.D = model.distortionCoeffs().clone();
    if (!(g.K(0, 0) > 0.0) || !(g.K(1, 1) > 0.0) || !cv::checkRange(g.D)) {
      if (problem) *problem = "rectified: false needs K (K[0], K[4] > 0) and finite D";
      return std::nullopt;
    }
  }
  return g;
}

LaneMarkingDetectorRos::LaneMarkingDetectorRos(ros::NodeHandle nh, ros::NodeHandle pnh)
    : nh_(nh), pnh_(pnh), updater_(nh, pnh) {
  XmlRpc::XmlRpcValue tree;
  pnh_.getParam(pnh_.getNamespace(), tree);
  std::vector<std::string> unused;
  params_ = loadDetectorParams(tree, &unused);
  for (const auto& key : unused) ROS_WARN("lane_marking_detector: unknown parameter %s ignored (misspelled?)", key.c_str());
  detector_ = std::make_unique<LaneMarkingDetector>(params_.detector);
  if (params_.mount_from_tf) {
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh_);
  }
  lines_pub_ = nh_.advertise<ImageLineArray>("lines", 5);
  debug_pub_ = nh_.advertise<sensor_msgs::Image>("debug_image", 1);
  updater_.setHardwareID("lane_marking_detector");
  updater_.add("lane marking detector", this, &LaneMarkingDetectorRos::diagnose);
  info_sub_ = nh_.subscribe("camera_info", 2, &LaneMarkingDetectorRos::onCameraInfo, this);
  image_sub_ = nh_.subscribe("image", params_.queue_size, &LaneMarkingDetectorRos::onImage, this);
}

void LaneMarkingDetectorRos::reject(const std::string& problem) {
  ++invalid_;
  last_problem_ = problem;
  ROS_WARN_THROTTLE(5.0, "lane_marking_detector: %s", problem.c_str());
}

void LaneMarkingDetectorRos::onCameraInfo(const sensor_msgs::CameraInfoConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (camera_ && msg->K == last_info_.K && msg->D == last_info_.D && msg->P == last_info_.P &&
      msg->R == last_info_.R && msg->width == last_info_.width && msg->height == last_info_.height) {
    return;
  }
  std::string problem;
  auto g = cameraGeometry(*msg, params_.rectified, &problem);
  if (!g) {
    reject("CameraInfo rejected: " + problem);
    return;
  }
  camera_ = g;
  last_info_ = *msg;
}

void LaneMarkingDetectorRos::lookUpMount(const std::string& camera_frame) {
  // The paint-width tests need the camera's height and pitch over the road: a mount that differs from the
  // parameters would silently reject paint. The camera is rigid on the vehicle: looked up once (latest).
  geometry_msgs::TransformStamped tf;
  try {
    tf = tf_buffer_->lookupTransform(params_.base_frame, camera_frame, ros::Time(0));
  } catch (const tf2::TransformException& e) {
    if ((ros::WallTime::now() - mount_warned_).toSec() > 10.0) {
      mount_warned_ = ros::WallTime::now();
      ROS_WARN("lane_marking_detector: no TF %s <- %s yet (%s): camera_height %.3f m, camera_pitch %.4f rad "
               "from the parameters", params_.base_frame.c_str(), camera_frame.c_str(), e.what(),
               params_.detector.camera_height_m, params_.detector.camera_pitch_rad);
    }
    return;
  }
  const auto& q = tf.transform.rotation;
  const tf2::Matrix3x3 m(tf2::Quaternion(q.x, q.y, q.z, q.w));
  cv::Matx33d R;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R(i, j) = m[i][j];
  }
  const auto& t = tf.transform.translation;
  double height = 0.0, pitch = 0.0, roll = 0.0;
  if (!cameraMountFromPose(R, cv::Vec3d(t.x, t.y, t.z), height, pitch, roll)) {
    params_.mount_from_tf = false;  // do not retry every frame
    ROS_ERROR("lane_marking_detector: TF %s <- %s puts the camera %.3f m above the road, pitched %.3f rad: "
              "unusable, camera_height / camera_pitch from the parameters", params_.base_frame.c_str(),
              camera_frame.c_str(), height, pitch);
    return;
  }
  DetectorParams d = params_.detector;
  d.camera_height_m = d.camera_height_m > 0.0 ? height : 0.0;  // camera_height 0 keeps the width tests off
  d.camera_pitch_rad = pitch;
  detector_ = std::make_unique<LaneMarkingDetector>(d);
  mount_source_ = "TF " + params_.base_frame + " <- " + camera_frame;
  params_.mount_from_tf = false;
  ROS_INFO("lane_marking_detector: camera mount from %s: height %.3f m, pitch %.4f rad (parameters: %.3f m, "
           "%.4f rad)%s", mount_source_.c_str(), height, pitch, params_.detector.camera_height_m,
           params_.detector.camera_pitch_rad, std::abs(roll) > 0.02 ? "; its roll is ignored" : "");
  params_.detector = d;
}

void LaneMarkingDetectorRos::onImage(const sensor_msgs::ImageConstPtr& msg) {
  process(msg);
  updater_.update();  // outside the lock: it calls diagnose()
}

void LaneMarkingDetectorRos::process(const sensor_msgs::ImageConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!camera_) {
    ROS_WARN_THROTTLE(5.0, "lane_marking_detector: no usable CameraInfo yet on %s", info_sub_.getTopic().c_str());
    return;
  }
  if ((last_info_.width != 0 && msg->width != last_info_.width) ||
      (last_info_.height != 0 && msg->height != last_info_.height)) {
    reject("image " + std::to_string(msg->width) + "x" + std::to_string(msg->height) + " does not match the " +
           "CameraInfo's " + std::to_string(last_info_.width) + "x" + std::to_string(last_info_.height));
    return;
  }
  if (params_.mount_from_tf) lookUpMount(msg->header.frame_id);
  const double cpu0 = threadCpuSeconds();
  cv_bridge::CvImageConstPtr grey;
  std::vector<DetectedLine> lines;
  try {
    // mono8 from any colour or 8/16-bit mono encoding; cv_bridge throws for the others and for corrupt sizes.
    grey = cv_bridge::toCvShare(msg, sensor_msgs::image_encodings::MONO8);
    DetectorStats stats;
    lines = detector_->detect(grey->image, *camera_, &stats);
    rejected_width_ += stats.rejected_width;
    rejected_change_ += stats.rejected_width_change;
  } catch (const cv_bridge::Exception& e) {
    reject("image (encoding '" + msg->encoding + "') unusable: " + e.what());
    return;
  } catch (const DetectorInputError& e) {
    reject(std::string("image unusable: ") + e.what());
    return;
  } catch (const cv::Exception& e) {
    reject(std::string("OpenCV error on the image: ") + e.what());
    return;
  }
  ImageLineArray out;
  out.header = msg->header;
  for (const auto& l : lines) {
    ImageLine il;
    il.map_id = 0;  // the localizer associates it
    il.rho = l.rho_px;
    il.gamma = l.gamma_rad;
    il.covariance = {l.covariance(0, 0), l.covariance(0, 1), l.covariance(1, 0), l.covariance(1, 1)};
    il.endpoints = {l.endpoints_px[0], l.endpoints_px[1], l.endpoints_px[2], l.endpoints_px[3]};
    out.lines.push_back(il);
  }
  lines_pub_.publish(out);
  const double cpu = threadCpuSeconds() - cpu0;
  ++frames_;
  lines_ += lines.size();
  cpu_s_ += cpu;
  max_cpu_s_ = std::max(max_cpu_s_, cpu);
  if (params_.publish_debug_image && debug_pub_.getNumSubscribers() > 0) {
    int top, bottom;
    detector_->roiRows(grey->image.rows, top, bottom);
    cv_bridge::CvImage debug(msg->header, sensor_msgs::image_encodings::BGR8,
                             LaneMarkingDetector::drawDetections(grey->image, lines, top, bottom));
    debug_pub_.publish(debug.toImageMsg());
  }
}

void LaneMarkingDetectorRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!camera_) {
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no usable CameraInfo");
  } else if (!last_problem_.empty()) {
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, last_problem_);
  } else {
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "detecting");
  }
  stat.add("frames", frames_);
  stat.add("invalid", invalid_);
  stat.add("lines per frame", frames_ ? static_cast<double>(lines_) / frames_ : 0.0);
  stat.add("segments rejected by paint width", rejected_width_);
  stat.add("segments rejected by width change", rejected_change_);
  stat.add("camera mount from", mount_source_);
  stat.add("camera height [m]", params_.detector.camera_height_m);
  stat.add("camera pitch [rad]", params_.detector.camera_pitch_rad);
  stat.add("mean CPU per frame [ms]", frames_ ? 1e3 * cpu_s_ / frames_ : 0.0);
  stat.add("max CPU per frame [ms]", 1e3 * max_cpu_s_);
  stat.add("rectified input", params_.rectified);
}

}  // namespace detector
}  // namespace dkff_localization
