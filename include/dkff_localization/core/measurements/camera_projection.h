// The pinhole projection matrix P(x) = K [R_cm | t_cm] (map -> camera optical) of a camera mounted on the
// vehicle, with its derivatives with respect to the pose states: the shared piece of camera points and camera
// lines (line-point duality, paper eq 14-15).
#pragma once

#include <array>
#include <cstdint>

#include "dkff_localization/core/measurement_model.h"
#include "dkff_localization/core/types.h"

namespace dkff_localization {
namespace core {

/// Intrinsics of the rectified image [px]. width/height 0 = unknown: then every point in front of the camera
/// counts as in view.
struct PinholeIntrinsics {
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  // a default-constructed value is invalid (fx = 0)
  int width = 0, height = 0;
};

using Matrix34 = Eigen::Matrix<double, 3, 4>;

/// P(x) at one state, with dP/dx_k for the pose states k the layout has (x, y, z, yaw, alpha; at most 5). All
/// other state columns of P's derivative are zero.
struct ProjectionMatrix {
  static constexpr int kMaxPoseStates = 5;
  Matrix34 P = Matrix34::Zero();
  int state_size = 0;
  int count = 0;  ///< number of valid entries in column/dP
  /// The first num_position entries are the position states: their dP is [0 | -K R_cm e_axis] (only the
  /// last column is non-zero), so dP [X; 1] = dP.col(3) needs no product.
  int num_position = 0;
  std::array<int, kMaxPoseStates> column{};       ///< state column of dP[k]
  std::array<int, kMaxPoseStates> rank{};         ///< position of column[k] among the columns, ascending
  std::array<Matrix34, kMaxPoseStates> dP{};      ///< dP/dx_column[k]
  Vector3 camera_center_map_m = Vector3::Zero();  ///< optical centre in the map frame
};
static_assert(ProjectionMatrix::kMaxPoseStates <= SparseJacobian::kMaxColumns, "a camera Jacobian must fit");

class CameraProjection {
 public:
  /// min_depth_m: points with depth (optical z) <= this are behind the camera / invalid.
  CameraProjection(const PinholeIntrinsics& k, const Isometry3& base_T_camera_optical,
                   double min_depth_m = 0.1);

  /// False when the intrinsics or extrinsics are unusable (non-finite, non-positive focal length).
  bool valid() const { return valid_; }
  const PinholeIntrinsics& intrinsics() const { return k_; }
  double min_depth_m() const { return min_depth_m_; }
  const Isometry3& base_T_camera_optical() const { return base_T_camera_; }

  /// P(x) and its derivatives. x must be a usable state of layout idx (see isUsableState).
  ProjectionMatrix projection(const Vector& x, const StateIndex& idx) const;

  /// The same as projection(), memoized per thread for the last (camera, layout, state): all camera points
  /// and lines of one local-filter update are evaluated at one state and then share a single P(x). The
  /// reference stays valid until this thread's next call.
  const ProjectionMatrix& cachedProjection(const Vector& x, const StateIndex& idx) const;
  /// cachedProjection() for any x: nullptr when x is not a usable state of layout idx (isUsableState). A hit
  /// in the cache (a state already found usable) skips that check.
  const ProjectionMatrix* cachedProjectionIfUsable(const Vector& x, const StateIndex& idx) const;

  /// Depth [m] of a map point: the optical z coordinate, equal to the third row of P [X; 1].
  static double depth(const ProjectionMatrix& pm, const Vector3& X_map_m);

  /// Pixel (u, v) of a map point; false when it is not in front of the camera (depth <= min depth) or a
  /// value is not finite. With J_uv_x non-null it receives du,v/dx (2 x state size).
  bool projectPoint(const ProjectionMatrix& pm, const Vector3& X_map_m, Vector2& uv_px,
                    Matrix* J_uv_x = nullptr) const;
  /// The same with du,v/dx by its non-zero columns (pm's pose states).
  bool projectPoint(const ProjectionMatrix& pm, const Vector3& X_map_m, Vector2& uv_px,
                    SparseJacobian& J_uv_x) const;

  /// Clips the map segment a-b to its part in front of the camera (depth >= min depth), moving the endpoint
  /// that is behind. False when no part of it is in front.
  bool clipToFront(const ProjectionMatrix& pm, Vector3& a_map_m, Vector3& b_map_m) const;

 private:
  PinholeIntrinsics k_;
  Isometry3 base_T_camera_;
  Eigen::Matrix3d K_;
  double min_depth_m_;
  bool valid_;
  std::uint64_t id_;  ///< identifies these parameters in the projection cache (copies share it)
};

}  // namespace core
}  // namespace dkff_localization
