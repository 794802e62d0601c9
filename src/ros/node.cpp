// The localizer as a standalone node: the same Localizer as the nodelet, spun by ros::spin.
#include <ros/ros.h>

#include <cstring>
#include <exception>
#include <iostream>

#include "dkff_localization/ros/localizer.h"

namespace {

constexpr const char* kUsage =
    "usage: rosrun dkff_localization dkff_localization_node [__name:=NAME] [topic:=remapped] ...\n"
    "The DKFF localizer as a standalone node (the nodelet is dkff_localization/LocalizationNodelet).\n"
    "Parameters come from the private namespace (config/default.yaml, a sensor-set YAML; see docs/NODE.md);\n"
    "usually started by: roslaunch dkff_localization localization.launch\n";

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {  // before ros::init and the NodeHandle, which waits for a master
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::cout << kUsage;
      return 0;
    }
  }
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
