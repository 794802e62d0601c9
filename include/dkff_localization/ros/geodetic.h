// WGS84 latitude/longitude/altitude -> map frame (ENU metres), with the map's projection and origin
// (docs/NODE.md, GPS):
//   "utm":             UTM easting/northing in the origin's zone minus those of the origin (what lanelet2's
//                      UtmProjector(Origin(lat, lon)) does), z = altitude - origin altitude;
//   "local_cartesian": GeographicLib::LocalCartesian ENU tangent plane at the origin.
#pragma once

#include <GeographicLib/LocalCartesian.hpp>

#include <string>

#include "dkff_localization/core/types.h"

namespace dkff_localization {

struct GeodeticOrigin {
  std::string projection;  ///< "utm" or "local_cartesian"
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double altitude_m = 0.0;

  /// Same projection, latitude and longitude within 1e-9 deg, altitude within 0.1 mm.
  bool operator==(const GeodeticOrigin& o) const;
  bool operator!=(const GeodeticOrigin& o) const { return !(*this == o); }
};

class GeodeticConverter {
 public:
  /// Unconfigured: toMap() fails until configure() succeeds.
  GeodeticConverter() = default;

  /// Returns false (and stays unconfigured) for an unknown projection or an origin outside the valid range
  /// (latitude in [-90, 90], longitude in [-180, 180], finite altitude; UTM needs |latitude| <= 84).
  bool configure(const GeodeticOrigin& origin, std::string* error = nullptr);
  bool configured() const { return configured_; }
  const GeodeticOrigin& origin() const { return origin_; }

  /// [m] map-frame position of a WGS84 point. False when unconfigured, non-finite input, or (UTM) the point
  /// cannot be expressed in the origin's zone.
  bool toMap(double latitude_deg, double longitude_deg, double altitude_m, core::Vector3& p_map_m) const;

  /// Rotation from the local ENU frame at the point to the map frame (the UTM grid is rotated by the
  /// meridian convergence); the identity for local_cartesian at the origin. Used to rotate the fix's ENU
  /// covariance into the map frame.
  bool enuToMapRotation(double latitude_deg, double longitude_deg, core::Matrix3& R_map_enu) const;

 private:
  GeodeticOrigin origin_;
  bool configured_ = false;
  int utm_zone_ = 0;
  bool utm_north_ = true;
  double utm_origin_easting_m_ = 0.0;
  double utm_origin_northing_m_ = 0.0;
  GeographicLib::LocalCartesian local_cartesian_;
};

}  // namespace dkff_localization
