#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "camera_fixture.h"
#include "dkff_localization/core/measurements/camera_line.h"
#include "dkff_localization/core/measurements/polyline_segment.h"

using namespace dkff_localization::core;
using namespace dkff_test;

namespace {

// The vehicle somewhere in the map, heading 2 rad, on a 3 % climb.
Vector vehicleState(const StateIndex& idx) {
  Vector x = Vector::Zero(idx.size);
  x(idx.x) = 120.0, x(idx.y) = -40.0, x(idx.yaw) = 2.0;
  if (StateIndex::has(idx.z)) x(idx.z) = 3.0, x(idx.alpha) = 0.03;
  return x;
}

// A lane marking 3 m to the left on the road surface, vertices at these distances [m] along base x.
std::vector<Vector3> marking(const Vector& x, const StateIndex& idx, const std::vector<double>& along_m) {
  const Isometry3 map_T_base = VehiclePose::fromState(x, idx).mapTBase();
  std::vector<Vector3> points;
  for (double s : along_m) points.push_back(map_T_base * Vector3(s, 3.0, 0.0));
  return points;
}

// Pixel of P [X; 1] without any depth check (a point behind the camera lands mirrored in the image).
Vector2 rawPixel(const CameraProjection& cam, const Vector& x, const StateIndex& idx, const Vector3& X) {
  const Vector3 xh = cam.projection(x, idx).P * X.homogeneous();
  return xh.head<2>() / xh(2);
}

std::array<double, 4> endpoints(const Vector2& a, const Vector2& b) { return {a(0), a(1), b(0), b(1)}; }

const std::vector<double> kVertices = {-10, -5, 0, 3, 8, 13, 18, 22, 35};
const std::array<double, 4> kNoEndpoints = {0, 0, 0, 0};

}  // namespace

TEST(PolylineSegment, PicksTheSegmentUnderTheDetectedEndpoints) {
  for (const StateIndex& idx : {StateIndex::filter3d(), StateIndex::filter2d()}) {
    const auto cam = testCamera();
    const Vector x = vehicleState(idx);
    const auto line = marking(x, idx, kVertices);
    const Isometry3 map_T_base = VehiclePose::fromState(x, idx).mapTBase();
    const Vector2 a = rawPixel(*cam, x, idx, map_T_base * Vector3(14, 3, 0));
    const Vector2 b = rawPixel(*cam, x, idx, map_T_base * Vector3(17, 3, 0));
    for (const auto& e : {endpoints(a, b), endpoints(b, a)}) {
      const auto chosen = selectPolylineSegment(line, *cam, x, idx, e);
      ASSERT_TRUE(chosen.has_value());
      EXPECT_EQ(chosen->index, 5);  // vertices at 13 m and 18 m
      EXPECT_TRUE(chosen->a_map_m.isApprox(line[5]));
      EXPECT_TRUE(chosen->b_map_m.isApprox(line[6]));
    }
  }
}

TEST(PolylineSegment, DetectionSpanningTwoSegmentsPicksTheLargerImageOverlap) {
  const StateIndex idx = StateIndex::filter3d();
  const auto cam = testCamera();
  const Vector x = vehicleState(idx);
  const auto line = marking(x, idx, kVertices);
  const Isometry3 map_T_base = VehiclePose::fromState(x, idx).mapTBase();
  const auto pixel_at = [&](double s) { return rawPixel(*cam, x, idx, map_T_base * Vector3(s, 3, 0)); };
  const Vector2 a = pixel_at(16.5), vertex = pixel_at(18), b = pixel_at(22);
  const int expected = (vertex - a).norm() > (b - vertex).norm() ? 5 : 6;
  const auto chosen = selectPolylineSegment(line, *cam, x, idx, endpoints(a, b));
  ASSERT_TRUE(chosen.has_value());
  EXPECT_EQ(chosen->index, expected);
}

TEST(PolylineSegment, WithoutEndpointsPicksTheNearestSegmentInView) {
  const StateIndex idx = StateIndex::filter3d();
  const Vector x = vehicleState(idx);
  const auto line = marking(x, idx, kVertices);
  // Camera depth = s - 1.5. With the image size known the segment 0..3 m is below/left of the image
  // (3 m to the left needs depth > 4.7 m at fx = 1000, cx = 640), so 3..8 m is the nearest in view.
  const auto chosen = selectPolylineSegment(line, *testCamera(), x, idx, kNoEndpoints);
  ASSERT_TRUE(chosen.has_value());
  EXPECT_EQ(chosen->index, 3);
  // Without an image size, anything in front counts: the segment crossing the camera plane, clipped.
  PinholeIntrinsics unbounded = testIntrinsics();
  unbounded.width = unbounded.height = 0;
  const CameraProjection unbounded_cam(unbounded, forwardCamera());
  const auto nearest = selectPolylineSegment(line, unbounded_cam, x, idx, kNoEndpoints);
  ASSERT_TRUE(nearest.has_value());
  EXPECT_EQ(nearest->index, 2);
}

