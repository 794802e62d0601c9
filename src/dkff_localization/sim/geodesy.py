"""Map frame <-> WGS84 for the simulated GPS, for both map projections of the package.

utm: x, y are UTM coordinates minus those of the origin (lanelet2's UtmProjector, zone of the origin),
     z = altitude - origin altitude. The horizontal part uses lanelet2's own projector reverse.
local_cartesian: ENU at the origin on the WGS84 ellipsoid (what GeographicLib's LocalCartesian does);
     implemented here independently (ENU -> ECEF -> geodetic) so it can be checked against lanelet2's.
"""
import numpy as np

WGS84_A_M = 6378137.0
WGS84_F = 1.0 / 298.257223563
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)


def geodetic_to_ecef(lat_deg, lon_deg, alt_m):
    lat, lon = np.radians(lat_deg), np.radians(lon_deg)
    n = WGS84_A_M / np.sqrt(1.0 - WGS84_E2 * np.sin(lat) ** 2)
    return np.array([(n + alt_m) * np.cos(lat) * np.cos(lon), (n + alt_m) * np.cos(lat) * np.sin(lon),
                     (n * (1.0 - WGS84_E2) + alt_m) * np.sin(lat)])


def ecef_to_geodetic(p):
    """(lat_deg, lon_deg, alt_m) of an ECEF point; fixed-point iteration on the latitude (sub-mm in 6 steps)."""
    x, y, z = p
    lon = np.arctan2(y, x)
    r = np.hypot(x, y)
    lat = np.arctan2(z, r * (1.0 - WGS84_E2))
    for _ in range(8):
        n = WGS84_A_M / np.sqrt(1.0 - WGS84_E2 * np.sin(lat) ** 2)
        alt = r / np.cos(lat) - n
        lat = np.arctan2(z, r * (1.0 - WGS84_E2 * n / (n + alt)))
    n = WGS84_A_M / np.sqrt(1.0 - WGS84_E2 * np.sin(lat) ** 2)
    alt = r / np.cos(lat) - n
    return np.degrees(lat), np.degrees(lon), alt


def _enu_basis(lat_deg, lon_deg):
    """Rows: east, north, up unit vectors in ECEF at the origin."""
    lat, lon = np.radians(lat_deg), np.radians(lon_deg)
    sl, cl, so, co = np.sin(lat), np.cos(lat), np.sin(lon), np.cos(lon)
    return np.array([[-so, co, 0.0], [-sl * co, -sl * so, cl], [cl * co, cl * so, sl]])


class LocalCartesian:
    """ENU tangent-plane coordinates at a WGS84 origin."""

    def __init__(self, lat_deg, lon_deg, alt_m=0.0):
        self.origin_ecef = geodetic_to_ecef(lat_deg, lon_deg, alt_m)
        self.basis = _enu_basis(lat_deg, lon_deg)

    def reverse(self, xyz):
        return ecef_to_geodetic(self.origin_ecef + self.basis.T @ np.asarray(xyz, dtype=float))

    def forward(self, lat_deg, lon_deg, alt_m):
        return self.basis @ (geodetic_to_ecef(lat_deg, lon_deg, alt_m) - self.origin_ecef)


class MapGeodesy:
    """map (x, y, z) [m] -> (latitude [deg], longitude [deg], altitude [m]) for one projection and origin."""

    def __init__(self, projection, lat_deg, lon_deg, alt_m=0.0):
        self.projection, self.origin_alt_m = projection, float(alt_m)
        if projection == "utm":
            from lanelet2.io import Origin
            from lanelet2.projection import UtmProjector
            # lanelet2 ignores the origin altitude: z is handled here as altitude - origin altitude.
            self._utm = UtmProjector(Origin(float(lat_deg), float(lon_deg)))
        elif projection == "local_cartesian":
            self._enu = LocalCartesian(lat_deg, lon_deg, alt_m)
        else:
            raise ValueError(f"unknown projection '{projection}' (expected utm or local_cartesian)")

    def to_wgs84(self, xyz):
        x, y, z = (float(v) for v in xyz)
        if self.projection == "utm":
            from lanelet2.core import BasicPoint3d
            g = self._utm.reverse(BasicPoint3d(x, y, 0.0))
            return g.lat, g.lon, z + self.origin_alt_m
        return self._enu.reverse((x, y, z))

    def to_map(self, lat_deg, lon_deg, alt_m):
        if self.projection == "utm":
            from lanelet2.core import GPSPoint
            p = self._utm.forward(GPSPoint(float(lat_deg), float(lon_deg), 0.0))
            return np.array([p.x, p.y, alt_m - self.origin_alt_m])
        return self._enu.forward(lat_deg, lon_deg, alt_m)
