// Chi-square quantiles from scratch (regularized incomplete gamma by series / continued fraction,
// Wilson-Hilferty start, safeguarded Newton) and the gate thresholds.
#include "dkff_localization/core/gating.h"

#include <cmath>
#include <limits>

namespace dkff_localization {
namespace core {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// P(a, x) by its power series, for x < a + 1.
double gammaPSeries(double a, double x) {
  double term = 1.0 / a, sum = term;
  for (int n = 1; n < 1000; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::abs(term) < std::abs(sum) * 1e-17) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

// Q(a, x) = 1 - P(a, x) by its continued fraction (modified Lentz), for x >= a + 1.
double gammaQContinuedFraction(double a, double x) {
  constexpr double kTiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / kTiny, d = 1.0 / b, f = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    f *= delta;
    if (std::abs(delta - 1.0) < 1e-16) break;
  }
  return std::exp(-x + a * std::log(x) - std::lgamma(a)) * f;
}

// Standard normal quantile (Acklam's rational approximation, relative error < 1.2e-9), only the start value.
double normalQuantile(double p) {
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const double lo = 0.02425;
  if (p < lo) {
    const double q = std::sqrt(-2.0 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  if (p > 1.0 - lo) return -normalQuantile(1.0 - p);
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
}

}  // namespace

double regularizedGammaP(double a, double x) {
  if (!(a > 0.0) || !(x >= 0.0) || std::isnan(x)) return kNaN;
  if (x == 0.0) return 0.0;
  if (std::isinf(x)) return 1.0;
  return x < a + 1.0 ? gammaPSeries(a, x) : 1.0 - gammaQContinuedFraction(a, x);
}

double chiSquareCdf(double x, int dof) {
  if (dof < 1) return kNaN;
  if (x <= 0.0) return 0.0;
  return regularizedGammaP(0.5 * dof, 0.5 * x);
}

double chiSquareQuantile(double p, int dof) {
  if (!(p > 0.0 && p < 1.0) || dof < 1) return kNaN;
  const double k = dof;
  // Wilson-Hilferty: (X / k)^(1/3) is nearly normal with mean 1 - 2 / (9k) and variance 2 / (9k).
  const double z = normalQuantile(p), v = 2.0 / (9.0 * k);
  double x = k * std::pow(std::max(1.0 - v + z * std::sqrt(v), 1e-3), 3.0);
  // Bracket the root of F(x) - p, then Newton steps with bisection where Newton leaves the bracket.
  double lo = 0.0, hi = std::max(2.0 * x, k + 10.0);
  while (chiSquareCdf(hi, dof) < p) lo = hi, hi *= 2.0;
  const double log_norm = -0.5 * k * std::log(2.0) - std::lgamma(0.5 * k);
  for (int i = 0; i < 100; ++i) {
    const double f = chiSquareCdf(x, dof) - p;
    if (f < 0.0) {
      lo = std::max(lo, x);
    } else {
      hi = std::min(hi, x);
    }
    const double pdf = std::exp(log_norm + (0.5 * k - 1.0) * std::log(x) - 0.5 * x);
    double next = x - f / pdf;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - x) <= 1e-14 * std::max(1.0, x)) return next;
    x = next;
  }
  return x;
}

ChiSquareGate::ChiSquareGate(double probability)
    : probability_(std::isfinite(probability) && probability < 1.0 ? probability : 0.0) {
  table_[0] = std::numeric_limits<double>::infinity();
  for (int dof = 1; dof <= kTabulated; ++dof) {
    table_[dof] = enabled() ? chiSquareQuantile(probability_, dof) : std::numeric_limits<double>::infinity();
  }
}

double ChiSquareGate::largeThreshold(int dof) const {
  if (!enabled() || dof < 1) return std::numeric_limits<double>::infinity();
  if (static_cast<int>(cache_.size()) <= dof) cache_.resize(dof + 1, kNaN);
  if (std::isnan(cache_[dof])) cache_[dof] = chiSquareQuantile(probability_, dof);
  return cache_[dof];
}

}  // namespace core
}  // namespace dkff_localization
