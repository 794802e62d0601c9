// Validation shared by the input converters: finite values, frame ids, and covariances with the ROS
// conventions (all zero = unknown -> a configured default; covariance[0] = -1 = the field is not provided).
#pragma once

#include <geometry_msgs/TransformStamped.h>
#include <ros/time.h>
#include <tf2/buffer_core.h>

#include <string>
#include <vector>

#include "dkff_localization/core/types.h"

namespace dkff_localization {

enum class CovarianceStatus { kValid, kAbsent, kInvalid };

/// Extracts the sub-covariance over `indices` of the n x n row-major covariance `cov` into R.
/// - covariance[0] == -1: the field is absent (kAbsent);
/// - a zero variance on the diagonal (ROS: unknown) is replaced by default_variances[k] and its correlations
///   with the other components are dropped;
/// - the result must be finite and symmetric positive definite, otherwise kInvalid with `problem` set.
CovarianceStatus extractCovariance(const double* cov, int n, const std::vector<int>& indices,
                                   const std::vector<double>& default_variances, core::Matrix& R,
                                   std::string* problem);

/// True when R is finite, symmetric (relative tolerance) and positive definite.
bool isSymmetricPositiveDefinite(const core::Matrix& R);

/// Frame id without a leading '/' (tf2 rejects it).
std::string normalizeFrame(const std::string& frame_id);

/// target_T_source at `stamp` from the buffer; for a static transform any stamp works. False with `error`
/// when tf2 cannot give it (not yet received, extrapolation, unconnected trees) or it is not finite.
bool lookupTransform(const tf2::BufferCore& tf, const std::string& target, const std::string& source,
                     const ros::Time& stamp, core::Isometry3& target_T_source, std::string* error);

/// Eigen isometry of a geometry_msgs transform.
core::Isometry3 toIsometry(const geometry_msgs::Transform& t);

}  // namespace dkff_localization
