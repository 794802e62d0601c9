// sensor_msgs/NavSatFix -> GpsPosition (paper eq 9 with the antenna lever arm from TF).
#include <cmath>

#include "dkff_localization/core/measurements/gps_position.h"
#include "dkff_localization/ros/inputs.h"
#include "dkff_localization/ros/message_checks.h"

namespace dkff_localization {

Conversion Conversion::invalid(const std::string& why) {
  Conversion c;
  c.status = Status::kInvalid;
  c.problem = why;
  return c;
}

Conversion Conversion::waitForTransform(const std::string& why) {
  Conversion c;
  c.status = Status::kWaitForTransform;
  c.problem = why;
  return c;
}

Conversion Conversion::notReady(const std::string& why) {
  Conversion c;
  c.status = Status::kNotReady;
  c.problem = why;
  return c;
}

Conversion gpsFixToMap(const sensor_msgs::NavSatFix& msg, const InputContext& ctx, GpsFixInMap& out) {
  const InputParams& p = *ctx.params;
  if (msg.status.status < sensor_msgs::NavSatStatus::STATUS_FIX) return Conversion::invalid("status NO_FIX");
  if (!std::isfinite(msg.latitude) || !std::isfinite(msg.longitude)) {
    return Conversion::invalid("latitude/longitude not finite");
  }
  if (std::abs(msg.latitude) > 90.0 || std::abs(msg.longitude) > 180.0) {
    return Conversion::invalid("latitude/longitude out of range");
  }
  if (p.use_altitude && !std::isfinite(msg.altitude)) return Conversion::invalid("altitude not finite");
  const std::string frame = normalizeFrame(msg.header.frame_id);
  if (frame.empty()) return Conversion::invalid("empty header.frame_id (the antenna frame)");
  if (!ctx.geodetic || !ctx.geodetic->configured()) {
    return Conversion::notReady("no map projection yet (no HdMap with an origin and no ~gps_origin)");
  }

  core::Isometry3 base_T_gps;
  std::string error;
  if (!lookupTransform(ctx, ctx.base_frame, frame, msg.header.stamp, base_T_gps, &error)) {
    return Conversion::waitForTransform(error);
  }
  out.lever_arm_m = base_T_gps.translation();

  const double altitude = std::isfinite(msg.altitude) ? msg.altitude : ctx.geodetic->origin().altitude_m;
  if (!ctx.geodetic->toMap(msg.latitude, msg.longitude, altitude, out.antenna_map_m)) {
    return Conversion::invalid("fix cannot be projected into the map (outside the UTM zone of the origin?)");
  }

  // Covariance: ENU at the antenna [m^2], rotated into the map grid.
  core::Matrix3 cov_enu = core::Matrix3::Zero();
  const core::Vector3 fallback = core::Vector3::Constant(p.position_variance_m2);
  switch (msg.position_covariance_type) {
    case sensor_msgs::NavSatFix::COVARIANCE_TYPE_UNKNOWN:
      cov_enu = fallback.asDiagonal();
      break;
    case sensor_msgs::NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN:
      for (int i = 0; i < 3; ++i) cov_enu(i, i) = msg.position_covariance[4 * i];
      break;
    case sensor_msgs::NavSatFix::COVARIANCE_TYPE_APPROXIMATED:
    case sensor_msgs::NavSatFix::COVARIANCE_TYPE_KNOWN: {
      core::Matrix R;
      std::string problem;
      const std::vector<double> defaults(3, p.position_variance_m2);
      if (extractCovariance(msg.position_covariance.data(), 3, {0, 1, 2}, defaults, R, &problem) !=
          CovarianceStatus::kValid) {
        return Conversion::invalid("position_covariance: " + problem);
      }
      cov_enu = R;
      break;
    }
    default:
      return Conversion::invalid("unknown position_covariance_type " +
                                 std::to_string(msg.position_covariance_type));
  }
  if (!p.use_altitude) cov_enu(2, 2) = std::max(cov_enu(2, 2), 1.0);  // unused, keep it positive
  if (!isSymmetricPositiveDefinite(cov_enu)) {
    return Conversion::invalid("position_covariance is not positive definite");
  }
  core::Matrix3 R_map_enu;
  ctx.geodetic->enuToMapRotation(msg.latitude, msg.longitude, R_map_enu);
  out.covariance_m2 = R_map_enu * cov_enu * R_map_enu.transpose();
  return Conversion();
}

Conversion convertGps(const sensor_msgs::NavSatFix& msg, const InputContext& ctx) {
  GpsFixInMap fix;
  Conversion c = gpsFixToMap(msg, ctx, fix);
  c.stamp_s = msg.header.stamp.toSec();
  if (c.status != Conversion::Status::kOk) return c;

  const bool use_altitude = ctx.params->use_altitude;
  auto model = std::make_shared<core::GpsPosition>(fix.lever_arm_m, use_altitude);
  if (!model->valid() || !model->supports(ctx.idx)) return Conversion::invalid("GPS model unusable");
  core::Measurement m;
  m.candidates.push_back(model);
  const int n = use_altitude ? 3 : 2;
  m.z = fix.antenna_map_m.head(n);
  m.R = fix.covariance_m2.topLeftCorner(n, n);
  c.measurements.push_back(std::move(m));
  return c;
}

}  // namespace dkff_localization
