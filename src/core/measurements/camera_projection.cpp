#include "dkff_localization/core/measurements/camera_projection.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>

#include "dkff_localization/core/measurements/vehicle_pose.h"

namespace dkff_localization {
namespace core {
namespace {

std::atomic<std::uint64_t> next_camera_id{1};

struct ProjectionCache {
  std::uint64_t camera_id = 0;  // 0: empty
  StateIndex idx;
  std::array<double, kMaxStateSize> x{};
  bool usable = false;  // x is a usable state of idx (isUsableState)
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
  pm.num_position = pm.count;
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
  // Where each column goes in a SparseJacobian (ascending columns, whatever the layout's order).
  for (int a = 0; a < pm.count; ++a) {
    pm.rank[a] = 0;
    for (int b = 0; b < pm.count; ++b) pm.rank[a] += pm.column[b] < pm.column[a] ? 1 : 0;
  }
  return pm;
}

namespace {

// The cache entry matches (camera, layout, state): layout and state compared bytewise (a state equal in
// value but not in bits, e.g. -0.0 against 0.0, only costs a recomputation).
bool cacheHit(const ProjectionCache& cache, std::uint64_t id, const Vector& x, const StateIndex& idx) {
  static_assert(sizeof(StateIndex) == 14 * sizeof(int), "StateIndex is compared bytewise: no padding");
  return cache.camera_id == id && x.size() == cache.idx.size &&
         std::memcmp(&cache.idx, &idx, sizeof(StateIndex)) == 0 &&
         std::memcmp(cache.x.data(), x.data(), sizeof(double) * x.size()) == 0;
}

thread_local ProjectionCache projection_cache;

}  // namespace

const ProjectionMatrix& CameraProjection::cachedProjection(const Vector& x, const StateIndex& idx) const {
  ProjectionCache& cache = projection_cache;
  const bool keyable = x.size() <= kMaxStateSize;
  if (keyable && cacheHit(cache, id_, x, idx)) return cache.pm;
  cache.pm = projection(x, idx);
  cache.camera_id = keyable ? id_ : 0;
  cache.idx = idx;
  cache.usable = isUsableState(x, idx);  // once per miss, so that cachedProjectionIfUsable can trust a hit
  if (keyable) std::copy(x.data(), x.data() + x.size(), cache.x.begin());
  return cache.pm;
}

const ProjectionMatrix* CameraProjection::cachedProjectionIfUsable(const Vector& x,
                                                                   const StateIndex& idx) const {
  const ProjectionCache& cache = projection_cache;
  if (cache.usable && x.size() <= kMaxStateSize && cacheHit(cache, id_, x, idx)) return &cache.pm;
  if (!isUsableState(x, idx)) return nullptr;
  return &cachedProjection(x, idx);
}

double CameraProjection::depth(const ProjectionMatrix& pm, const Vector3& X_map_m) {
  // K's last row is (0, 0, 1), so the third homogeneous coordinate is the optical z.
  return pm.P.row(2).head<3>().dot(X_map_m) + pm.P(2, 3);
}

bool CameraProjection::projectPoint(const ProjectionMatrix& pm, const Vector3& X_map_m, Vector2& uv_px,
                                    Matrix* J_uv_x) const {
  if (J_uv_x == nullptr) {
    const Vector3 xh = pm.P * X_map_m.homogeneous();  // eq 14
    if (!(xh(2) > min_depth_m_)) return false;
    uv_px = xh.head<2>() * (1.0 / xh(2));  // as below, bit for bit
    return uv_px.allFinite();
  }
  SparseJacobian J;
  if (!projectPoint(pm, X_map_m, uv_px, J)) return false;
  J.toDense(2, pm.state_size, *J_uv_x);
  return true;
}

bool CameraProjection::projectPoint(const ProjectionMatrix& pm, const Vector3& X_map_m, Vector2& uv_px,
                                    SparseJacobian& J_uv_x) const {
  const Eigen::Vector4d X = X_map_m.homogeneous();
  const Vector3 xh = pm.P * X;  // eq 14
  if (!(xh(2) > min_depth_m_)) return false;
  const double inv_w = 1.0 / xh(2);
  uv_px = xh.head<2>() * inv_w;
  // A NaN or infinity among the values written makes this sum NaN (v - v: finite values cannot overflow it).
  Vector2 check = uv_px - uv_px;
  J_uv_x.k = pm.count;
  for (int k = 0; k < pm.count; ++k) {
    const Vector3 dxh = k < pm.num_position ? Vector3(pm.dP[k].col(3)) : Vector3(pm.dP[k] * X);
    const Vector2 column = (dxh.head<2>() - uv_px * dxh(2)) * inv_w;
    const int slot = pm.rank[k];
    J_uv_x.cols[slot] = pm.column[k];
    J_uv_x.values[slot][0] = column(0), J_uv_x.values[slot][1] = column(1);
    check += column - column;
  }
  return check(0) + check(1) == 0.0;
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
