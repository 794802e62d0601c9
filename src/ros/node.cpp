// The localizer as a standalone node: the same Localizer as the nodelet, spun by ros::spin.
#include <ros/ros.h>

#include <exception>
#include <iostream>

#include "dkff_localization/ros/localizer.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "dkff_localization");
  try {
    dkff_localization::Localizer localizer(ros::NodeHandle(), ros::NodeHandle("~"));
    ros::spin();
  } catch (const std::exception& e) {
    // Also on stderr directly: the process ends right away, before rosconsole may have written the line.
    std::cerr << "[FATAL] dkff_localization: " << e.what() << std::endl;
    ROS_FATAL("dkff_localization: %s", e.what());
    return 1;
  }
  return 0;
}
