// The static-extrinsics cache (transform_cache.h) and the converters' lookup through it (inputs.h).
#include "dkff_localization/ros/transform_cache.h"

#include <exception>

#include "dkff_localization/ros/inputs.h"
#include "dkff_localization/ros/message_checks.h"

namespace dkff_localization {

bool StaticTransformCache::lookup(const tf2::BufferCore& tf, const std::string& target, const std::string& source,
                                  const ros::Time& stamp, core::Isometry3& target_T_source, std::string* error) {
  if ((!target.empty() && target[0] == '/') || (!source.empty() && source[0] == '/')) {
    return lookup(tf, normalizeFrame(target), normalizeFrame(source), stamp, target_T_source, error);
  }
  if (target == source) return lookupTransform(tf, target, source, stamp, target_T_source, error);
  for (const Entry& e : entries_) {
    if (e.source != source || e.target != target) continue;
    if (!e.is_static) return lookupTransform(tf, target, source, stamp, target_T_source, error);
    target_T_source = e.target_T_source;
    ++hits_;
    return true;
  }
  // A pair not asked for since the last invalidation. A chain of static links only has no time of its own:
  // tf2 stamps it 0 at ros::Time(0) (a dynamic link gives its latest time), and gives the same transform at
  // any stamp. A pair tf2 cannot connect yet gets no entry: the message waits for its transform as before.
  geometry_msgs::TransformStamped probe;
  try {
    probe = tf.lookupTransform(target, source, ros::Time(0));
  } catch (const std::exception&) {
    return lookupTransform(tf, target, source, stamp, target_T_source, error);
  }
  Entry e;
  e.target = target, e.source = source;
  e.is_static = probe.header.stamp.isZero();
  if (e.is_static) {
    e.target_T_source = toIsometry(probe.transform);
    // Not finite: looked up (and refused) per message, with lookupTransform's error.
    if (!e.target_T_source.matrix().allFinite()) {
      return lookupTransform(tf, target, source, stamp, target_T_source, error);
    }
  }
  entries_.push_back(e);
  if (!e.is_static) return lookupTransform(tf, target, source, stamp, target_T_source, error);
  target_T_source = e.target_T_source;
  return true;
}

bool lookupTransform(const InputContext& ctx, const std::string& target, const std::string& source,
                     const ros::Time& stamp, core::Isometry3& target_T_source, std::string* error) {
  if (ctx.transforms != nullptr) {
    return ctx.transforms->lookup(*ctx.tf, target, source, stamp, target_T_source, error);
  }
  return lookupTransform(*ctx.tf, target, source, stamp, target_T_source, error);
}

}  // namespace dkff_localization
