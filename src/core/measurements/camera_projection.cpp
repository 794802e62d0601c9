#include "dkff_localization/core/measurements/camera_projection.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "dkff_localization/core/measurements/vehicle_pose.h"

namespace dkff_localization {
namespace core {
namespace {

std::atomic<std::uint64_t> next_camera_id{1};

bool sameLayout(const StateIndex& a, const StateIndex& b) {
  return a.size == b.size && a.x == b.x && a.y == b.y && a.z == b.z && a.vx == b.vx && a.vy == b.vy &&
         a.vz == b.vz && a.yaw == b.yaw && a.yaw_rate == b.yaw_rate && a.alpha == b.alpha &&
         a.alpha_rate == b.alpha_rate && a.phi == b.phi && a.c0 == b.c0 && a.c1 == b.c1;
}

struct ProjectionCache {
  std::uint64_t camera_id = 0;  // 0: empty
  StateIndex idx;
  std::array<double, kMaxStateSize> x{};
  ProjectionMatrix pm;
};

}  // namespace

CameraProjection::CameraProjection(const PinholeIntrinsics& k, const Isometry3& base_T_camera_optical,
                                   double min_depth_m)
    : k_(k), base_T_camera_(base_T_camera_optical), min_depth_m_(min_depth_m) {
  K_ << k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0;
  valid_ = K_.allFinite() && k.fx > 0.0 && k.fy > 0.0 && base_T_camera_optical.matrix().allFinite() &&
           std::isfinite(min_depth_m) && min_depth_m > 0.0 && k.width >= 0 && k.height >= 0;
  id_ = next_camera_id.fetch_add(1, std::memory_order_relaxed);
}

ProjectionMatrix CameraProjection::projection(const Vector& x, const StateIndex& idx) const {
  const VehiclePose pose = VehiclePose::fromState(x, idx);
  const Matrix3 R_cb = base_T_camera_.linear().transpose();
  const Vector3& t_bc = base_T_camera_.translation();
  // camera_T_map = (map_T_base * base_T_camera)^-1: R_cm = R_bc^T R^T, t_cm = -R_bc^T (t_bc + R^T p).
  const Matrix3 R_cm = R_cb * pose.R.transpose();
  const Vector3 t_cm = -R_cb * t_bc - R_cm * pose.p;
  const Matrix3 KR = K_ * R_cm;

  ProjectionMatrix pm;
  pm.state_size = idx.size;
  pm.P.leftCols<3>() = KR;
  pm.P.col(3) = K_ * t_cm;
  pm.camera_center_map_m = pose.toMap(t_bc);

  // Position states move only t_cm = ... - R_cm p.
  const int position_columns[3] = {pose.col_x, pose.col_y, pose.col_z};
  for (int axis = 0; axis < 3; ++axis) {
    if (position_columns[axis] < 0) continue;
    Matrix34& d = pm.dP[pm.count];
    d.setZero();
    d.col(3) = -KR.col(axis);
    pm.column[pm.count++] = position_columns[axis];
  }
  // Rotation states move R_cm and, through it, t_cm: d[R_cm | t_cm] = [dR_cm | -dR_cm p].
  const auto add_rotation = [&](int column, const Matrix3& dR_map_base) {
    if (column < 0) return;
    const Matrix3 KdR = K_ * (R_cb * dR_map_base.transpose());
    Matrix34& d = pm.dP[pm.count];
    d.leftCols<3>() = KdR;
    d.col(3) = -KdR * pose.p;
    pm.column[pm.count++] = column;
  };
  add_rotation(pose.col_yaw, pose.dR_dyaw);
  add_rotation(pose.col_alpha, pose.dR_dalpha);
  return pm;
}

const ProjectionMatrix& CameraProjection::cachedProjection(const Vector& x, const StateIndex& idx) const {
  thread_local ProjectionCache cache;
  const bool keyable = x.size() <= kMaxStateSize;
  if (keyable && cache.camera_id == id_ && sameLayout(cache.idx, idx) &&
      std::equal(x.data(), x.data() + x.size(), cache.x.begin())) {
    return cache.pm;
  }
  cache.pm = projection(x, idx);
  cache.camera_id = keyable ? id_ : 0;
  cache.idx = idx;
  if (keyable) std::copy(x.data(), x.data() + x.size(), cache.x.begin());
  return cache.pm;
}

double CameraProjection::depth(const ProjectionMatrix& pm, const Vector3& X_map_m) {
  // K's last row is (0, 0, 1), so the third homogeneous coordinate is the optical z.
  return pm.P.row(2).head<3>().dot(X_map_m) + pm.P(2, 3);
}

bool CameraProjection::projectPoint(const ProjectionMatrix& pm, const Vector3& X_map_m, Vector2& uv_px,
                                    Matrix* J_uv_x) const {
  const Eigen::Vector4d X = X_map_m.homogeneous();
  const Vector3 xh = pm.P * X;  // eq 14
  if (!(xh(2) > min_depth_m_)) return false;
  const double inv_w = 1.0 / xh(2);
  uv_px = xh.head<2>() * inv_w;
  if (J_uv_x) {
    J_uv_x->setZero(2, pm.state_size);
    for (int k = 0; k < pm.count; ++k) {
      const Vector3 dxh = pm.dP[k] * X;
      J_uv_x->col(pm.column[k]) = (dxh.head<2>() - uv_px * dxh(2)) * inv_w;
    }
  }
  return uv_px.allFinite();
}

bool CameraProjection::clipToFront(const ProjectionMatrix& pm, Vector3& a_map_m, Vector3& b_map_m) const {
  const double da = depth(pm, a_map_m), db = depth(pm, b_map_m);
  if (!(da > min_depth_m_) && !(db > min_depth_m_)) return false;
  if (!std::isfinite(da) || !std::isfinite(db)) return false;
  // Depth is affine along the segment: move the hidden endpoint onto the plane depth = min depth.
  if (da <= min_depth_m_) {
    a_map_m += (min_depth_m_ - da) / (db - da) * (b_map_m - a_map_m);
  } else if (db <= min_depth_m_) {
    b_map_m += (min_depth_m_ - db) / (da - db) * (a_map_m - b_map_m);
  }
  return true;
}

}  // namespace core
}  // namespace dkff_localization
