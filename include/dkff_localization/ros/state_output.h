// The fused state -> nav_msgs/Odometry (pose in the map frame, twist in base_link, both with covariance
// propagated through the Jacobian of the conversion) and the map -> base_link transform.
#pragma once

#include <nav_msgs/Odometry.h>

#include <string>

#include "dkff_localization/core/types.h"

namespace dkff_localization {

/// map_T_base of a state: R = Rz(yaw) Ry(-alpha), p = (x, y, z) (z = 0 and alpha = 0 in the 2d layout).
core::Isometry3 mapTBase(const core::Vector& x, const core::StateIndex& idx);

/// Odometry of state x with covariance P. Components the model lacks (roll; z, pitch in 2d; their rates) get
/// `unmodelled_variance` on the diagonal so that consumers see them as unknown but bounded.
nav_msgs::Odometry toOdometry(const core::Vector& x, const core::Matrix& P, const core::StateIndex& idx,
                              const ros::Time& stamp, const std::string& map_frame,
                              const std::string& base_frame, double unmodelled_variance);

}  // namespace dkff_localization
