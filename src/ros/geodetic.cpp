#include "dkff_localization/ros/geodetic.h"

#include <GeographicLib/Constants.hpp>
#include <GeographicLib/UTMUPS.hpp>

#include <cmath>
#include <exception>

namespace dkff_localization {

bool GeodeticOrigin::operator==(const GeodeticOrigin& o) const {
  // 1e-9 deg is about 0.1 mm: a map republished through a float conversion is the same origin (an exact
  // comparison reset the filter for a difference of 1e-12 deg).
  constexpr double kDegTolerance = 1e-9, kAltitudeToleranceM = 1e-4;
  return projection == o.projection && std::abs(latitude_deg - o.latitude_deg) <= kDegTolerance &&
         std::abs(longitude_deg - o.longitude_deg) <= kDegTolerance &&
         std::abs(altitude_m - o.altitude_m) <= kAltitudeToleranceM;
}

namespace {

bool validLatLon(double lat, double lon) {
  return std::isfinite(lat) && std::isfinite(lon) && std::abs(lat) <= 90.0 && std::abs(lon) <= 180.0;
}

}  // namespace

bool GeodeticConverter::configure(const GeodeticOrigin& origin, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    configured_ = false;
    return false;
  };
  if (!validLatLon(origin.latitude_deg, origin.longitude_deg) || !std::isfinite(origin.altitude_m)) {
    return fail("origin latitude/longitude out of range or altitude not finite");
  }
  if (origin.projection == "utm") {
    // UPS (the polar caps) is not a UTM zone: lanelet2's UtmProjector does not cover it either.
    if (std::abs(origin.latitude_deg) > 84.0) return fail("UTM origin must be within latitude [-84, 84]");
    try {
      GeographicLib::UTMUPS::Forward(origin.latitude_deg, origin.longitude_deg, utm_zone_, utm_north_,
                                     utm_origin_easting_m_, utm_origin_northing_m_);
    } catch (const std::exception& e) {
      return fail(std::string("UTM projection of the origin failed: ") + e.what());
    }
  } else if (origin.projection == "local_cartesian") {
    local_cartesian_ = GeographicLib::LocalCartesian(origin.latitude_deg, origin.longitude_deg,
                                                     origin.altitude_m, GeographicLib::Geocentric::WGS84());
  } else {
    return fail("unknown projection '" + origin.projection + "' (expected utm or local_cartesian)");
  }
  origin_ = origin;
  configured_ = true;
  return true;
}

bool GeodeticConverter::toMap(double latitude_deg, double longitude_deg, double altitude_m,
                              core::Vector3& p_map_m) const {
  if (!configured_ || !validLatLon(latitude_deg, longitude_deg) || !std::isfinite(altitude_m)) return false;
  try {
    if (origin_.projection == "utm") {
      int zone = 0;
      bool north = true;
      double easting = 0.0, northing = 0.0;
      // setzone = the origin's zone: the whole map uses one grid, as lanelet2's UtmProjector does.
      GeographicLib::UTMUPS::Forward(latitude_deg, longitude_deg, zone, north, easting, northing, utm_zone_);
      if (north != utm_north_) return false;  // across the equator the false northing differs
      p_map_m = core::Vector3(easting - utm_origin_easting_m_, northing - utm_origin_northing_m_,
                              altitude_m - origin_.altitude_m);
    } else {
      double e = 0.0, n = 0.0, u = 0.0;
      local_cartesian_.Forward(latitude_deg, longitude_deg, altitude_m, e, n, u);
      p_map_m = core::Vector3(e, n, u);
    }
  } catch (const std::exception&) {
    return false;  // GeographicLib throws for points too far outside the zone
  }
  return p_map_m.allFinite();
}

bool GeodeticConverter::enuToMapRotation(double latitude_deg, double longitude_deg,
                                         core::Matrix3& R_map_enu) const {
  R_map_enu.setIdentity();
  if (!configured_ || !validLatLon(latitude_deg, longitude_deg)) return false;
  if (origin_.projection != "utm") return true;  // tangent plane: ENU at the point ~ ENU at the origin
  try {
    int zone = 0;
    bool north = true;
    double easting = 0.0, northing = 0.0, gamma_deg = 0.0, scale = 1.0;
    GeographicLib::UTMUPS::Forward(latitude_deg, longitude_deg, zone, north, easting, northing, gamma_deg,
                                   scale, utm_zone_);
    // gamma is the bearing of grid north clockwise from true north, so true north appears rotated
    // counter-clockwise by gamma in the grid: R_map_enu = Rz(+gamma).
    R_map_enu = Eigen::AngleAxisd(gamma_deg * M_PI / 180.0, core::Vector3::UnitZ()).toRotationMatrix();
  } catch (const std::exception&) {
    return false;
  }
  return true;
}

}  // namespace dkff_localization
