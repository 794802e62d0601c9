// The estimate CSV of dkff_replay (the columns of evaluation/recorder.py): stamp_s, x_m, y_m, z_m, yaw_rad,
// cov_00..cov_55, one row per odometry/filtered output.
#pragma once

#include <nav_msgs/Odometry.h>

#include <cstdio>

namespace dkff_localization {
namespace replay {

void writeEstimateCsvHeader(std::FILE* csv);
/// The row exactly as fprintf("%.9f,%.6f,%.6f,%.6f,%.9f" then ",%.9g" per covariance entry) prints it.
void writeEstimateRow(std::FILE* csv, const nav_msgs::Odometry& odom);
/// The yaw [rad] of a quaternion.
double yawOf(const geometry_msgs::Quaternion& q);

}  // namespace replay
}  // namespace dkff_localization
