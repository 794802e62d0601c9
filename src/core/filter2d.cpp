#include "dkff_localization/core/filter2d.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "dkff_localization/core/vehicle_dynamics.h"

namespace dkff_localization {
namespace core {

namespace {

using Matrix7 = Eigen::Matrix<double, 7, 7>;
// Filter2D state i sits at kFull[i] of the 13-state layout (x y vx vy yaw yaw_rate phi).
constexpr int kFull[7] = {0, 1, 3, 4, 6, 7, 10};

}  // namespace

Filter2D::Filter2D(const MotionParams& params) : params_(params), index_(StateIndex::filter2d()) {
  const std::string error = params_.validate();
  if (!error.empty()) throw std::invalid_argument("Filter2D: " + error);
}

void Filter2D::predict(Vector& x, double dt_s, Matrix& F, Matrix& Q) const {
  F.setIdentity(7, 7);
  Q.setZero(7, 7);
  const int n = substepCount(params_, dt_s);
  if (x.size() != 7 || n == 0) return;
  const double h = dt_s / n;
  // The flat road: z, vz, alpha, alpha_rate, c0, c1 are 0 and stay 0 under the 3D step (docs/MODEL.md), so
  // the 2D step is the 3D step restricted to the 7 planar states.
  Vector13 s = Vector13::Zero();
  for (int i = 0; i < 7; ++i) s(kFull[i]) = x(i);
  Matrix13 Fs, Qs;
  Matrix7 F7, Q7, Fa = Matrix7::Identity(), Qa = Matrix7::Zero();
  for (int k = 0; k < n; ++k) {
    vehicleSubstep(params_, h, s, &Fs, &Qs);
    for (int i = 0; i < 7; ++i) {
      for (int j = 0; j < 7; ++j) {
        F7(i, j) = Fs(kFull[i], kFull[j]);
        Q7(i, j) = Qs(kFull[i], kFull[j]);
      }
    }
    if (k == 0) {
      Fa = F7, Qa = Q7;
    } else {
      Fa = (F7 * Fa).eval();
      Qa = (F7 * Qa * F7.transpose()).eval() + Q7;
    }
  }
  for (int i = 0; i < 7; ++i) x(i) = s(kFull[i]);
  normalize(x);
  F = Fa;
  Q = 0.5 * (Qa + Qa.transpose());
}

Vector Filter2D::difference(const Vector& a, const Vector& b) const {
  if (a.size() != 7 || b.size() != 7) return Vector::Zero(7);
  Vector d = a - b;
  d(index_.yaw) = wrapAngle(d(index_.yaw));
  return d;
}

void Filter2D::normalize(Vector& x) const {
  if (x.size() != 7) return;
  x(index_.yaw) = wrapAngle(x(index_.yaw));
  x(index_.phi) = std::clamp(x(index_.phi), -params_.max_steering_angle_rad, params_.max_steering_angle_rad);
}

}  // namespace core
}  // namespace dkff_localization
