// The continuous vehicle model shared by Filter3D and Filter2D, discretized over one sub-step
// (docs/MODEL.md). It works on the full 13-state layout of Filter3D; Filter2D uses it on the flat subspace.
#pragma once

#include "dkff_localization/core/motion_params.h"
#include "dkff_localization/core/types.h"

namespace dkff_localization {
namespace core {

using Vector13 = Eigen::Matrix<double, 13, 1>;
using Matrix13 = Eigen::Matrix<double, 13, 13>;

/// One sub-step of h_s [s] >= 0: x <- f_h(x) (angles not wrapped), F = df_h/dx at the old x (exact Jacobian
/// of the discrete map), Q = process noise of the sub-step. F and Q may be null when not needed.
void vehicleSubstep(const MotionParams& params, double h_s, Vector13& x, Matrix13* F, Matrix13* Q);

/// Number of sub-steps for a prediction over dt_s (>= 1 for dt_s > 0, 0 for dt_s <= 0).
int substepCount(const MotionParams& params, double dt_s);

/// sin(x)/x and its derivative, accurate near 0.
double sinc(double x);
double sincDerivative(double x);

}  // namespace core
}  // namespace dkff_localization
