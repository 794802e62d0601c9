// geometry_msgs/TwistWithCovarianceStamped ENU velocity of a GNSS receiver (a gps input's velocity_topic:
// linear.x east, linear.y north, linear.z up [m/s]) -> GnssVelocity in the map frame, lever arm from TF.
#include "dkff_localization/core/measurements/gnss_velocity.h"
#include "dkff_localization/ros/inputs.h"
#include "dkff_localization/ros/message_checks.h"

namespace dkff_localization {

Conversion convertGpsVelocity(const geometry_msgs::TwistWithCovarianceStamped& msg, const InputContext& ctx) {
  const InputParams& p = *ctx.params;
  Conversion c;
  c.stamp_s = msg.header.stamp.toSec();
  const std::string frame = normalizeFrame(msg.header.frame_id);
  if (frame.empty()) return Conversion::invalid("empty header.frame_id (the antenna frame)");
  const auto& l = msg.twist.twist.linear;
  const core::Vector3 v_enu(l.x, l.y, l.z);
  const bool vertical = p.use_vertical_velocity;
  if (!(vertical ? v_enu : core::Vector3(l.x, l.y, 0.0)).allFinite()) return Conversion::invalid("velocity not finite");
  const int n = vertical ? 3 : 2;
  core::Matrix cov;
  std::string problem;
  const std::vector<int> rows = vertical ? std::vector<int>{0, 1, 2} : std::vector<int>{0, 1};
  switch (extractCovariance(msg.twist.covariance.data(), 6, rows, std::vector<double>(n, p.velocity_variance),
                            cov, &problem)) {
    case CovarianceStatus::kValid:
      break;
    case CovarianceStatus::kAbsent:
      return Conversion::invalid("velocity not provided (twist.covariance[0] = -1)");
    case CovarianceStatus::kInvalid:
      return Conversion::invalid("twist.covariance: " + problem);
  }
  if (!ctx.geodetic || !ctx.geodetic->configured()) {
    return Conversion::notReady("no map projection yet (no HdMap with an origin and no ~gps_origin)");
  }
  core::Isometry3 base_T_antenna;
  std::string error;
  if (!lookupTransform(ctx, ctx.base_frame, frame, msg.header.stamp, base_T_antenna, &error)) {
    return Conversion::waitForTransform(error);
  }
  // ENU -> map grid: the UTM grid is turned by the meridian convergence, taken at the origin (it changes by
  // about 0.1 deg over 10 km).
  core::Matrix3 R_map_enu;
  const GeodeticOrigin& o = ctx.geodetic->origin();
  if (!ctx.geodetic->enuToMapRotation(o.latitude_deg, o.longitude_deg, R_map_enu)) {
    return Conversion::invalid("ENU to map rotation unavailable");
  }
  const core::Vector3 v_map = R_map_enu * (vertical ? v_enu : core::Vector3(l.x, l.y, 0.0));
  core::Matrix3 cov_enu = core::Matrix3::Identity();  // an unused vertical variance stays 1
  cov_enu.topLeftCorner(n, n) = cov;
  const core::Matrix3 cov_map = R_map_enu * cov_enu * R_map_enu.transpose();
  auto model = std::make_shared<core::GnssVelocity>(base_T_antenna.translation(), vertical);
  if (!model->valid() || !model->supports(ctx.idx)) return Conversion::invalid("GNSS velocity model unusable");
  core::Measurement m;
  m.z = v_map.head(n);
  m.R = cov_map.topLeftCorner(n, n);
  if (!isSymmetricPositiveDefinite(m.R)) return Conversion::invalid("velocity covariance not SPD");
  m.candidates.push_back(model);
  c.measurements.push_back(std::move(m));
  return c;
}

}  // namespace dkff_localization
