#include "dkff_localization/ros/camera_rectification.h"

#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <vector>

namespace dkff_localization {

namespace {

/// The rectified pixel of a raw one. OpenCV's iterative undistortion run to convergence: image_geometry's
/// rectifyPoint stops after 5 iterations, which leaves ~0.05 px in the corners of a strongly distorted lens.
cv::Point2d rectify(const image_geometry::PinholeCameraModel& m, const cv::Point2d& raw) {
  const std::vector<cv::Point2d> in{raw};
  std::vector<cv::Point2d> out;
  cv::undistortPoints(in, out, m.fullIntrinsicMatrix(), m.distortionCoeffs(), m.rotationMatrix(),
                      m.projectionMatrix(), cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  return out[0];
}

/// Hesse form of the line through a and b about pp, with the normal's sign following `ref` when given.
void hesse(const cv::Point2d& a, const cv::Point2d& b, const cv::Point2d& pp, const cv::Point2d* ref, double& rho,
           double& gamma) {
  cv::Point2d d = b - a;
  d *= 1.0 / std::hypot(d.x, d.y);
  cv::Point2d n(-d.y, d.x);
  rho = n.dot(a - pp);
  if ((ref && n.dot(*ref) < 0.0) || (!ref && rho < 0.0)) {
    n = -n;
    rho = -rho;
  }
  gamma = std::atan2(n.y, n.x);
}

/// Where the raw line (rho, gamma about pp) crosses the image border: its chord, for lines without endpoints.
bool chordInImage(double rho, double gamma, const cv::Point2d& pp, double width, double height, cv::Point2d& a,
                  cv::Point2d& b) {
  const cv::Point2d n(std::cos(gamma), std::sin(gamma)), d(-n.y, n.x);
  const cv::Point2d foot = pp + rho * n;
  double t_lo = -1e9, t_hi = 1e9;
  const std::array<double, 2> lo{0.0, 0.0}, hi{width - 1.0, height - 1.0};
  const std::array<double, 2> f{foot.x, foot.y}, dd{d.x, d.y};
  for (int k = 0; k < 2; ++k) {
    if (std::abs(dd[k]) < 1e-12) {
      if (f[k] < lo[k] || f[k] > hi[k]) return false;
      continue;
    }
    double t0 = (lo[k] - f[k]) / dd[k], t1 = (hi[k] - f[k]) / dd[k];
    if (t0 > t1) std::swap(t0, t1);
    t_lo = std::max(t_lo, t0);
    t_hi = std::min(t_hi, t1);
  }
  if (!(t_hi - t_lo > 2.0)) return false;
  a = foot + t_lo * d;
  b = foot + t_hi * d;
  return true;
}

}  // namespace

std::shared_ptr<const image_geometry::PinholeCameraModel> rawCameraModel(const sensor_msgs::CameraInfo& msg,
                                                                         std::string* problem) {
  auto model = std::make_shared<image_geometry::PinholeCameraModel>();
  try {
    if (!model->fromCameraInfo(msg)) {
      if (problem) *problem = "image_geometry rejected the CameraInfo";
      return nullptr;
    }
  } catch (const std::exception& e) {
    if (problem) *problem = std::string("image_geometry rejected the CameraInfo: ") + e.what();
    return nullptr;
  }
  if (!(msg.K[0] > 0.0) || !(msg.K[4] > 0.0) || !std::isfinite(msg.K[2]) || !std::isfinite(msg.K[5])) {
    if (problem) *problem = "rectified: false needs the raw camera matrix K (K[0], K[4] > 0)";
    return nullptr;
  }
  for (double d : msg.D) {
    if (!std::isfinite(d)) {
      if (problem) *problem = "distortion coefficients D not finite";
      return nullptr;
    }
  }
  if (!msg.D.empty() && msg.distortion_model != "plumb_bob" && msg.distortion_model != "rational_polynomial") {
    if (problem) *problem = "distortion_model '" + msg.distortion_model + "' cannot be rectified (plumb_bob, rational_polynomial)";
    return nullptr;
  }
  return model;
}

bool rectifyImagePoint(const image_geometry::PinholeCameraModel& model, core::Vector2& uv, Eigen::Matrix2d& R) {
  if (!uv.allFinite()) return false;
  const cv::Point2d raw(uv.x(), uv.y());
  const cv::Point2d rect = rectify(model, raw);
  // Jacobian of the undistortion by central differences (half a pixel: smooth over that scale).
  const double h = 0.5;
  Eigen::Matrix2d J;
  for (int k = 0; k < 2; ++k) {
    const cv::Point2d step = k == 0 ? cv::Point2d(h, 0) : cv::Point2d(0, h);
    const cv::Point2d d = (rectify(model, raw + step) - rectify(model, raw - step)) * (1.0 / (2 * h));
    J(0, k) = d.x;
    J(1, k) = d.y;
  }
  if (!J.allFinite() || !std::isfinite(rect.x) || !std::isfinite(rect.y) || std::abs(J.determinant()) < 1e-6) {
    return false;
  }
  uv = core::Vector2(rect.x, rect.y);
  R = J * R * J.transpose();
  R = 0.5 * (R + R.transpose());
  return true;
}

bool rectifyImageLine(const image_geometry::PinholeCameraModel& model, ImageLine& line, std::string* problem) {
  const cv::Matx33d K = model.fullIntrinsicMatrix();
  const cv::Point2d pp_raw(K(0, 2), K(1, 2));
  const cv::Point2d pp_rect(model.cx(), model.cy());
  if (!std::isfinite(line.rho) || !std::isfinite(line.gamma)) {
    if (problem) *problem = "raw image line with non-finite rho or gamma";
    return false;
  }
  cv::Point2d e0(line.endpoints[0], line.endpoints[1]), e1(line.endpoints[2], line.endpoints[3]);
  const bool no_endpoints = std::all_of(line.endpoints.begin(), line.endpoints.end(), [](double x) { return x == 0.0; });
  if (no_endpoints) {
    const auto size = model.fullResolution();
    if (!chordInImage(line.rho, line.gamma, pp_raw, size.width, size.height, e0, e1)) {
      if (problem) *problem = "raw image line without endpoints does not cross the image";
      return false;
    }
  }
  if (!std::isfinite(e0.x + e0.y + e1.x + e1.y) || cv::norm(e1 - e0) < 2.0) {
    if (problem) *problem = "raw image line endpoints not finite or less than 2 px apart";
    return false;
  }
  // Endpoints projected onto the line (rho, gamma): the map below depends on (rho, gamma) only.
  const auto rectified = [&](double rho, double gamma, cv::Point2d& a, cv::Point2d& b) {
    const cv::Point2d n(std::cos(gamma), std::sin(gamma));
    a = rectify(model, e0 - (n.dot(e0 - pp_raw) - rho) * n);
    b = rectify(model, e1 - (n.dot(e1 - pp_raw) - rho) * n);
  };
  cv::Point2d a, b;
  rectified(line.rho, line.gamma, a, b);
  double rho, gamma;
  hesse(a, b, pp_rect, nullptr, rho, gamma);
  const cv::Point2d ref(std::cos(gamma), std::sin(gamma));
  const double h[2] = {0.05, 0.05 / std::max(cv::norm(e1 - e0), 1.0)};  // [px], [rad]: ~0.05 px at the ends
  Eigen::Matrix2d J;
  for (int k = 0; k < 2; ++k) {
    double rp, gp, rm, gm;
    cv::Point2d ap, bp, am, bm;
    rectified(line.rho + (k == 0 ? h[0] : 0.0), line.gamma + (k == 1 ? h[1] : 0.0), ap, bp);
    rectified(line.rho - (k == 0 ? h[0] : 0.0), line.gamma - (k == 1 ? h[1] : 0.0), am, bm);
    hesse(ap, bp, pp_rect, &ref, rp, gp);
    hesse(am, bm, pp_rect, &ref, rm, gm);
    J(0, k) = (rp - rm) / (2 * h[k]);
    J(1, k) = std::remainder(gp - gm, 2 * M_PI) / (2 * h[k]);
  }
  if (!J.allFinite() || !std::isfinite(rho) || !std::isfinite(gamma)) {
    if (problem) *problem = "raw image line cannot be rectified (outside the camera model's valid region)";
    return false;
  }
  const Eigen::Matrix2d R = Eigen::Map<const Eigen::Matrix<double, 2, 2, Eigen::RowMajor>>(line.covariance.data());
  Eigen::Matrix2d R_rect = J * R * J.transpose();
  R_rect = 0.5 * (R_rect + R_rect.transpose());
  line.rho = rho;
  line.gamma = gamma;
  Eigen::Map<Eigen::Matrix<double, 2, 2, Eigen::RowMajor>>(line.covariance.data()) = R_rect;
  line.endpoints = {no_endpoints ? 0.0 : a.x, no_endpoints ? 0.0 : a.y, no_endpoints ? 0.0 : b.x,
                    no_endpoints ? 0.0 : b.y};
  return true;
}

}  // namespace dkff_localization
