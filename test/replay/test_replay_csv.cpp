// dkff_replay's estimate CSV rows (src/replay/estimate_csv.cpp, std::to_chars) against the fprintf formats
// they replaced: the CSV must stay byte-identical for evaluation/recorder.py and for before/after comparisons.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include "../../src/replay/estimate_csv.h"

namespace {

using dkff_localization::replay::writeEstimateRow;
using dkff_localization::replay::yawOf;

std::string viaFprintf(const nav_msgs::Odometry& o) {
  char buf[8192];
  const auto& p = o.pose.pose.position;
  int n = std::snprintf(buf, sizeof(buf), "%.9f,%.6f,%.6f,%.6f,%.9f", o.header.stamp.toSec(), p.x, p.y, p.z,
                        yawOf(o.pose.pose.orientation));
  std::string s(buf, n);
  for (double c : o.pose.covariance) s += std::string(buf, std::snprintf(buf, sizeof(buf), ",%.9g", c));
  return s + "\n";
}

std::string viaRow(const nav_msgs::Odometry& o) {
  std::FILE* f = std::tmpfile();
  EXPECT_NE(f, nullptr);
  writeEstimateRow(f, o);
  std::string s(static_cast<std::size_t>(std::ftell(f)), '\0');
  std::rewind(f);
  EXPECT_EQ(std::fread(&s[0], 1, s.size(), f), s.size());
  std::fclose(f);
  return s;
}

nav_msgs::Odometry odometry(double stamp_s, double x, double y, double z, double yaw) {
  nav_msgs::Odometry o;
  o.header.stamp.fromSec(stamp_s);
  o.pose.pose.position.x = x, o.pose.pose.position.y = y, o.pose.pose.position.z = z;
  o.pose.pose.orientation.z = std::sin(0.5 * yaw), o.pose.pose.orientation.w = std::cos(0.5 * yaw);
  return o;
}

TEST(ReplayCsv, RowsMatchFprintfOverManyMagnitudes) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> exponent(-12.0, 8.0), unit(-1.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    auto o = odometry(1.7e9 * std::abs(unit(rng)), unit(rng) * std::pow(10.0, exponent(rng)),
                      unit(rng) * 1e3, unit(rng), 3.2 * unit(rng));
    for (double& c : o.pose.covariance) c = unit(rng) * std::pow(10.0, 3.0 * exponent(rng));
    o.pose.covariance[7] = 0.01, o.pose.covariance[8] = 0.0, o.pose.covariance[9] = -0.0;
    o.pose.covariance[10] = std::round(unit(rng) * 1e6) / 1e3;  // short decimals, ties of the rounding
    ASSERT_EQ(viaRow(o), viaFprintf(o)) << "row " << k;
  }
}

TEST(ReplayCsv, EdgeValuesMatchFprintf) {
  for (double v : {0.0, -0.0, 0.5, 2.5, -0.0000005, 0.0000005, 1e-320, 5e-324, 1e8, 123456789.123456789,
                   std::numeric_limits<double>::max(), std::numeric_limits<double>::min(),
                   std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::quiet_NaN()}) {
    auto o = odometry(12.5, v, -v, v, 0.25);
    for (double& c : o.pose.covariance) c = v;
    EXPECT_EQ(viaRow(o), viaFprintf(o)) << v;  // max(): a 300-digit %f, written by the fprintf fallback
  }
}

}  // namespace
