// The detector's tests of paint's profile against lit asphalt that looks like paint in one row: the width on the
// road stays the same along a marking (a wedge narrows), a vehicle above a thin contact shadow is no asphalt, and
// the camera's height and pitch come from its pose over the road.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <string>

#include "dkff_localization/detector/lane_marking_detector.h"
#include "dkff_localization/detector/paint_width.h"
#include "synthetic_road.h"

namespace {

using namespace dkff_localization::detector;             // NOLINT: the code under test
using namespace dkff_localization::detector::synthetic;  // NOLINT: the synthetic images

constexpr double kCamHeight = 1.4, kPitch = 0.05;

// A wedge of paint's brightness on the road, 0.3 m wide at 8 m narrowing to nothing at 14 m (lit asphalt between
// a vehicle's side and a shadow's edge that converge, the tip of an end cap): its mean width is paint's, so the
// width band passes it, but its width changes along it. A 0.15 m stripe in the same place is found. With the
// change test off (a huge max_width_change) the wedge is found: it is that test which drops it.
TEST(PaintProfile, WedgeOfPaintsWidthIsNoMarking) {
  const auto cam = pinhole();
  DetectorParams p;
  p.camera_height_m = kCamHeight;
  p.camera_pitch_rad = kPitch;
  const LaneMarkingDetector det(p);
  p.max_width_change = 1e6;
  const LaneMarkingDetector no_change_test(p);
  for (int seed = 1; seed <= 3; ++seed) {
    for (const bool wedge : {true, false}) {
      cv::Mat img = asphalt(seed);
      if (wedge) {
        fillOnRoad(img, {{0.85, 8.0}, {1.15, 8.0}, {1.0, 14.0}}, kCamHeight, kPitch, 170);
      } else {
        paintOnRoad(img, 0.925, 1.075, 8.0, 14.0, kCamHeight, kPitch, 170);
      }
      cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
      DetectorStats stats;
      const auto lines = det.detect(img, cam, &stats);
      const std::string what = std::string(wedge ? "wedge" : "stripe") + ", seed " + std::to_string(seed);
      if (wedge) {
        EXPECT_TRUE(lines.empty()) << what;
        EXPECT_GE(stats.rejected_width_change, 1) << what;
        EXPECT_FALSE(no_change_test.detect(img, cam).empty()) << what << " without the change test";
      } else {
        EXPECT_EQ(lines.size(), 1u) << what;
        EXPECT_EQ(stats.rejected_width_change, 0) << what;
      }
    }
  }
}

// Lit asphalt under a vehicle's rear: the body (bright), its contact shadow (5 rows, dark), 5 rows of lit asphalt,
// the vehicle's shadow below. Against the contact shadow and the shadow the strip has paint's contrast, but above
// the contact shadow is the vehicle, as bright as the strip: no marking. A stop line below a thin dark line with
// asphalt beyond it, in the same light, is found. (Width tests off: this is the both-sides test alone.)
TEST(PaintProfile, LitStripUnderAVehicleIsNoMarking) {
  const auto cam = pinhole();
  DetectorParams p;
  p.camera_height_m = 0.0;
  const LaneMarkingDetector det(p);
  for (int seed = 1; seed <= 3; ++seed) {
    for (const bool vehicle : {true, false}) {
      cv::Mat img = asphalt(seed);
      cv::Mat f;
      img.convertTo(f, CV_32F);
      f.rowRange(285, 290).colRange(150, 490) *= 0.3;  // contact shadow
      f.rowRange(295, 480).colRange(150, 490) *= 0.45;  // the vehicle's shadow
      if (vehicle) {
        f.rowRange(200, 285).colRange(150, 490).setTo(120.0f);  // the body
      } else {
        cv::Mat line = f.rowRange(290, 295).colRange(160, 480);
        line = line * 0.0 + 170.0;  // paint
      }
      f.convertTo(img, CV_8U);
      cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
      const auto lines = det.detect(img, cam);
      const std::string what = std::string(vehicle ? "strip under a vehicle" : "stop line") + ", seed " +
                               std::to_string(seed);
      EXPECT_EQ(lines.size(), vehicle ? 0u : 1u) << what;
    }
  }
}

/// base_link <- camera_optical of a camera at `t` with roll, pitch (down > 0) and yaw of its body-like frame (x
/// forward), as the simulator mounts it: R = Rz(yaw) Ry(pitch) Rx(roll), then the optical axes (z forward,
/// x right, y down) in that frame.
cv::Matx33d opticalInBase(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll), sr = std::sin(roll), cp = std::cos(pitch), sp = std::sin(pitch);
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  const cv::Matx33d Rz(cy, -sy, 0, sy, cy, 0, 0, 0, 1), Ry(cp, 0, sp, 0, 1, 0, -sp, 0, cp),
      Rx(1, 0, 0, 0, cr, -sr, 0, sr, cr);
  const cv::Matx33d body_optical(0, 0, 1, -1, 0, 0, 0, -1, 0);  // columns: optical x, y, z in the body frame
  return Rz * Ry * Rx * body_optical;
}

TEST(PaintProfile, CameraMountFromItsPoseOverTheRoad) {
  double h = 0, pitch = 0, roll = 0;
  ASSERT_TRUE(cameraMountFromPose(opticalInBase(0.0, 0.05, 0.0), cv::Vec3d(1.5, 0.0, 1.4), h, pitch, roll));
  EXPECT_NEAR(h, 1.4, 1e-12);
  EXPECT_NEAR(pitch, 0.05, 1e-12);
  EXPECT_NEAR(roll, 0.0, 1e-12);
  // Yaw does not change the pitch; a roll is reported apart; looking up is a negative pitch.
  ASSERT_TRUE(cameraMountFromPose(opticalInBase(0.03, 0.12, 0.4), cv::Vec3d(0.0, 0.3, 2.1), h, pitch, roll));
  EXPECT_NEAR(h, 2.1, 1e-12);
  EXPECT_NEAR(pitch, 0.12, 1e-9);
  EXPECT_NEAR(std::abs(roll), 0.03, 1e-9);
  ASSERT_TRUE(cameraMountFromPose(opticalInBase(0.0, -0.1, 0.0), cv::Vec3d(0.0, 0.0, 1.0), h, pitch, roll));
  EXPECT_NEAR(pitch, -0.1, 1e-12);
  // Not above the road, or looking straight down: unusable.
  EXPECT_FALSE(cameraMountFromPose(opticalInBase(0.0, 0.05, 0.0), cv::Vec3d(0.0, 0.0, -0.2), h, pitch, roll));
  EXPECT_FALSE(cameraMountFromPose(opticalInBase(0.0, 1.55, 0.0), cv::Vec3d(0.0, 0.0, 1.4), h, pitch, roll));
}

}  // namespace
