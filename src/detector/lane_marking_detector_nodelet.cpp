// The lane-marking detector as a nodelet (dkff_localization/LaneMarkingDetectorNodelet, nodelet_plugins.xml).
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>
#include <stdexcept>

#include "dkff_localization/detector/lane_marking_detector_ros.h"

namespace dkff_localization {

class LaneMarkingDetectorNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    try {
      detector_ = std::make_unique<detector::LaneMarkingDetectorRos>(getNodeHandle(), getPrivateNodeHandle());
    } catch (const std::exception& e) {
      NODELET_FATAL("lane_marking_detector: %s", e.what());  // a nodelet cannot exit its manager
    }
  }

  std::unique_ptr<detector::LaneMarkingDetectorRos> detector_;
};

}  // namespace dkff_localization

PLUGINLIB_EXPORT_CLASS(dkff_localization::LaneMarkingDetectorNodelet, nodelet::Nodelet)
