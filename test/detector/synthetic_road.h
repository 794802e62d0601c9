// Synthetic road images for the detector's gtests: a pinhole camera, textured asphalt, painted stripes in the
// image and rectangles on a flat road seen by a pitched camera.
#pragma once

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <vector>

#include "dkff_localization/detector/lane_marking_detector.h"
#include "dkff_localization/detector/line_fit.h"

namespace dkff_localization {
namespace detector {
namespace synthetic {

inline constexpr int kWidth = 640, kHeight = 480;

inline CameraGeometry pinhole() {
  CameraGeometry cam;
  cam.K = cv::Matx33d(500, 0, 320.5, 0, 500, 240.5, 0, 0, 1);
  cam.P = cv::Matx34d(500, 0, 320.5, 0, 0, 500, 240.5, 0, 0, 0, 1, 0);
  return cam;
}

/// Textured asphalt: a grey level with a left-right brightness ramp and Gaussian noise (seeded).
inline cv::Mat asphalt(int seed, double noise = 6.0) {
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
inline void paint(cv::Mat& img, cv::Point2d a, cv::Point2d b, double width_px, int grey = 200) {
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
inline const DetectedLine* closest(const std::vector<DetectedLine>& lines, cv::Point2d a, cv::Point2d b,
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

/// A point of a flat road (x lateral, z forward, [m]) in the image of pinhole() `height` above the road and
/// pitched down by `pitch`.
inline cv::Point2d roadToImage(double x, double z, double height, double pitch) {
  const CameraGeometry cam = pinhole();
  const double y = height * std::cos(pitch) - z * std::sin(pitch);  // level frame -> camera frame (y down)
  const double zc = height * std::sin(pitch) + z * std::cos(pitch);
  return cv::Point2d(cam.P(0, 2) + cam.P(0, 0) * x / zc, cam.P(1, 2) + cam.P(1, 1) * y / zc);
}

/// A polygon on the road (points (x, z) [m]) filled into the image, anti-aliased.
inline void fillOnRoad(cv::Mat& img, const std::vector<cv::Point2d>& road, double height, double pitch, int grey) {
  std::vector<cv::Point> poly;
  for (const auto& r : road) {
    const cv::Point2d q = roadToImage(r.x, r.y, height, pitch);
    poly.emplace_back(cvRound(q.x * 16), cvRound(q.y * 16));
  }
  cv::fillConvexPoly(img, poly, cv::Scalar(grey), cv::LINE_AA, 4);
}

/// A rectangle on the road, x in [x0, x1], z in [z0, z1] (a pinhole maps it to a quadrilateral); the image
/// midpoints of its near and far edges.
inline void paintOnRoad(cv::Mat& img, double x0, double x1, double z0, double z1, double height, double pitch,
                        int grey, cv::Point2d* near_mid = nullptr, cv::Point2d* far_mid = nullptr) {
  fillOnRoad(img, {{x0, z0}, {x1, z0}, {x1, z1}, {x0, z1}}, height, pitch, grey);
  if (near_mid) *near_mid = 0.5 * (roadToImage(x0, z0, height, pitch) + roadToImage(x1, z0, height, pitch));
  if (far_mid) *far_mid = 0.5 * (roadToImage(x0, z1, height, pitch) + roadToImage(x1, z1, height, pitch));
}

}  // namespace synthetic
}  // namespace detector
}  // namespace dkff_localization
