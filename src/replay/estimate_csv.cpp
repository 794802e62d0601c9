#include "estimate_csv.h"

#include <charconv>
#include <cmath>

namespace dkff_localization {
namespace replay {

namespace {

/// Appends ",v" (or v) as printf's %.<precision>f (fixed) or %.<precision>g (general) prints it: std::to_chars
/// with a precision is specified as printf in the C locale, at a fraction of fprintf's instructions (fprintf's
/// 41 numbers per row were 7 % of the replay's instructions). Null when it does not fit (a huge value in %f).
char* appendNumber(char* out, char* end, double v, std::chars_format format, int precision, bool comma = true) {
  if (out == nullptr || out == end) return nullptr;
  if (comma) *out++ = ',';
  const std::to_chars_result r = std::to_chars(out, end, v, format, precision);
  return r.ec == std::errc() ? r.ptr : nullptr;
}

}  // namespace

double yawOf(const geometry_msgs::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

void writeEstimateCsvHeader(std::FILE* csv) {
  std::fprintf(csv, "stamp_s,x_m,y_m,z_m,yaw_rad");
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) std::fprintf(csv, ",cov_%d%d", r, c);
  }
  std::fprintf(csv, "\n");
}

void writeEstimateRow(std::FILE* csv, const nav_msgs::Odometry& odom) {
  const auto& p = odom.pose.pose.position;
  const double stamp_s = odom.header.stamp.toSec(), yaw = yawOf(odom.pose.pose.orientation);
  char row[1024];  // 41 numbers of at most 20 characters while positions are under 1e9 m; else fprintf
  char* const end = row + sizeof(row);
  char* out = appendNumber(row, end, stamp_s, std::chars_format::fixed, 9, false);
  out = appendNumber(out, end, p.x, std::chars_format::fixed, 6);
  out = appendNumber(out, end, p.y, std::chars_format::fixed, 6);
  out = appendNumber(out, end, p.z, std::chars_format::fixed, 6);
  out = appendNumber(out, end, yaw, std::chars_format::fixed, 9);
  for (double c : odom.pose.covariance) out = appendNumber(out, end, c, std::chars_format::general, 9);
  if (out != nullptr && out != end) {
    *out++ = '\n';
    std::fwrite(row, 1, static_cast<std::size_t>(out - row), csv);
    return;
  }
  std::fprintf(csv, "%.9f,%.6f,%.6f,%.6f,%.9f", stamp_s, p.x, p.y, p.z, yaw);
  for (double c : odom.pose.covariance) std::fprintf(csv, ",%.9g", c);
  std::fprintf(csv, "\n");
}

}  // namespace replay
}  // namespace dkff_localization
