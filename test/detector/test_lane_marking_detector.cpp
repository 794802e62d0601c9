// The lane-marking detector on synthetic images (plain OpenCV, no ROS): a painted line is found at its centre
// line, an empty road gives nothing, bad images are refused with an exception, raw images are rectified.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "dkff_localization/detector/lane_marking_detector.h"
#include "dkff_localization/detector/line_fit.h"
#include "synthetic_road.h"

namespace {

using namespace dkff_localization::detector;             // NOLINT: the code under test
using namespace dkff_localization::detector::synthetic;  // NOLINT: the synthetic images

/// For stripes drawn with a constant width in the image: on the road they would widen with depth, which the
/// paint-width tests (camera_height_m > 0) would rightly reject.
DetectorParams imageSpace() {
  DetectorParams p;
  p.camera_height_m = 0.0;
  return p;
}

TEST(LaneMarkingDetector, FindsAPaintedLineWithinAPixelAndHalfADegree) {
  const CameraGeometry cam = pinhole();
  const LaneMarkingDetector det(imageSpace());
  // A lane line from the bottom towards the vanishing point, a stop line, at several widths.
  const std::vector<std::pair<cv::Point2d, cv::Point2d>> truths = {
      {{180.3, 470.0}, {290.7, 250.0}}, {{480.0, 468.2}, {350.1, 252.5}}, {{150.0, 400.4}, {500.0, 392.8}}};
  for (int seed = 1; seed <= 3; ++seed) {
    cv::Mat img = asphalt(seed);
    for (const auto& t : truths) paint(img, t.first, t.second, 6 + 2 * seed);
    const auto lines = det.detect(img, cam);
    for (const auto& t : truths) {
      double drho = 0, dgamma = 0;
      const DetectedLine* l = closest(lines, t.first, t.second, cam, drho, dgamma);
      ASSERT_NE(l, nullptr);
      EXPECT_LT(std::abs(drho), 1.0) << "seed " << seed << " line " << t.first << "-" << t.second;
      EXPECT_LT(std::abs(dgamma), 0.5 * M_PI / 180.0) << "seed " << seed;
      // Endpoints lie near the painted ends (the stripe's caps make them a few px longer at most).
      const cv::Point2d e0(l->endpoints_px[0], l->endpoints_px[1]), e1(l->endpoints_px[2], l->endpoints_px[3]);
      const double d = std::min(cv::norm(e0 - t.first) + cv::norm(e1 - t.second),
                                cv::norm(e0 - t.second) + cv::norm(e1 - t.first));
      EXPECT_LT(d, 20.0);
      // The covariance is a real 2x2: symmetric positive definite with a correlation between rho and gamma.
      EXPECT_DOUBLE_EQ(l->covariance(0, 1), l->covariance(1, 0));
      EXPECT_GT(l->covariance(0, 0), 0.0);
      EXPECT_GT(cv::determinant(l->covariance), 0.0);
      EXPECT_NE(l->covariance(0, 1), 0.0);
    }
    EXPECT_EQ(lines.size(), truths.size()) << "seed " << seed << ": a marking reported twice, or a false line";
  }
}

// A dash whose caps are horizontal (across the lane) while its centre line is oblique, as near dashes beside the
// vehicle look: the runs through each cap are cut short and their centres slide to the cap's corner. They must
// neither bend the fit nor come out as a second, shorter line ("spur"); the ends are the caps' midpoints.
TEST(LaneMarkingDetector, ObliquelyCutDashIsOneLineEndingAtItsCaps) {
  const CameraGeometry cam = pinhole();
  LaneMarkingDetector det;
  const cv::Point2d a(200.0, 440.0), b(330.0, 335.0);  // -39 deg: the column pass's side of the diagonal
  for (double width : {12.0, 20.0}) {
    for (int seed = 1; seed <= 3; ++seed) {
      cv::Mat img = asphalt(seed);
      const double half_cap = 0.5 * width * cv::norm(b - a) / std::abs(b.y - a.y);  // horizontal half extent
      std::vector<cv::Point> quad;
      for (const cv::Point2d& q : {a - cv::Point2d(half_cap, 0), a + cv::Point2d(half_cap, 0),
                                   b + cv::Point2d(half_cap, 0), b - cv::Point2d(half_cap, 0)}) {
        quad.emplace_back(cvRound(q.x * 16), cvRound(q.y * 16));
      }
      cv::fillConvexPoly(img, quad, cv::Scalar(200), cv::LINE_AA, 4);
      cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
      const auto lines = det.detect(img, cam);
      ASSERT_EQ(lines.size(), 1u) << "width " << width << " seed " << seed << ": a spur at a cap, or a miss";
      double drho = 0, dgamma = 0;
      const DetectedLine* l = closest(lines, a, b, cam, drho, dgamma);
      EXPECT_LT(std::abs(drho), 1.0) << "width " << width << " seed " << seed;
      EXPECT_LT(std::abs(dgamma), 0.5 * M_PI / 180.0) << "width " << width << " seed " << seed;
      const cv::Point2d e0(l->endpoints_px[0], l->endpoints_px[1]), e1(l->endpoints_px[2], l->endpoints_px[3]);
      const double end_error = std::max(std::min(cv::norm(e0 - a), cv::norm(e1 - a)),
                                        std::min(cv::norm(e0 - b), cv::norm(e1 - b)));
      EXPECT_LT(end_error, 4.0) << "width " << width << " seed " << seed;
    }
  }
}

// Asphalt lit between a thin dark line (2 px: a crack, a distant shadow's rim) and a shadow: brighter than the
// darkest level within the vertical element on both sides, as a stop line is, but beyond the thin line lies the
// same lit asphalt: no marking. A stop line in the same light is still found. (The both-sides test alone: the
// paint-width test is off, the 6 px stop line at row 268 of this camera would be 1.5 m deep on the road.)
TEST(LaneMarkingDetector, LitAsphaltBesideAThinDarkLineIsNoMarking) {
  const CameraGeometry cam = pinhole();
  DetectorParams params;
  params.camera_height_m = 0.0;
  LaneMarkingDetector det(params);
  for (int seed = 1; seed <= 3; ++seed) {
    cv::Mat img = asphalt(seed);
    cv::Mat shade(img.size(), CV_32F, cv::Scalar(1.0f));
    shade.rowRange(301, 303).setTo(0.45f);   // the thin dark line
    shade.rowRange(311, 480).setTo(0.45f);   // the shadow, 8 rows of lit asphalt below the line
    cv::Mat f;
    img.convertTo(f, CV_32F);
    cv::Mat(f.mul(shade)).convertTo(img, CV_8U);
    EXPECT_TRUE(det.detect(img, cam).empty()) << "seed " << seed;
    paint(img, {150.0, 270.0}, {500.0, 266.0}, 6.0, 170);
    double drho = 0, dgamma = 0;
    const auto lines = det.detect(img, cam);
    EXPECT_EQ(lines.size(), 1u) << "seed " << seed;
    ASSERT_NE(closest(lines, {150.0, 270.0}, {500.0, 266.0}, cam, drho, dgamma), nullptr);
    EXPECT_LT(std::abs(drho), 1.0) << "seed " << seed;
  }
}


// A bright strip with paint's contrast but 4x the widest paint's width (0.3 m) at its rows, as lit asphalt between
// two shadows, is no marking; paint 0.12 and 0.3 m wide there is one. Along the road (row pass: the width is
// lateral, f w / depth px) and across it (column pass: foreshortened, f w height / depth^2 px). Without the
// camera's height the width test is off and the wide strip is found: it is the width test that drops it.
TEST(LaneMarkingDetector, StripFourTimesPaintsWidthIsNoMarking) {
  const CameraGeometry cam = pinhole();
  DetectorParams p;
  p.camera_height_m = 1.4;
  p.camera_pitch_rad = 0.05;
  LaneMarkingDetector det(p);
  p.camera_height_m = 0.0;
  LaneMarkingDetector no_width_test(p);
  struct Case {
    double width_m;
    bool along;  ///< along the road (a lane line, 14-28 m ahead), else across it (a stop line 6 m ahead)
    bool paint;
  };
  for (const Case& c : {Case{0.12, true, true}, Case{0.30, true, true}, Case{1.20, true, false},
                        Case{0.30, false, true}, Case{1.20, false, false}}) {
    for (int seed = 1; seed <= 3; ++seed) {
      cv::Mat img = asphalt(seed);
      cv::Point2d a, b;
      if (c.along) {
        paintOnRoad(img, 1.2 - 0.5 * c.width_m, 1.2 + 0.5 * c.width_m, 14.0, 28.0, 1.4, 0.05, 170, &a, &b);
      } else {
        paintOnRoad(img, -1.5, 1.5, 6.0, 6.0 + c.width_m, 1.4, 0.05, 170);
      }
      cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
      DetectorStats stats;
      const auto lines = det.detect(img, cam, &stats);
      const std::string what = std::string(c.along ? "along" : "across") + " the road, " +
                               std::to_string(c.width_m) + " m wide, seed " + std::to_string(seed);
      EXPECT_FALSE(no_width_test.detect(img, cam).empty()) << what << " without the width test";
      if (c.paint) {
        EXPECT_EQ(lines.size(), 1u) << what;
        EXPECT_EQ(stats.rejected_width, 0) << what;
        if (c.along && lines.size() == 1u) {
          double drho = 0, dgamma = 0;
          ASSERT_NE(closest(lines, a, b, cam, drho, dgamma), nullptr);
          EXPECT_LT(std::abs(drho), 1.0) << what;
        }
      } else {
        EXPECT_TRUE(lines.empty()) << what;
        EXPECT_GE(stats.rejected_width, 1) << what;
      }
    }
  }
}

TEST(LaneMarkingDetector, EmptyRoadGivesNothing) {
  LaneMarkingDetector det;
  for (int seed = 1; seed <= 5; ++seed) {
    cv::Mat img = asphalt(seed, 8.0);
    // A soft shadow across the road: brightness edges are not paint.
    cv::Mat shadow = img.clone();
    cv::rectangle(shadow, cv::Rect(100, 300, 300, 120), cv::Scalar(0), cv::FILLED);
    cv::GaussianBlur(shadow, shadow, cv::Size(0, 0), 4.0);
    cv::addWeighted(img, 0.6, shadow, 0.4, 0.0, img);
    EXPECT_TRUE(det.detect(img, pinhole()).empty()) << "seed " << seed;
  }
  EXPECT_TRUE(det.detect(cv::Mat(kHeight, kWidth, CV_8UC1, cv::Scalar(90)), pinhole()).empty());
}

TEST(LaneMarkingDetector, ColourImagesWork) {
  cv::Mat img = asphalt(4);
  paint(img, {200, 470}, {300, 260}, 8);
  cv::Mat bgr, bgra;
  cv::cvtColor(img, bgr, cv::COLOR_GRAY2BGR);
  cv::cvtColor(img, bgra, cv::COLOR_GRAY2BGRA);
  const LaneMarkingDetector det(imageSpace());
  EXPECT_EQ(det.detect(bgr, pinhole()).size(), 1u);
  EXPECT_EQ(det.detect(bgra, pinhole()).size(), 1u);
}

TEST(LaneMarkingDetector, BadImagesThrowAClearError) {
  LaneMarkingDetector det;
  EXPECT_THROW(det.detect(cv::Mat(), pinhole()), DetectorInputError);
  EXPECT_THROW(det.detect(cv::Mat(kHeight, kWidth, CV_32FC1, cv::Scalar(0.5)), pinhole()), DetectorInputError);
  EXPECT_THROW(det.detect(cv::Mat(kHeight, kWidth, CV_16UC1, cv::Scalar(100)), pinhole()), DetectorInputError);
  EXPECT_THROW(det.detect(cv::Mat(kHeight, kWidth, CV_8UC2, cv::Scalar(100, 100)), pinhole()), DetectorInputError);
  try {
    det.detect(cv::Mat(kHeight, kWidth, CV_32FC1), pinhole());
  } catch (const DetectorInputError& e) {
    EXPECT_NE(std::string(e.what()).find("8-bit"), std::string::npos) << e.what();
  }
  // Tiny images are no error: nothing to find.
  EXPECT_TRUE(det.detect(cv::Mat(2, 2, CV_8UC1, cv::Scalar(0)), pinhole()).empty());
}

TEST(LaneMarkingDetector, InvalidParametersAreRefusedByName) {
  DetectorParams p;
  p.roi_bottom_fraction = 0.3;
  try {
    LaneMarkingDetector det(p);
    FAIL() << "accepted roi_bottom_fraction < roi_top_fraction";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("roi_bottom_fraction"), std::string::npos);
  }
  p = DetectorParams();
  p.min_pixel_stddev_px = 0.0;
  EXPECT_THROW(LaneMarkingDetector{p}, std::invalid_argument);
  p = DetectorParams();
  p.max_marking_width_px = 1;
  EXPECT_THROW(LaneMarkingDetector{p}, std::invalid_argument);
  p = DetectorParams();
  p.max_paint_width_m = 0.05;  // below min_paint_width_m
  try {
    LaneMarkingDetector det(p);
    FAIL() << "accepted max_paint_width_m < min_paint_width_m";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_paint_width_m"), std::string::npos);
  }
  for (auto bad : {+[](DetectorParams& q) { q.camera_height_m = -1.0; },
                   +[](DetectorParams& q) { q.camera_pitch_rad = std::nan(""); },
                   +[](DetectorParams& q) { q.paint_width_factor = 0.5; },
                   +[](DetectorParams& q) { q.paint_width_blur_px = -1.0; }}) {
    p = DetectorParams();
    bad(p);
    EXPECT_THROW(LaneMarkingDetector{p}, std::invalid_argument);
  }
}

