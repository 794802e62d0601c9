// Whether a map-relative measurement can be associated at the current estimate (docs/ROBUSTNESS.md): the
// core associates by gated nearest neighbour, which picks the wrong map element, converges onto it and
// reports a tight covariance, when the estimate's own uncertainty is large against the spacing of the
// candidates (e.g. after a total outage: position stddev of tens of metres). Such measurements wait.
#pragma once

#include <string>

#include "dkff_localization/core/measurement_model.h"

namespace dkff_localization {

struct AssociationLimits {
  double sigmas = 3.0;        ///< robustness.association_sigmas; 0 = never wait
  double max_range_m = 60.0;  ///< the input's candidate search radius
};

/// Empty when measurement m may be fused at the estimate (x, P), else why it must wait:
/// - several candidates (the first four of the converter's nearest-first order are evaluated): with
///   S = H P H^T of the candidate nearest to z, every other candidate's prediction
///   must lie at least 2 * sigmas standard deviations of S away from it (r^T S^-1 r >= (2 sigmas)^2), so that
///   the sigmas-ellipses of the predictions do not overlap;
/// - one candidate (a known map_id, or the only element in range): sigmas times the spread of an element at
///   the search radius, position stddev + max_range * heading stddev, must stay below half of max_range
///   (beyond it the right element may not have been searched).
std::string associationProblem(const core::Measurement& m, const core::Vector& x, const core::Matrix& P,
                               const core::StateIndex& idx, const AssociationLimits& limits);

}  // namespace dkff_localization
