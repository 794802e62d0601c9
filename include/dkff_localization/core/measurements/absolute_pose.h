// Absolute pose of base_link in the map frame: a pose source (another localizer, motion capture, a scan
// matcher), an AHRS's orientation or a dual-antenna GNSS heading.
#pragma once

#include "dkff_localization/core/measurement_model.h"

namespace dkff_localization {
namespace core {

/// Which components of the pose an AbsolutePose measures.
struct PoseAxes {
  bool x = false, y = false, z = false, yaw = false, pitch = false;
  int count() const { return int(x) + int(y) + int(z) + int(yaw) + int(pitch); }
};

/// z = the enabled subset, in this order, of
///   x, y, z [m]   base_link origin in the map frame
///   yaw [rad]     heading of base_link, counter-clockwise from the map x axis (ENU: from east)
///   pitch [rad]   ROS pitch of base_link (REP-103, positive nose down) = -alpha
/// For R = Rz(yaw) Ry(-alpha) these are the yaw and pitch of ROS's Z-Y-X Euler angles. The residual wraps
/// yaw and pitch to (-pi, pi]. z and pitch need the Filter3D states (supports() is false in Filter2D).
class AbsolutePose : public MeasurementModel {
 public:
  explicit AbsolutePose(const PoseAxes& axes);

  int dimension() const override { return axes_.count(); }
  const char* name() const override { return "absolute_pose"; }
  bool evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const override;
  void residualInto(const ConstVectorRef& z, const Vector& h, Vector& r) const override;

  /// False when the layout lacks a state an enabled component needs (z, alpha in Filter2D).
  bool supports(const StateIndex& idx) const;
  /// False when no component is enabled.
  bool valid() const { return axes_.count() > 0; }

 private:
  PoseAxes axes_;
  int first_angle_row_;  ///< rows from here on are angles
};

}  // namespace core
}  // namespace dkff_localization