TEST(LaneMarkingDetector, RawImagesAreRectifiedBeforeTheFit) {
  // A plumb_bob camera with strong barrel distortion; a line straight in the rectified image is curved in the
  // raw one. The raw image is made by sampling the rectified one at each raw pixel's rectified position.
  CameraGeometry cam = pinhole();
  cam.rectify = true;
  cam.D = (cv::Mat_<double>(1, 5) << -0.30, 0.10, 0.001, -0.001, 0.0);
  cv::Mat rect = asphalt(7, 3.0);
  const cv::Point2d a(40.0, 470.0), b(230.0, 280.0);
  paint(rect, a, b, 9);
  std::vector<cv::Point2f> grid;
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) grid.emplace_back(u, v);
  }
  std::vector<cv::Point2f> undist;
  cv::undistortPoints(grid, undist, cv::Mat(cam.K), cam.D, cv::Mat(cam.R), cv::Mat(cam.P));
  cv::Mat map_x(kHeight, kWidth, CV_32F), map_y(kHeight, kWidth, CV_32F);
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      map_x.at<float>(v, u) = undist[v * kWidth + u].x;
      map_y.at<float>(v, u) = undist[v * kWidth + u].y;
    }
  }
  cv::Mat raw;
  cv::remap(rect, raw, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);

  const LaneMarkingDetector det(imageSpace());
  double drho = 0, dgamma = 0;
  const auto lines = det.detect(raw, cam);
  const DetectedLine* l = closest(lines, a, b, cam, drho, dgamma);
  ASSERT_NE(l, nullptr);
  EXPECT_LT(std::abs(drho), 1.0);
  EXPECT_LT(std::abs(dgamma), 0.5 * M_PI / 180.0);
  // Without rectification the same raw image gives a line outside those bounds (the distortion matters).
  CameraGeometry as_if_rectified = pinhole();
  const auto wrong = det.detect(raw, as_if_rectified);
  double drho_w = 0, dgamma_w = 0;
  ASSERT_NE(closest(wrong, a, b, as_if_rectified, drho_w, dgamma_w), nullptr);
  EXPECT_TRUE(std::abs(drho_w) > 1.0 || std::abs(dgamma_w) > 0.5 * M_PI / 180.0) << drho_w << " " << dgamma_w;
}

