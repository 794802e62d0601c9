// Measurement-level algebra of the local filters in information form, for one measurement with Jacobian H
// (d x N), noise R and residual r: the gate statistic and the accumulation of H^T R^-1 H and H^T R^-1 r.
// Dimensions 1-3 in the fixed-size filters run on the non-zero columns of H only, on stack arrays.
#pragma once

#include "dkff_localization/core/types.h"

namespace dkff_localization {
namespace core {

/// d2 = r^T (H M H^T + R)^-1 r. False when H M H^T + R is not positive definite or d2 is not finite.
template <int N>
bool informationMahalanobis(const Matrix& H, const Eigen::Matrix<double, N, N>& M, const Matrix& R,
                            const Vector& r, double& d2);

/// Y += H^T R^-1 H, y += H^T R^-1 (r + H dx) (dx = x_lin - m, the iterated linearization's term),
/// r_Rinv_r += r^T R^-1 r. False (nothing added) when R is not positive definite.
template <int N>
bool informationAccumulate(const Matrix& H, const Matrix& R, const Vector& r,
                           const Eigen::Matrix<double, N, 1>& dx, Eigen::Matrix<double, N, N>& Y,
                           Eigen::Matrix<double, N, 1>& y, double& r_Rinv_r);

/// localMasterStatistic (consistency_monitor.h) on the states the filter observes (non-zero diagonal of Y):
/// Y and y vanish outside them, and so does Y + Y M Y.
template <int N>
double observedLocalMasterStatistic(const Eigen::Matrix<double, N, N>& Y,
                                    const Eigen::Matrix<double, N, 1>& y,
                                    const Eigen::Matrix<double, N, N>& M, int& dof);

}  // namespace core
}  // namespace dkff_localization
