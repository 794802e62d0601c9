// The localizer as a standalone node: the same Localizer as the nodelet, spun by ros::spin.
#include <ros/ros.h>

#include <exception>

#include "dkff_localization/ros/localizer.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "dkff_localization");
  try {
    dkff_localization::Localizer localizer(ros::NodeHandle(), ros::NodeHandle("~"));
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("dkff_localization: %s", e.what());
    return 1;
  }
  return 0;
}