TEST(PolylineSegment, NeverASegmentBehindTheCamera) {
  const StateIndex idx = StateIndex::filter3d();
  const auto cam = testCamera();
  const Vector x = vehicleState(idx);
  const auto behind = marking(x, idx, {-30, -20, -10, 0});
  EXPECT_FALSE(selectPolylineSegment(behind, *cam, x, idx, kNoEndpoints).has_value());
  // A detection exactly where the mirrored (behind-camera) projection of a segment falls.
  const Vector2 a = rawPixel(*cam, x, idx, behind[1]), b = rawPixel(*cam, x, idx, behind[2]);
  EXPECT_FALSE(selectPolylineSegment(behind, *cam, x, idx, endpoints(a, b)).has_value());
}

TEST(PolylineSegment, DetectionAwayFromThePolylineSelectsNothing) {
  const StateIndex idx = StateIndex::filter2d();
  const auto cam = testCamera();
  const Vector x = vehicleState(idx);
  const auto line = marking(x, idx, kVertices);
  // The marking is on the left half of the image; a detection on the far right does not overlap it.
  EXPECT_FALSE(selectPolylineSegment(line, *cam, x, idx, {1200, 100, 1250, 700}).has_value());
}

TEST(PolylineSegment, BadInputSelectsNothingOrFallsBackToNearest) {
  const StateIndex idx = StateIndex::filter3d();
  const auto cam = testCamera();
  const Vector x = vehicleState(idx);
  const auto line = marking(x, idx, kVertices);
  EXPECT_FALSE(selectPolylineSegment({line[4]}, *cam, x, idx, kNoEndpoints).has_value());
  EXPECT_FALSE(selectPolylineSegment(line, *cam, Vector::Zero(3), idx, kNoEndpoints).has_value());
  // Non-finite endpoints are treated as unknown.
  const auto chosen = selectPolylineSegment(line, *cam, x, idx, {std::nan(""), 0, 1, 1});
  ASSERT_TRUE(chosen.has_value());
  EXPECT_EQ(chosen->index, 3);
  // A polyline vertex that is not finite only removes its two segments.
  auto broken = line;
  broken[4] = Vector3(std::nan(""), 0, 0);
  const auto skipped = selectPolylineSegment(broken, *cam, x, idx, kNoEndpoints);
  ASSERT_TRUE(skipped.has_value());
  EXPECT_EQ(skipped->index, 5);
}

TEST(PolylineSegment, ToleratesAPriorOffsetUpToTheBand) {
  const StateIndex idx = StateIndex::filter3d();
  const auto cam = testCamera();
  const Vector x = vehicleState(idx);
  const auto line = marking(x, idx, kVertices);
  const Isometry3 map_T_base = VehiclePose::fromState(x, idx).mapTBase();
  const Vector2 a = rawPixel(*cam, x, idx, map_T_base * Vector3(9, 3, 0));
  const Vector2 b = rawPixel(*cam, x, idx, map_T_base * Vector3(12, 3, 0));
  const Vector2 normal = Vector2(a(1) - b(1), b(0) - a(0)).normalized();
  const auto shifted = [&](double px) { return endpoints(a + px * normal, b + px * normal); };
  const auto near = selectPolylineSegment(line, *cam, x, idx, shifted(40.0));
  ASSERT_TRUE(near.has_value());
  EXPECT_EQ(near->index, 4);
  EXPECT_FALSE(selectPolylineSegment(line, *cam, x, idx, shifted(40.0), 30.0).has_value());
}

// The converters choose segments and rank candidates at the fused estimate, whose state is the vehicle's
// followed by the online time offsets and calibrations (13 + 1 + 1 + 1 + 3 = 19 entries for a 3D filter
// with a GPS time offset, odometry scale, gyro bias and GPS bias). A size bound in the models once dropped
// every lane line of such a configuration without a count.
TEST(PolylineSegment, AugmentedStatesOfAnySizeGiveTheSameSegmentAndLine) {
  const auto cam = testCamera();
  const StateIndex base = StateIndex::filter3d();
  const Vector x = vehicleState(base);
  const auto line = marking(x, base, kVertices);
  const Isometry3 map_T_base = VehiclePose::fromState(x, base).mapTBase();
  const auto e = endpoints(rawPixel(*cam, x, base, map_T_base * Vector3(14, 3, 0)),
                           rawPixel(*cam, x, base, map_T_base * Vector3(17, 3, 0)));
  const auto expected = selectPolylineSegment(line, *cam, x, base, e);
  ASSERT_TRUE(expected.has_value());
  Vector h0;
  Matrix H0;
  ASSERT_TRUE(CameraLine(cam, expected->a_map_m, expected->b_map_m).evaluate(x, base, h0, H0));
  for (int extra : {6, 30, 60}) {
    StateIndex idx = base;
    idx.size = base.size + extra;
    Vector xa = Vector::Constant(idx.size, 0.01);
    xa.head(base.size) = x;
    const auto chosen = selectPolylineSegment(line, *cam, xa, idx, e);
    ASSERT_TRUE(chosen.has_value()) << idx.size << " states";
    EXPECT_EQ(chosen->index, expected->index);
    Vector h;
    Matrix H;
    ASSERT_TRUE(CameraLine(cam, chosen->a_map_m, chosen->b_map_m).evaluate(xa, idx, h, H)) << idx.size;
    EXPECT_TRUE(h.isApprox(h0));
    ASSERT_EQ(H.cols(), idx.size);
    EXPECT_TRUE(H.leftCols(base.size).isApprox(H0));
    EXPECT_TRUE(H.rightCols(extra).isZero());
  }
}
