#include "dkff_localization/core/measurements/polyline_segment.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "dkff_localization/core/measurements/vehicle_pose.h"

namespace dkff_localization {
namespace core {
namespace {

// Pixel of a point known to lie in front of the camera (after clipping, depth >= min depth > 0).
Vector2 pixel(const ProjectionMatrix& pm, const Vector3& X_map_m) {
  const Vector3 xh = pm.P * X_map_m.homogeneous();
  return xh.head<2>() / xh(2);
}

// Shrinks [t0, t1] to where the affine function g(t) = ga + t (gb - ga) is >= 0 (one Liang-Barsky step).
bool keepNonNegative(double ga, double gb, double& t0, double& t1) {
  if (!std::isfinite(ga) || !std::isfinite(gb) || (ga < 0.0 && gb < 0.0)) return false;
  if (ga < 0.0) t0 = std::max(t0, ga / (ga - gb));
  if (gb < 0.0) t1 = std::min(t1, ga / (ga - gb));
  return t0 < t1;
}

// Clips the parameter range [t0, t1] of a + t (b - a) to the viewing frustum: depth >= min depth and, when
// the image size is known, 0 <= u <= width and 0 <= v <= height. Every bound is affine in the homogeneous
// pixel (u w, v w, w) = P [X; 1], hence affine in t, so this is one Liang-Barsky pass.
bool clipToFrustum(const ProjectionMatrix& pm, const CameraProjection& camera, const Vector3& a,
                   const Vector3& b, double& t0, double& t1) {
  const Vector3 ha = pm.P * a.homogeneous(), hb = pm.P * b.homogeneous();
  const PinholeIntrinsics& k = camera.intrinsics();
  Eigen::Matrix<double, 5, 2> g;  // bound values at a (column 0) and b (column 1); feasible when >= 0
  int bounds = 0;
  g.row(bounds++) << ha(2) - camera.min_depth_m(), hb(2) - camera.min_depth_m();
  if (k.width > 0) {
    g.row(bounds++) << ha(0), hb(0);
    g.row(bounds++) << k.width * ha(2) - ha(0), k.width * hb(2) - hb(0);
  }
  if (k.height > 0) {
    g.row(bounds++) << ha(1), hb(1);
    g.row(bounds++) << k.height * ha(2) - ha(1), k.height * hb(2) - hb(1);
  }
  t0 = 0.0, t1 = 1.0;
  for (int i = 0; i < bounds; ++i) {
    if (!keepNonNegative(g(i, 0), g(i, 1), t0, t1)) return false;
  }
  return true;
}

struct DetectedSegment {
  Vector2 start, direction, normal;  // direction and normal are unit vectors
  double length_px = 0.0;
};

bool detectedSegment(const std::array<double, 4>& e, DetectedSegment& d) {
  for (double v : e) {
    if (!std::isfinite(v)) return false;
  }
  d.start = Vector2(e[0], e[1]);
  const Vector2 delta = Vector2(e[2], e[3]) - d.start;
  d.length_px = delta.norm();
  if (!(d.length_px > 1e-6)) return false;  // all zero (unknown) or degenerate
  d.direction = delta / d.length_px;
  d.normal = Vector2(-d.direction(1), d.direction(0));
  return true;
}

std::optional<PolylineSegment> underDetection(const std::vector<Vector3>& polyline,
                                              const CameraProjection& camera, const ProjectionMatrix& pm,
                                              const DetectedSegment& det, double max_offset_px) {
  std::optional<PolylineSegment> best;
  double best_overlap = 0.0, best_offset = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < polyline.size(); ++i) {
    Vector3 a = polyline[i], b = polyline[i + 1];
    if (!a.allFinite() || !b.allFinite() || !camera.clipToFront(pm, a, b)) continue;
    // The projection is a straight image segment pa + t (pb - pa); keep the part within the lateral band
    // |offset| <= max_offset_px of the detected line and inside its extent 0 <= s <= length.
    const Vector2 pa = pixel(pm, a), pb = pixel(pm, b);
    const double sa = det.direction.dot(pa - det.start), sb = det.direction.dot(pb - det.start);
    const double oa = det.normal.dot(pa - det.start), ob = det.normal.dot(pb - det.start);
    double t0 = 0.0, t1 = 1.0;
    if (!keepNonNegative(max_offset_px - oa, max_offset_px - ob, t0, t1) ||
        !keepNonNegative(max_offset_px + oa, max_offset_px + ob, t0, t1) ||
        !keepNonNegative(sa, sb, t0, t1) ||
        !keepNonNegative(det.length_px - sa, det.length_px - sb, t0, t1)) {
      continue;
    }
    const double overlap = std::abs(sb - sa) * (t1 - t0);
    if (!(overlap > 0.0)) continue;
    // Mean distance from the detected line over the kept part, the tie-break between equal overlaps.
    const double offset = 0.5 * (std::abs(oa + t0 * (ob - oa)) + std::abs(oa + t1 * (ob - oa)));
    const double tie = 1e-9 * det.length_px;
    if (overlap > best_overlap + tie || (overlap > best_overlap - tie && offset < best_offset)) {
      best_overlap = overlap, best_offset = offset;
      best = PolylineSegment{polyline[i], polyline[i + 1], int(i)};
    }
  }
  return best;
}

std::optional<PolylineSegment> nearestInView(const std::vector<Vector3>& polyline,
                                             const CameraProjection& camera, const ProjectionMatrix& pm) {
  std::optional<PolylineSegment> best;
  double best_distance = std::numeric_limits<double>::infinity();
  const Vector3& c = pm.camera_center_map_m;
  for (size_t i = 0; i + 1 < polyline.size(); ++i) {
    const Vector3 &a = polyline[i], &b = polyline[i + 1];
    double t0, t1;
    if (!a.allFinite() || !b.allFinite() || !clipToFrustum(pm, camera, a, b, t0, t1)) continue;
    // Closest point to the optical centre on the visible part a + t (b - a), t in [t0, t1].
    const Vector3 ab = b - a;
    const double ab2 = ab.squaredNorm();
    const double t = ab2 > 0.0 ? std::clamp((c - a).dot(ab) / ab2, t0, t1) : t0;
    const double distance = (a + t * ab - c).norm();
    if (distance < best_distance) {
      best_distance = distance;
      best = PolylineSegment{a, b, int(i)};
    }
  }
  return best;
}

}  // namespace

std::optional<PolylineSegment> selectPolylineSegment(const std::vector<Vector3>& polyline_map_m,
                                                     const CameraProjection& camera, const Vector& x,
                                                     const StateIndex& idx,
                                                     const std::array<double, 4>& endpoints_px,
                                                     double max_offset_px) {
  if (!camera.valid() || !isUsableState(x, idx) || polyline_map_m.size() < 2 || !(max_offset_px > 0.0)) {
    return std::nullopt;
  }
  const ProjectionMatrix& pm = camera.cachedProjection(x, idx);
  DetectedSegment det;
  if (detectedSegment(endpoints_px, det))
    return underDetection(polyline_map_m, camera, pm, det, max_offset_px);
  return nearestInView(polyline_map_m, camera, pm);
}

}  // namespace core
}  // namespace dkff_localization