TEST(LineFit, HesseCovarianceMatchesMonteCarlo) {
  // Points on a known line with Gaussian lateral noise: the propagated covariance of (rho, gamma) matches the
  // spread of repeated fits (within 20 % on the diagonal, correlation sign and size).
  using dkff_localization::detector::fitLine;
  const cv::Point2d pp(320, 240), dir(0.6, -0.8), origin(150, 450), normal(0.8, 0.6);
  const double sigma = 0.7;
  cv::RNG rng(3);
  std::vector<double> rhos, gammas;
  cv::Matx22d predicted;
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<cv::Point2d> pts;
    for (int i = 0; i < 60; ++i) pts.push_back(origin + 4.0 * i * dir + rng.gaussian(sigma) * normal);
    const auto f = fitLine(pts, 0, static_cast<int>(pts.size()));
    double rho, gamma;
    hesseFromPoints(f.at(f.t_min), f.at(f.t_max), pp, rho, gamma);
    rhos.push_back(rho);
    gammas.push_back(gamma);
    if (trial == 0) predicted = dkff_localization::detector::hesseCovariance(f, f.t_min, f.t_max, sigma, pp);
  }
  double mr = 0, mg = 0;
  for (std::size_t i = 0; i < rhos.size(); ++i) {
    mr += rhos[i];
    mg += gammas[i];
  }
  mr /= rhos.size();
  mg /= gammas.size();
  double crr = 0, cgg = 0, crg = 0;
  for (std::size_t i = 0; i < rhos.size(); ++i) {
    crr += (rhos[i] - mr) * (rhos[i] - mr);
    cgg += (gammas[i] - mg) * (gammas[i] - mg);
    crg += (rhos[i] - mr) * (gammas[i] - mg);
  }
  crr /= rhos.size() - 1;
  cgg /= rhos.size() - 1;
  crg /= rhos.size() - 1;
  EXPECT_NEAR(predicted(0, 0) / crr, 1.0, 0.2);
  EXPECT_NEAR(predicted(1, 1) / cgg, 1.0, 0.2);
  const double corr_pred = predicted(0, 1) / std::sqrt(predicted(0, 0) * predicted(1, 1));
  const double corr_mc = crg / std::sqrt(crr * cgg);
  EXPECT_NEAR(corr_pred, corr_mc, 0.1);
  EXPECT_GT(std::abs(corr_mc), 0.3);  // the test line is far from the principal point: strongly correlated
}

}  // namespace
