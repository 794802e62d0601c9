// LocalizerCore's entry points of the pose and map_road_height input types (twist, gnss_heading and
// gps_velocity use addConverted, input_registry.cpp): each message goes through submitMessage like those of
// localizer_core.cpp.
#include "dkff_localization/ros/localizer_core.h"
#include "localizer_core_submit.h"

namespace dkff_localization {

void LocalizerCore::addPose(std::size_t input, const geometry_msgs::PoseWithCovarianceStamped& msg, double now_s) {
  InputSlot& slot = inputs_.at(input);
  if (slot.params.differential && !slot.differencer) slot.differencer = std::make_shared<PoseDifferencer>();
  std::shared_ptr<PoseDifferencer> previous = slot.differencer;
  submitMessage(input, msg, now_s,
                [previous](const geometry_msgs::PoseWithCovarianceStamped& m, const InputContext& ctx) {
                  return convertPose(m, ctx, previous.get());
                });
}

void LocalizerCore::addMapRoadHeight(std::size_t input, const nav_msgs::Odometry& msg, double now_s) {
  InputSlot& slot = inputs_.at(input);
  if (!slot.road_track) slot.road_track = std::make_shared<MapRoadHeightTrack>();
  std::shared_ptr<MapRoadHeightTrack> track = slot.road_track;
  submitMessage(input, msg, now_s, [track](const nav_msgs::Odometry& m, const InputContext& ctx) {
    return convertMapRoadHeight(m, ctx, track.get());
  });
}

}  // namespace dkff_localization
