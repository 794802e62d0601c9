// A 3D map segment seen by a mono camera as an image line in Hesse normal form (paper eq 16-18).
#pragma once

#include <memory>

#include "dkff_localization/core/measurement_model.h"
#include "dkff_localization/core/measurements/camera_projection.h"

namespace dkff_localization {
namespace core {

/// Pluecker matrix L = A B^T - B A^T of the homogeneous endpoints (eq 16), image line [l]x = P L P^T (eq 17),
/// then the Hesse normal form about the principal point (eq 18):
///   (u - cx) cos(gamma) + (v - cy) sin(gamma) = rho,   z = (rho [px] >= 0, gamma [rad] in (-pi, pi]).
/// A segment crossing the camera plane is clipped to its visible part; evaluate() returns false when no part
/// is in front of the camera or when the line projects to a point (it passes through the optical centre).
class CameraLine : public MeasurementModel {
 public:
  CameraLine(std::shared_ptr<const CameraProjection> cam, const Vector3& a_map_m, const Vector3& b_map_m);

  int dimension() const override { return 2; }
  const char* name() const override { return "camera_line"; }
  bool evaluate(const Vector& x, const StateIndex& idx, Vector& h, Matrix& H) const override;

  /// z - h with the sign ambiguity (rho, gamma) == (-rho, gamma + pi) resolved: the representation of h whose
  /// gamma is closest to z's is used, and the gamma difference is wrapped to (-pi, pi].
  /// z - h, where h is taken in the one of its two Hesse forms, (rho, gamma) or (-rho, gamma + pi), whose
  /// gamma is closer to z's. In the flipped case the residual is z - S h' with S = diag(-1, 1): it keeps z's
  /// covariance R (the detector's, correlated in rho and gamma) and its Jacobian is S H (residualRowFlips).
  /// Flipping z instead would need S R S.
  void residualInto(const ConstVectorRef& z, const Vector& h, Vector& r) const override;
  std::uint32_t residualRowFlips(const ConstVectorRef& z, const Vector& h) const override;
  bool hasSparseJacobian() const override { return true; }
  bool evaluateSparse(const Vector& x, const StateIndex& idx, const ConstVectorRef& z, double* r,
                      SparseJacobian& J) const override;

  /// Covariance [px^2, rad^2] that an error d of the map segment adds to z, d common to both endpoints (a
  /// smooth survey error) with variance diag(sigma_xy^2, sigma_xy^2, sigma_z^2): J diag J^T with J = dh/dd.
  /// Zero where h cannot be evaluated.
  Eigen::Matrix2d mapErrorCovariance(const Vector& x, const StateIndex& idx, double sigma_xy_m,
                                     double sigma_z_m) const;

  const Vector3& a_map_m() const { return a_map_m_; }
  const Vector3& b_map_m() const { return b_map_m_; }

 private:
  /// h = (rho, gamma) and H by its columns: the one implementation behind evaluate() and evaluateSparse().
  bool line(const Vector& x, const StateIndex& idx, double* h, SparseJacobian& J) const;
  /// z - h with residualInto()'s sign and wrap rule; true when z was compared with the flipped form of h.
  static bool lineResidual(double z_rho, double z_gamma, const double* h, double* r);

  std::shared_ptr<const CameraProjection> cam_;
  Vector3 a_map_m_, b_map_m_;
  bool usable_;  // a valid camera and finite endpoints
};

}  // namespace core
}  // namespace dkff_localization
