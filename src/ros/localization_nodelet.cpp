// The localizer as a nodelet (dkff_localization/LocalizationNodelet, nodelet_plugins.xml).
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>
#include <stdexcept>

#include "dkff_localization/ros/localizer.h"

namespace dkff_localization {

class LocalizationNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    try {
      localizer_ = std::make_unique<Localizer>(getNodeHandle(), getPrivateNodeHandle());
    } catch (const std::exception& e) {
      // A nodelet cannot exit its manager: say why loudly and stay inert.
      NODELET_FATAL("dkff_localization: %s", e.what());
    }
  }

  std::unique_ptr<Localizer> localizer_;
};

}  // namespace dkff_localization

PLUGINLIB_EXPORT_CLASS(dkff_localization::LocalizationNodelet, nodelet::Nodelet)
