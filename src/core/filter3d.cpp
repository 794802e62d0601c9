#include "dkff_localization/core/filter3d.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "dkff_localization/core/vehicle_dynamics.h"

namespace dkff_localization {
namespace core {

Filter3D::Filter3D(const MotionParams& params) : params_(params), index_(StateIndex::filter3d()) {
  const std::string error = params_.validate();
  if (!error.empty()) throw std::invalid_argument("Filter3D: " + error);
}

void Filter3D::predict(Vector& x, double dt_s, Matrix& F, Matrix& Q) const {
  F.setIdentity(13, 13);
  Q.setZero(13, 13);
  const int n = substepCount(params_, dt_s);
  if (x.size() != 13 || n == 0) return;
  const double h = dt_s / n;
  Vector13 s = x;
  Matrix13 Fs, Qs;
  Matrix13 Fa = Matrix13::Identity(), Qa = Matrix13::Zero();
  for (int k = 0; k < n; ++k) {
    vehicleSubstep(params_, h, s, &Fs, &Qs);
    if (k == 0) {
      Fa = Fs, Qa = Qs;
    } else {  // compose: F = F_k ... F_1, Q = F_k Q F_k^T + Q_k
      const Matrix13 FQ = Fs.lazyProduct(Qa);
      Qa = Qs;
      Qa.noalias() += FQ.lazyProduct(Fs.transpose());
      Fa = Fs.lazyProduct(Fa).eval();
    }
  }
  x = s;
  normalize(x);
  F = Fa;
  Q = 0.5 * (Qa + Qa.transpose());
}

Vector Filter3D::difference(const Vector& a, const Vector& b) const {
  if (a.size() != 13 || b.size() != 13) return Vector::Zero(13);
  Vector d = a - b;
  d(index_.yaw) = wrapAngle(d(index_.yaw));
  return d;
}

void Filter3D::normalize(Vector& x) const {
  if (x.size() != 13) return;
  x(index_.yaw) = wrapAngle(x(index_.yaw));
  x(index_.alpha) = std::clamp(x(index_.alpha), -params_.max_climb_angle_rad, params_.max_climb_angle_rad);
  x(index_.phi) = std::clamp(x(index_.phi), -params_.max_steering_angle_rad, params_.max_steering_angle_rad);
}

}  // namespace core
}  // namespace dkff_localization
