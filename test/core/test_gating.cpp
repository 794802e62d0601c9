// Chi-square quantiles against table values, the incomplete gamma function, and the Mahalanobis gate.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "dkff_localization/core/gating.h"

namespace dkff_localization {
namespace core {
namespace {

TEST(ChiSquare, QuantilesMatchTableValues) {
  struct Row {
    double p;
    int dof;
    double value;
  };
  // Standard chi-square table values (e.g. NIST/SEMATECH e-Handbook, 1.3.6.7.4), 4-5 significant digits.
  const Row table[] = {
      {0.99, 2, 9.2103},  {0.95, 1, 3.8415},   {0.99, 1, 6.6349},  {0.999, 3, 16.266},  {0.95, 10, 18.307},
      {0.5, 1, 0.45494},  {0.999, 13, 34.528}, {0.01, 5, 0.5543},  {0.9999, 1, 15.137}, {0.95, 100, 124.342},
      {0.975, 4, 11.143}, {0.05, 2, 0.10259},  {0.999, 2, 13.816}, {0.9, 7, 12.017},    {0.001, 1, 1.5709e-6},
  };
  for (const Row& r : table) {
    EXPECT_NEAR(chiSquareQuantile(r.p, r.dof), r.value, 5e-5 * r.value + 1e-9) << r.p << " " << r.dof;
  }
}

TEST(ChiSquare, QuantileInvertsTheCdf) {
  for (int dof : {1, 2, 3, 6, 13, 40, 150}) {
    for (double p : {1e-6, 0.001, 0.1, 0.5, 0.9, 0.99, 0.999, 0.999999}) {
      const double x = chiSquareQuantile(p, dof);
      ASSERT_TRUE(std::isfinite(x) && x > 0.0);
      EXPECT_NEAR(chiSquareCdf(x, dof), p, 1e-12 + 1e-10 * p) << dof << " " << p;
    }
  }
}

TEST(ChiSquare, IncompleteGammaKnownValuesAndBadArguments) {
  for (double x : {0.1, 1.0, 3.0, 20.0}) {
    EXPECT_NEAR(regularizedGammaP(1.0, x), 1.0 - std::exp(-x), 1e-14);  // exponential distribution
    EXPECT_NEAR(chiSquareCdf(x, 1), std::erf(std::sqrt(x / 2.0)), 1e-14);
  }
  EXPECT_EQ(regularizedGammaP(2.0, 0.0), 0.0);
  EXPECT_TRUE(std::isnan(regularizedGammaP(-1.0, 1.0)));
  EXPECT_TRUE(std::isnan(chiSquareQuantile(1.0, 2)));
  EXPECT_TRUE(std::isnan(chiSquareQuantile(0.5, 0)));
  EXPECT_TRUE(std::isnan(chiSquareQuantile(std::nan(""), 2)));
}

TEST(ChiSquareGate, ThresholdsPerDimensionAndDisabledGate) {
  const ChiSquareGate gate(0.99);
  EXPECT_NEAR(gate.threshold(2), 9.2103, 1e-4);
  EXPECT_NEAR(gate.threshold(1), 6.6349, 1e-4);
  EXPECT_TRUE(gate.accepts(9.2, 2));
  EXPECT_FALSE(gate.accepts(9.3, 2));
  const ChiSquareGate off(0.0);
  EXPECT_FALSE(off.enabled());
  EXPECT_TRUE(off.accepts(1e300, 3));
  const ChiSquareGate bad(1.5);  // out of range disables instead of producing NaN thresholds
  EXPECT_FALSE(bad.enabled());
}

}  // namespace
}  // namespace core
}  // namespace dkff_localization
