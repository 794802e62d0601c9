#include "dkff_localization/core/measurements/camera_line.h"

#include <cmath>
#include <utility>

#include "dkff_localization/core/measurements/vehicle_pose.h"

namespace dkff_localization {
namespace core {

CameraLine::CameraLine(std::shared_ptr<const CameraProjection> cam, const Vector3& a_map_m,
                       const Vector3& b_map_m)
    : cam_(std::move(cam)),
      a_map_m_(a_map_m),
      b_map_m_(b_map_m),
      usable_(cam_ && cam_->valid() && a_map_m.allFinite() && b_map_m.allFinite()) {}

bool CameraLine::evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const {
  double hv[2];
  SparseJacobian J;
  if (!line(x, idx, hv, J)) return false;
  h = Vector2(hv[0], hv[1]);
  J.toDense(2, idx.size, H);
  return true;
}

bool CameraLine::evaluateSparse(const Vector& x, const StateIndex& idx, const ConstVectorRef& z, double* r,
                                SparseJacobian& J) const {
  double h[2];
  if (!line(x, idx, h, J)) return false;
  if (lineResidual(z(0), z(1), h, r)) {
    for (int j = 0; j < J.k; ++j) J.values[j][0] = -J.values[j][0];  // d(-rho)/dx: the flipped form's row
  }
  return true;
}

bool CameraLine::line(const Vector& x, const StateIndex& idx, double* h, SparseJacobian& J) const {
  if (!usable_) return false;
  const ProjectionMatrix* pm_usable = cam_->cachedProjectionIfUsable(x, idx);
  if (pm_usable == nullptr) return false;
  const ProjectionMatrix& pm = *pm_usable;
  Vector3 a = a_map_m_, b = b_map_m_;
  // Clipping moves an endpoint along the same 3D line, which scales L by a positive factor: the Hesse form
  // and hence the Jacobian are unchanged by it, so the clip point needs no derivative.
  if (!cam_->clipToFront(pm, a, b)) return false;

  // [l]x = P L P^T (eq 17) with the Pluecker matrix L = A B^T - B A^T (eq 16) of the homogeneous endpoints.
  // L's factors give P L P^T = (P A)(P B)^T - (P B)(P A)^T = [(P B) x (P A)]x: l from the two endpoint images
  // and one cross product instead of two 4 x 4 x 3 products (the same l: test_camera_line checks it against
  // P L P^T itself).
  const Eigen::Vector4d A = a.homogeneous(), B = b.homogeneous();
  const Vector3 pa = pm.P * A, pb = pm.P * B;
  Vector3 l = pb.cross(pa);

  // A line through the optical centre projects to a point: l vanishes relative to the endpoint images.
  const double n2 = l(0) * l(0) + l(1) * l(1);
  if (!(n2 > 1e-24 * pa.squaredNorm() * pb.squaredNorm())) return false;  // n > 1e-12 |pa| |pb|
  const double n = std::sqrt(n2);  // far from overflow: hypot would guard, slowly
  const double inv_n = 1.0 / n, inv_n2 = inv_n * inv_n;

  // Hesse normal form about the principal point (eq 18): l1 (u - cx) + l2 (v - cy) + m = 0.
  const PinholeIntrinsics& k = cam_->intrinsics();
  double m = l(2) + l(0) * k.cx + l(1) * k.cy;
  const double sign = (-m >= 0.0) ? 1.0 : -1.0;  // choose the representation with rho >= 0
  l *= sign;
  m *= sign;
  h[0] = -m * inv_n;
  h[1] = std::atan2(l(1), l(0));

  // A NaN or infinity among the values written makes this sum NaN (v - v: finite values cannot overflow it).
  double check = (h[0] - h[0]) + (h[1] - h[1]);
  J.k = pm.count;
  for (int j = 0; j < pm.count; ++j) {
    // dl = (dP B) x (P A) + (P B) x (dP A). A position column's dP is [0 | t] (camera_projection.h), so
    // dP A = dP B = t and dl = t x (P A - P B).
    Vector3 dl;
    if (j < pm.num_position) {
      dl = sign * Vector3(pm.dP[j].col(3)).cross(pa - pb);
    } else {
      const Vector3 dpa = pm.dP[j] * A, dpb = pm.dP[j] * B;
      dl = sign * (dpb.cross(pa) + pb.cross(dpa));
    }
    const double dm = dl(2) + dl(0) * k.cx + dl(1) * k.cy;
    const double dn = (l(0) * dl(0) + l(1) * dl(1)) * inv_n;
    double* column = J.values[pm.rank[j]];
    J.cols[pm.rank[j]] = pm.column[j];
    column[0] = (-dm * n + m * dn) * inv_n2;  // one reciprocal for all columns: no division chain
    column[1] = (l(0) * dl(1) - l(1) * dl(0)) * inv_n2;
    check += (column[0] - column[0]) + (column[1] - column[1]);
  }
  return check == 0.0;
}

Eigen::Matrix2d CameraLine::mapErrorCovariance(const Vector& x, const StateIndex& idx, double sigma_xy_m,
                                               double sigma_z_m) const {
  // dh/dd by central differences of the moved segment (O(eps^2)); alike in 2D, where the height is no state.
  const double eps = 1e-3, sigmas[3] = {sigma_xy_m, sigma_xy_m, sigma_z_m};
  Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
  for (int k = 0; k < 3; ++k) {
    const Vector3 d = eps * Vector3::Unit(k);
    Vector h_plus, h_minus, r;
    Matrix H;
    if (!(sigmas[k] > 0.0)) continue;
    if (!CameraLine(cam_, a_map_m_ + d, b_map_m_ + d).evaluate(x, idx, h_plus, H) ||
        !CameraLine(cam_, a_map_m_ - d, b_map_m_ - d).evaluate(x, idx, h_minus, H))
      return Eigen::Matrix2d::Zero();
    residualInto(h_plus, h_minus, r);  // the residual's sign and wrap rule (rho near 0, gamma near pi)
    C += (sigmas[k] * sigmas[k] / (4.0 * eps * eps)) * r * r.transpose();
  }
  return C;
}

bool CameraLine::lineResidual(double z_rho, double z_gamma, const double* h, double* r) {
  const double dgamma = wrapAngle(z_gamma - h[1]);
  if (std::abs(dgamma) <= 0.5 * M_PI) {
    r[0] = z_rho - h[0], r[1] = dgamma;
    return false;
  }
  // h's other form (-rho, gamma + pi) is the one closer to z: compare z with it, so that the residual keeps
  // z's covariance R. (Flipping z instead, z' = (-rho, gamma - pi), would change its covariance to S R S with
  // S = diag(-1, 1): wrong whenever rho and gamma are correlated, as they are for a segment fitted to noisy
  // endpoints.)
  r[0] = z_rho + h[0], r[1] = wrapAngle(z_gamma - h[1] - M_PI);
  return true;
}

std::uint32_t CameraLine::residualRowFlips(const ConstVectorRef& z, const Vector& h) const {
  return std::abs(wrapAngle(z(1) - h(1))) <= 0.5 * M_PI ? 0u : 1u;
}

void CameraLine::residualInto(const ConstVectorRef& z, const Vector& h, Vector& r) const {
  r.resize(2);
  lineResidual(z(0), z(1), h.data(), r.data());
}

}  // namespace core
}  // namespace dkff_localization
