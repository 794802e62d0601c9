// The lane-marking detector on synthetic images (plain OpenCV, no ROS): a painted line is found at its centre
// line, an empty road gives nothing, bad images are refused with an exception, raw images are rectified.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "dkff_localization/detector/lane_marking_detector.h"
#include "dkff_localization/detector/line_fit.h"

using dkff_localization::detector::CameraGeometry;
using dkff_localization::detector::DetectedLine;
using dkff_localization::detector::DetectorInputError;
using dkff_localization::detector::DetectorParams;
using dkff_localization::detector::hesseFromPoints;
using dkff_localization::detector::LaneMarkingDetector;

namespace {

constexpr int kWidth = 640, kHeight = 480;

CameraGeometry pinhole() {
  CameraGeometry cam;
  cam.K = cv::Matx33d(500, 0, 320.5, 0, 500, 240.5, 0, 0, 1);
  cam.P = cv::Matx34d(500, 0, 320.5, 0, 0, 500, 240.5, 0, 0, 0, 1, 0);
  return cam;
}

/// Textured asphalt: a grey level with a left-right brightness ramp and Gaussian noise (seeded).
cv::Mat asphalt(int seed, double noise = 6.0) {
  cv::Mat img(kHeight, kWidth, CV_32F);
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) img.at<float>(v, u) = 70.0f + 30.0f * u / kWidth;
  }
  cv::Mat n(kHeight, kWidth, CV_32F);
  cv::RNG rng(seed);
  rng.fill(n, cv::RNG::NORMAL, 0.0, noise);
  cv::Mat out;
  cv::Mat(img + n).convertTo(out, CV_8U);
  return out;
}

/// A painted stripe of `width_px` between a and b, anti-aliased (sub-pixel via 16x shift).
void paint(cv::Mat& img, cv::Point2d a, cv::Point2d b, double width_px, int grey = 200) {
  cv::Mat layer = cv::Mat::zeros(img.size(), CV_8U);
  const int s = 16;
  cv::line(layer, cv::Point(cvRound(a.x * s), cvRound(a.y * s)), cv::Point(cvRound(b.x * s), cvRound(b.y * s)),
           cv::Scalar(255), cvRound(width_px), cv::LINE_AA, 4);
  cv::Mat f, alpha;
  img.convertTo(f, CV_32F);
  layer.convertTo(alpha, CV_32F, 1.0 / 255.0);
  f = f.mul(1.0 - alpha) + grey * alpha;
  f.convertTo(img, CV_8U);
}

/// The detection closest in (rho, gamma) to the line through a and b; nullptr when there is none.
const DetectedLine* closest(const std::vector<DetectedLine>& lines, cv::Point2d a, cv::Point2d b,
                            const CameraGeometry& cam, double& drho, double& dgamma) {
  double rho, gamma;
  hesseFromPoints(a, b, cv::Point2d(cam.P(0, 2), cam.P(1, 2)), rho, gamma);
  const DetectedLine* best = nullptr;
  double best_cost = 1e300;
  for (const auto& l : lines) {
    double dg = std::remainder(l.gamma_rad - gamma, 2 * M_PI);
    const double cost = std::abs(l.rho_px - rho) + 100.0 * std::abs(dg);
    if (cost < best_cost) {
      best_cost = cost;
      best = &l;
      drho = l.rho_px - rho;
      dgamma = dg;
    }
  }
  return best;
}

TEST(LaneMarkingDetector, FindsAPaintedLineWithinAPixelAndHalfADegree) {
  const CameraGeometry cam = pinhole();
  LaneMarkingDetector det;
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
// same lit asphalt: no marking. A stop line in the same light is still found.
TEST(LaneMarkingDetector, LitAsphaltBesideAThinDarkLineIsNoMarking) {
  const CameraGeometry cam = pinhole();
  LaneMarkingDetector det;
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
  LaneMarkingDetector det;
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

  LaneMarkingDetector det;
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
