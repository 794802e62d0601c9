// The lane-marking detector as a standalone node: the same LaneMarkingDetectorRos as the nodelet.
#include <ros/ros.h>

#include <exception>
#include <iostream>

#include "dkff_localization/detector/lane_marking_detector_ros.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "lane_marking_detector");
  try {
    dkff_localization::detector::LaneMarkingDetectorRos detector(ros::NodeHandle(), ros::NodeHandle("~"));
    ros::spin();
  } catch (const std::exception& e) {
    std::cerr << "[FATAL] lane_marking_detector: " << e.what() << std::endl;
    ROS_FATAL("lane_marking_detector: %s", e.what());
    return 1;
  }
  return 0;
}
