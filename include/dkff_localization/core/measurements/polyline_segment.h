// Which segment of a lane-marking polyline a detected image line segment belongs to (docs/MODEL.md, camera lines).
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "dkff_localization/core/measurements/camera_projection.h"

namespace dkff_localization {
namespace core {

struct PolylineSegment {
  Vector3 a_map_m;  ///< first vertex of the chosen segment (unclipped map point)
  Vector3 b_map_m;  ///< second vertex
  int index = -1;   ///< segment index: vertices index and index + 1 of the polyline
};

/// Chooses the polyline segment to build a CameraLine from, at state x:
/// - with detected endpoints_px = (u0, v0, u1, v1) (not all zero): the segment whose projection (clipped to
///   the front of the camera) overlaps the detected segment the most, overlap measured along the detected
///   segment over the part of the projection within max_offset_px [px] of the detected line (the prior's
///   uncertainty; the gate decides later whether the line matches); ties go to the smaller mean distance;
/// - without endpoints (all zero, or degenerate/non-finite): the segment in view (in front of the camera and,
///   when the image size is known, inside the image) nearest the optical centre.
/// Never a segment entirely behind the camera. nullopt when no segment qualifies.
std::optional<PolylineSegment> selectPolylineSegment(const std::vector<Vector3>& polyline_map_m,
                                                     const CameraProjection& camera, const Vector& x,
                                                     const StateIndex& idx,
                                                     const std::array<double, 4>& endpoints_px,
                                                     double max_offset_px = 100.0);

}  // namespace core
}  // namespace dkff_localization
