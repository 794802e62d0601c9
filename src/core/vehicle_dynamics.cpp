// One sub-step of the continuous vehicle model (docs/MODEL.md "Discretization"): the body velocity rotates
// with the attitude R = Rz(yaw) Ry(-alpha), the angles integrate their rates, the position integrates the
// rotating velocity exactly for constant rates (sinc factors), the rates relax towards the bicycle rate (car,
// eq 1) and c0 v (eq 4). F is the exact Jacobian of this discrete map, assembled by the chain rule.
#include "dkff_localization/core/vehicle_dynamics.h"

#include <cmath>

namespace dkff_localization {
namespace core {

namespace {

enum : int {
  kX = 0,
  kVx = 3,
  kYaw = 6,
  kYawRate = 7,
  kAlpha = 8,
  kAlphaRate = 9,
  kPhi = 10,
  kC0 = 11,
  kC1 = 12
};

using Row13 = Eigen::Matrix<double, 1, 13>;
using Jac3 = Eigen::Matrix<double, 3, 13>;

Matrix3 rotZ(double c, double s) {
  Matrix3 R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}
Matrix3 rotZDerivative(double c, double s) {
  Matrix3 R;
  R << -s, -c, 0, c, -s, 0, 0, 0, 0;
  return R;
}
// Ry(-alpha): climb angle alpha, nose up positive.
Matrix3 climb(double c, double s) {
  Matrix3 R;
  R << c, 0, -s, 0, 1, 0, s, 0, c;
  return R;
}
Matrix3 climbDerivative(double c, double s) {
  Matrix3 R;
  R << -s, 0, -c, 0, 0, 0, c, 0, -s;
  return R;
}
// Relaxation factor exp(-h / tau) of a first-order (Ornstein-Uhlenbeck) deviation; tau = inf gives 1.
double relax(double h_s, double tau_s) { return std::isinf(tau_s) ? 1.0 : std::exp(-h_s / tau_s); }
// Its integral over the step, tau (1 - exp(-h / tau)), stable for h << tau; tau = inf gives h.
double relaxIntegral(double h_s, double tau_s) {
  if (std::isinf(tau_s)) return h_s;
  const double a = h_s / tau_s;
  return a < 1e-8 ? h_s * (1.0 - 0.5 * a) : -tau_s * std::expm1(-a);
}

}  // namespace

double sinc(double x) {
  if (std::abs(x) < 1e-4) return 1.0 - x * x / 6.0;
  return std::sin(x) / x;
}

double sincDerivative(double x) {
  if (std::abs(x) < 1e-4) return -x / 3.0 + x * x * x / 30.0;
  return (x * std::cos(x) - std::sin(x)) / (x * x);
}

int substepCount(const MotionParams& params, double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return 0;
  const double n = std::ceil(dt_s / params.max_step_s - 1e-9);
  if (n < 1.0) return 1;
  if (n > params.max_substeps) return params.max_substeps;
  return static_cast<int>(n);
}

void vehicleSubstep(const MotionParams& params, double h, Vector13& x, Matrix13* F, Matrix13* Q) {
  Matrix13 F_local;  // Q needs F
  if (Q != nullptr && F == nullptr) F = &F_local;
  const bool car = params.profile == VehicleProfile::kCar;
  const Vector3 v = x.segment<3>(kVx);
  const double yaw = x(kYaw), r = x(kYawRate), alpha = x(kAlpha), q = x(kAlphaRate);
  const double phi = x(kPhi), c0 = x(kC0), c1 = x(kC1);

  // Body velocity b = R0^T v: forward speed u = b(0), side slip b(1), vertical slip b(2).
  const double cy0 = std::cos(yaw), sy0 = std::sin(yaw), ca0 = std::cos(alpha), sa0 = std::sin(alpha);
  const Matrix3 Rz0 = rotZ(cy0, sy0), A0 = climb(ca0, sa0);
  const Matrix3 R0 = Rz0 * A0;
  const Vector3 b = R0.transpose() * v;
  const double u = b(0);

  // Rates: each relaxes exponentially towards its tied value (car: the bicycle rate u tan(phi) / (L
  // cos(alpha)), eq 1, whose body-z component is u tan(phi) / L; pitch: c0 u, eq 4). mu = integral of the
  // relaxation factor.
  const double lambda_slip = relax(h, params.side_slip_time_constant_s);
  const double lambda_yaw = relax(h, params.yaw_slip_time_constant_s);
  const double lambda_pitch = relax(h, params.pitch_time_constant_s);
  const double mu_slip = relaxIntegral(h, params.side_slip_time_constant_s);
  const double mu_yaw = relaxIntegral(h, params.yaw_slip_time_constant_s);
  const double mu_pitch = relaxIntegral(h, params.pitch_time_constant_s);
  const double L = params.wheelbase_m;
  const double cphi = std::cos(phi);
  const double kappa = std::tan(phi) / L, dkappa = 1.0 / (L * cphi * cphi);
  const double sec0 = 1.0 / ca0, tan0 = sa0 / ca0;
  const double r_bicycle = u * kappa * sec0;
  // Exact integrals of the rates over the step (u, phi, c1 constant in the mean; c0 grows with c1 u, eq 3).
  const double yaw1 = car ? yaw + (h - mu_yaw) * r_bicycle + mu_yaw * r : yaw + h * r;
  const double alpha1 = alpha + (h - mu_pitch) * u * c0 + 0.5 * h * h * u * u * c1 + mu_pitch * q;
  const double r1 = car ? r_bicycle + lambda_yaw * (r - r_bicycle) : r;
  const double c0_1 = c0 + h * u * c1;
  const double q1 = (1.0 - lambda_pitch) * u * c0 + h * u * u * c1 + lambda_pitch * q;

  // Position: integral of Rz(yaw(t)) Ry(-alpha(t)) b(t) over the step with yaw and alpha taken linear between
  // their end values and the slip decaying; the sinc factors make it exact for a constant turn (2D) and for a
  // constant vertical curve.
  const double xr = 0.5 * (yaw1 - yaw), xq = 0.5 * (alpha1 - alpha);
  const double s_yaw = sinc(xr), s_alpha = sinc(xq);
  const double l_slip = h > 0.0 ? mu_slip / h : 1.0;  // mean relaxation of the slip over the step
  const double yaw_m = yaw + xr, alpha_m = alpha + xq;
  const Matrix3 Rzm = rotZ(std::cos(yaw_m), std::sin(yaw_m));
  const Matrix3 Am = climb(std::cos(alpha_m), std::sin(alpha_m));
  const Vector3 e(s_alpha * b(0), l_slip * b(1), s_alpha * l_slip * b(2));
  const Vector3 g = Am * e;
  const Vector3 w(s_yaw * g(0), s_yaw * g(1), g(2));
  const Vector3 dp = h * (Rzm * w);

  // Velocity at the end: the body velocity (slip relaxed) rotated by the new attitude.
  const double cy1 = std::cos(yaw1), sy1 = std::sin(yaw1), ca1 = std::cos(alpha1), sa1 = std::sin(alpha1);
  const Matrix3 Rz1 = rotZ(cy1, sy1), A1 = climb(ca1, sa1);
  const Matrix3 R1 = Rz1 * A1;
  const Vector3 b1(b(0), lambda_slip * b(1), lambda_slip * b(2));
  const Vector3 v1 = R1 * b1;

  if (F != nullptr) {
    // Jb = db/dx, du its first row.
    Jac3 Jb = Jac3::Zero();
    Jb.middleCols<3>(kVx) = R0.transpose();
    Jb.col(kYaw) = (rotZDerivative(cy0, sy0) * A0).transpose() * v;
    Jb.col(kAlpha) = (Rz0 * climbDerivative(ca0, sa0)).transpose() * v;
    const Row13 du = Jb.row(0);
    Row13 Jr_bicycle = (kappa * sec0) * du;
    Jr_bicycle(kPhi) += u * dkappa * sec0;
    Jr_bicycle(kAlpha) += r_bicycle * tan0;
    Row13 Jyaw1 = Row13::Unit(kYaw);
    if (car) {
      Jyaw1 += (h - mu_yaw) * Jr_bicycle;
      Jyaw1(kYawRate) += mu_yaw;
    } else {
      Jyaw1(kYawRate) += h;
    }
    Row13 Jalpha1 = Row13::Unit(kAlpha);
    Jalpha1 += ((h - mu_pitch) * c0 + h * h * u * c1) * du;
    Jalpha1(kC0) += (h - mu_pitch) * u;
    Jalpha1(kC1) += 0.5 * h * h * u * u;
    Jalpha1(kAlphaRate) += mu_pitch;
    const Row13 Jxr = 0.5 * (Jyaw1 - Row13::Unit(kYaw));
    const Row13 Jxq = 0.5 * (Jalpha1 - Row13::Unit(kAlpha));

    Jac3 Je = Jb;
    Je.row(0) *= s_alpha;
    Je.row(1) *= l_slip;
    Je.row(2) *= s_alpha * l_slip;
    Je += Vector3(b(0), 0.0, l_slip * b(2)) * (sincDerivative(xq) * Jxq);
    Jac3 Jg = Am.lazyProduct(Je);
    Jg += (climbDerivative(std::cos(alpha_m), std::sin(alpha_m)) * e) * (Row13::Unit(kAlpha) + Jxq);
    Jac3 Jw = Jg;
    Jw.row(0) *= s_yaw;
    Jw.row(1) *= s_yaw;
    Jw += Vector3(g(0), g(1), 0.0) * (sincDerivative(xr) * Jxr);
    Jac3 Jdp = Rzm.lazyProduct(Jw);
    Jdp += (rotZDerivative(std::cos(yaw_m), std::sin(yaw_m)) * w) * (Row13::Unit(kYaw) + Jxr);
    Jdp *= h;

    Matrix13& J = *F;
    J.setIdentity();
    J.middleRows<3>(kX) += Jdp;
    const Eigen::Matrix3d Lambda = Eigen::Vector3d(1.0, lambda_slip, lambda_slip).asDiagonal();
    Jac3 Jv = (R1 * Lambda).lazyProduct(Jb);
    Jv += (rotZDerivative(cy1, sy1) * A1 * b1) * Jyaw1;
    Jv += (Rz1 * climbDerivative(ca1, sa1) * b1) * Jalpha1;
    J.middleRows<3>(kVx) = Jv;
    J.row(kYaw) = Jyaw1;
    J.row(kAlpha) = Jalpha1;
    if (car) {
      J.row(kYawRate) = (1.0 - lambda_yaw) * Jr_bicycle;
      J(kYawRate, kYawRate) += lambda_yaw;
    }
    J.row(kC0) = (h * c1) * du;
    J(kC0, kC0) += 1.0;
    J(kC0, kC1) += h * u;
    J.row(kAlphaRate) = ((1.0 - lambda_pitch) * c0 + 2.0 * h * u * c1) * du;
    J(kAlphaRate, kAlphaRate) += lambda_pitch;
    J(kAlphaRate, kC0) += (1.0 - lambda_pitch) * u;
    J(kAlphaRate, kC1) += h * u * u;
  }

  if (Q != nullptr) {
    // Q = integral over the step of Phi(h, s) G Qc G^T Phi(h, s)^T ds by the trapezoidal rule,
    // (h / 2) (F G0 Qc G0^T F^T + G1 Qc G1^T): second order in h, positive semidefinite by construction, and
    // every coupling (position from velocity, heading from yaw rate, rates tied to speed and steering) comes
    // from F itself. G0 / G1: the noise inputs at the start / end of the step.
    // As U U^T + the end-point terms: U's columns are sqrt(h psd / 2) F g0 (at most 7 inputs), one 13 x 7
    // product instead of an outer product per input; the end-point noise G1 enters the velocity block and
    // single diagonal entries only.
    Matrix13& Qs = *Q;
    Eigen::Matrix<double, 13, 7> U = Eigen::Matrix<double, 13, 7>::Zero();  // unused inputs stay 0
    int inputs = 0;
    Qs.setZero();
    // White body acceleration: forward (accel_psd), lateral and vertical (side slip).
    for (int axis = 0; axis < 3; ++axis) {
      const double psd = axis == 0 ? params.accel_psd_m2_s3 : params.side_slip_psd_m2_s3;
      if (psd <= 0.0) continue;
      const double c = 0.5 * h * psd;
      U.col(inputs++) = std::sqrt(c) * (F->middleCols<3>(kVx) * R0.col(axis));
      Qs.block<3, 3>(kVx, kVx).noalias() += c * (R1.col(axis) * R1.col(axis).transpose());
    }
    const auto unit = [&](int i, double psd) {
      if (psd <= 0.0) return;
      const double c = 0.5 * h * psd;
      U.col(inputs++) = std::sqrt(c) * F->col(i);
      Qs(i, i) += c;
    };
    // Yaw: skid, white yaw acceleration; car, white input of the slip deviation from the bicycle rate.
    unit(kYawRate, car ? params.yaw_slip_psd_rad2_s3 : params.yaw_accel_psd_rad2_s3);
    unit(kPhi, params.steering_rate_psd_rad2_s);       // phi random walk
    unit(kAlphaRate, params.pitch_accel_psd_rad2_s3);  // pitch-rate deviation from c0 v
    unit(kC1, params.c1_psd_1_m4_s);                   // dc1/dt = noise (eq 3)
    Qs.noalias() += U.lazyProduct(U.transpose());
  }

  x.segment<3>(kX) += dp;
  x.segment<3>(kVx) = v1;
  x(kYaw) = yaw1;
  x(kYawRate) = r1;
  x(kAlpha) = alpha1;
  x(kAlphaRate) = q1;
  x(kC0) = c0_1;
}

}  // namespace core
}  // namespace dkff_localization
