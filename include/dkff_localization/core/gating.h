// Chi-square quantiles and the Mahalanobis gate of a measurement innovation (the "gated" in gated nearest
// neighbour, docs/MODEL.md section 5).
#pragma once

#include <vector>

#include "dkff_localization/core/types.h"

namespace dkff_localization {
namespace core {

/// Regularized lower incomplete gamma function P(a, x) (a > 0, x >= 0): the chi-square CDF with 2a dof at 2x.
double regularizedGammaP(double a, double x);

/// The chi-square CDF with dof degrees of freedom at x.
double chiSquareCdf(double x, int dof);

/// The p-quantile of the chi-square distribution with dof degrees of freedom (0 < p < 1, dof >= 1):
/// Wilson-Hilferty start refined by Newton steps on P(dof/2, x/2). Returns NaN for arguments out of range.
double chiSquareQuantile(double p, int dof);

/// Gate thresholds for one probability, cached per dimension. probability <= 0 disables the gate.
class ChiSquareGate {
 public:
  explicit ChiSquareGate(double probability = 0.999);
  double probability() const { return probability_; }
  bool enabled() const { return probability_ > 0.0; }
  /// The threshold for a dof-dimensional innovation (+inf when disabled).
  double threshold(int dof) const {
    return dof >= 1 && dof <= kTabulated ? table_[dof] : largeThreshold(dof);
  }
  /// d2 <= threshold(dof).
  bool accepts(double d2, int dof) const { return d2 <= threshold(dof); }

 private:
  static constexpr int kTabulated = 6;  // every measurement dimension: computed once, looked up per call
  double largeThreshold(int dof) const;

  double probability_;
  double table_[kTabulated + 1];
  mutable std::vector<double> cache_;  // index dof > kTabulated; NaN = not yet computed
};

}  // namespace core
}  // namespace dkff_localization
