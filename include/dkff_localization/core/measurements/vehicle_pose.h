// The vehicle pose T_map_base from a state vector and its derivatives with respect to the pose states: the
// shared piece of every measurement model that depends on a sensor's extrinsics (GPS lever arm, 3D sensor,
// camera).
#pragma once

#include "dkff_localization/core/types.h"

namespace dkff_localization {
namespace core {

/// T_map_base with R = Rz(yaw) Ry(-alpha) (alpha = climb angle, nose up positive) and p = (x, y, z).
/// In the Filter2D layout z and alpha are 0 and have no state column.
struct VehiclePose {
  Matrix3 R = Matrix3::Identity();         ///< R_map_base
  Vector3 p = Vector3::Zero();             ///< [m] base_link origin in the map frame
  Matrix3 dR_dyaw = Matrix3::Zero();       ///< dR/dyaw [1/rad]
  Matrix3 dR_dalpha = Matrix3::Zero();     ///< dR/dalpha [1/rad]; zero when the layout lacks alpha
  int col_x = -1, col_y = -1, col_z = -1;  ///< state columns of the pose states; -1 where absent
  int col_yaw = -1, col_alpha = -1;

  /// Pose of state x in layout idx. x must have idx.size entries (checked by the callers).
  static VehiclePose fromState(const Vector& x, const StateIndex& idx);

  Isometry3 mapTBase() const;

  /// X_map = R q + p for a point q given in base_link.
  Vector3 toMap(const Vector3& q_base_m) const { return R * q_base_m + p; }
  /// Writes d(toMap(q))/dx into the pose-state columns of J (3 x state size); other columns are untouched.
  void toMapJacobian(const Vector3& q_base_m, Eigen::Ref<Matrix> J) const;

  /// q_base = R^T (X_map - p) for a point X given in the map frame.
  Vector3 toBase(const Vector3& X_map_m) const { return R.transpose() * (X_map_m - p); }
  /// Writes d(toBase(X))/dx into the pose-state columns of J (3 x state size); other columns are untouched.
  void toBaseJacobian(const Vector3& X_map_m, Eigen::Ref<Matrix> J) const;
};

/// States up to this size are memoized by the camera projection cache (Filter3D has 13; the online time
/// offsets and calibrations append states after it). A larger state is projected without the cache: the
/// models accept a state of any size.
constexpr int kMaxStateSize = 32;
/// A 3 x state-size Jacobian (any state size: a bound here once made every camera model refuse the
/// calibrated 3D state of 19 entries).
using PointJacobian = Eigen::Matrix<double, 3, Eigen::Dynamic>;

/// True when x has the layout's size, the layout a horizontal pose and x only finite entries (every model
/// checks this first). Any size: the converters evaluate the models at the augmented state (vehicle states
/// followed by time offsets and calibrations), whose size grows with the configuration.
bool isUsableState(const Vector& x, const StateIndex& idx);

}  // namespace core
}  // namespace dkff_localization
