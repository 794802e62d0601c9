// The lane-marking detector as a standalone node: the same LaneMarkingDetectorRos as the nodelet.
#include <ros/ros.h>

#include <cstring>
#include <exception>
#include <iostream>

#include "dkff_localization/detector/lane_marking_detector_ros.h"

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {  // before ros::init and the NodeHandle, which waits for a master
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::cout << "usage: rosrun dkff_localization lane_marking_detector_node [image:=...] [camera_info:=...]\n"
                   "The lane-marking detector (docs/DETECTOR.md) as a node; the nodelet is\n"
                   "dkff_localization/LaneMarkingDetectorNodelet. Parameters from the private namespace.\n";
      return 0;
    }
  }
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
