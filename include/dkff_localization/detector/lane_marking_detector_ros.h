// The ROS side of the lane-marking detector (nodelet dkff_localization/LaneMarkingDetectorNodelet and the node
// lane_marking_detector_node): sensor_msgs/Image + CameraInfo in, ImageLineArray (map_id 0, rectified image,
// Hesse form about P's principal point) and a debug image out. Parameters: docs/DETECTOR.md.
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "dkff_localization/detector/lane_marking_detector.h"

namespace dkff_localization {
namespace detector {

struct DetectorNodeParams {
  DetectorParams detector;
  bool rectified = true;           ///< the image topic is rectified (else K, D are used to rectify detections)
  bool publish_debug_image = true;  ///< draw the detections (only while someone subscribes)
  int queue_size = 2;              ///< images waiting: a slow CPU drops old frames instead of lagging
  /// the camera's height and pitch from TF (base_frame <- the image's frame) once available, else the parameters
  bool mount_from_tf = true;
  std::string base_frame = "base_link";  ///< a frame on the road plane under the vehicle (x forward, z up)
};

/// Loads and validates the private parameters; throws ParameterError naming the key ("~min_contrast: ...").
DetectorNodeParams loadDetectorParams(const XmlRpc::XmlRpcValue& tree, std::vector<std::string>* unused_keys);

/// The camera geometry of a CameraInfo for the detector; nullopt with `problem` when unusable.
std::optional<CameraGeometry> cameraGeometry(const sensor_msgs::CameraInfo& msg, bool rectified,
                                             std::string* problem);

class LaneMarkingDetectorRos {
 public:
  LaneMarkingDetectorRos(ros::NodeHandle nh, ros::NodeHandle pnh);

 private:
  void onImage(const sensor_msgs::ImageConstPtr& msg);
  void process(const sensor_msgs::ImageConstPtr& msg);
  void onCameraInfo(const sensor_msgs::CameraInfoConstPtr& msg);
  void reject(const std::string& problem);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);
  void lookUpMount(const std::string& camera_frame);

  ros::NodeHandle nh_, pnh_;
  DetectorNodeParams params_;
  std::unique_ptr<LaneMarkingDetector> detector_;
  ros::Subscriber image_sub_, info_sub_;
  ros::Publisher lines_pub_, debug_pub_;
  diagnostic_updater::Updater updater_;
  std::mutex mutex_;
  std::optional<CameraGeometry> camera_;
  sensor_msgs::CameraInfo last_info_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::string mount_source_ = "parameters";  ///< where camera_height / camera_pitch come from
  ros::WallTime mount_warned_;
  std::uint64_t frames_ = 0, invalid_ = 0, lines_ = 0, rejected_width_ = 0, rejected_change_ = 0;
  double cpu_s_ = 0.0, max_cpu_s_ = 0.0;
  std::string last_problem_;
};

}  // namespace detector
}  // namespace dkff_localization
