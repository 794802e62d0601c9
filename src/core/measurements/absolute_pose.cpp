#include "dkff_localization/core/measurements/absolute_pose.h"

#include "dkff_localization/core/measurements/vehicle_pose.h"

namespace dkff_localization {
namespace core {

AbsolutePose::AbsolutePose(const PoseAxes& axes)
    : axes_(axes), first_angle_row_(int(axes.x) + int(axes.y) + int(axes.z)) {}

bool AbsolutePose::supports(const StateIndex& idx) const {
  if (axes_.z && !StateIndex::has(idx.z)) return false;
  if (axes_.pitch && !StateIndex::has(idx.alpha)) return false;
  return true;
}

bool AbsolutePose::evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const {
  if (!valid() || !supports(idx) || !isUsableState(x, idx)) return false;
  const int d = dimension();
  h.resize(d);
  H.setZero(d, idx.size);
  int row = 0;
  // Every component is a state (or minus one): H is a selection.
  auto take = [&](bool used, int col, double sign) {
    if (!used) return;
    h(row) = sign * x(col);
    H(row, col) = sign;
    ++row;
  };
  take(axes_.x, idx.x, 1.0);
  take(axes_.y, idx.y, 1.0);
  take(axes_.z, idx.z, 1.0);
  take(axes_.yaw, idx.yaw, 1.0);
  take(axes_.pitch, idx.alpha, -1.0);  // ROS pitch is positive nose down, the climb angle nose up
  return true;
}

void AbsolutePose::residualInto(const ConstVectorRef& z, const Vector& h, Vector& r) const {
  r = z - h;
  for (int i = first_angle_row_; i < r.size(); ++i) r(i) = wrapAngle(r(i));
}

}  // namespace core
}  // namespace dkff_localization
