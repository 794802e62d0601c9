// The localizer as a standalone node: the same Localizer as the nodelet, spun by ros::spin, with the master
// watchdog (master_watchdog.h) that ends the process with code 2 when the master is lost or restarted.
#include <ros/ros.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <iostream>
#include <memory>
#include <thread>

#include "dkff_localization/ros/localizer.h"
#include "dkff_localization/ros/master_watchdog.h"

namespace {
constexpr int kExitMasterLost = 2;
constexpr double kShutdownGraceS = 1.0;  ///< then the process ends even when shutting down hangs
std::atomic<bool> g_master_lost{false};

void onMasterLost(const std::string& reason) {
  const std::string text = "dkff_localization: " + reason + "; exiting with code 2 so that respawn starts the node "
                           "on the current master (~master_watchdog: false disables this)";
  std::cerr << "[FATAL] " << text << std::endl;
  ROS_FATAL("%s", text.c_str());
  g_master_lost = true;
  ros::requestShutdown();
  std::thread([] {
    std::this_thread::sleep_for(std::chrono::duration<double>(kShutdownGraceS));
    std::_Exit(kExitMasterLost);
  }).detach();
}
}  // namespace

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
  std::unique_ptr<dkff_localization::MasterWatchdog> watchdog;
  try {
    dkff_localization::Localizer localizer(ros::NodeHandle(), ros::NodeHandle("~"));
    if (localizer.params().master_watchdog) {
      watchdog = std::make_unique<dkff_localization::MasterWatchdog>(localizer.params().master_watchdog_timeout_s,
                                                                      onMasterLost);
    }
    ros::spin();
    watchdog.reset();
    if (g_master_lost) return kExitMasterLost;
  } catch (const std::exception& e) {
    // Also on stderr directly: the process ends right away, before rosconsole may have written the line.
    std::cerr << "[FATAL] dkff_localization: " << e.what() << std::endl;
    ROS_FATAL("dkff_localization: %s", e.what());
    return 1;
  }
  return 0;
}
