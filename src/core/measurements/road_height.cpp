#include "dkff_localization/core/measurements/road_height.h"

#include <cmath>

#include "dkff_localization/core/measurements/vehicle_pose.h"

namespace dkff_localization {
namespace core {

RoadHeight::RoadHeight(double distance_m)
    : distance_m_(distance_m), valid_(std::isfinite(distance_m) && distance_m > 0.0) {}

bool RoadHeight::supports(const StateIndex& idx) const {
  return StateIndex::has(idx.c0) && StateIndex::has(idx.c1);
}

bool RoadHeight::evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const {
  if (!valid_ || !supports(idx) || !isUsableState(x, idx)) return false;
  // Eq 10: the height of the vertical clothoid at arc length d relative to the current grade line.
  const double d = distance_m_;
  const double d2_half = 0.5 * d * d, d3_sixth = d * d * d / 6.0;
  h.resize(1);
  h(0) = x(idx.c0) * d2_half + x(idx.c1) * d3_sixth;
  H.setZero(1, idx.size);
  H(0, idx.c0) = d2_half;
  H(0, idx.c1) = d3_sixth;
  return true;
}

}  // namespace core
}  // namespace dkff_localization
