// Sensor extrinsics looked up once while the chain between two frames is static (every link from /tf_static):
// a tf2 lookup walks the tree under the buffer's mutex and builds a TransformStamped with its frame names for
// every message otherwise. Chains with a dynamic link (odom -> base_link, map -> odom) are looked up at each
// stamp as before. The owner of the buffer calls invalidate() after a static transform changed.
#pragma once

#include <ros/time.h>
#include <tf2/buffer_core.h>

#include <cstdint>
#include <string>
#include <vector>

#include "dkff_localization/core/types.h"

namespace dkff_localization {

class StaticTransformCache {
 public:
  /// target_T_source at `stamp`, as lookupTransform (message_checks.h) gives it: from the cache when the chain
  /// is static (the same transform at every stamp), else from `tf` at `stamp`. Frames without a leading '/'.
  bool lookup(const tf2::BufferCore& tf, const std::string& target, const std::string& source,
              const ros::Time& stamp, core::Isometry3& target_T_source, std::string* error);
  /// Forgets every pair: a /tf_static message arrived (a static link may have changed or been added).
  void invalidate() { entries_.clear(), ++generation_; }
  std::uint64_t generation() const { return generation_; }  ///< invalidations so far
  std::uint64_t hits() const { return hits_; }              ///< lookups answered from the cache

 private:
  struct Entry {
    std::string target, source;
    bool is_static = false;  ///< false: a dynamic link, looked up at each stamp until the next invalidate()
    core::Isometry3 target_T_source = core::Isometry3::Identity();
  };
  std::vector<Entry> entries_;  ///< one per (target, source) pair asked for: a few sensors
  std::uint64_t generation_ = 0, hits_ = 0;
};

}  // namespace dkff_localization
