"""Plain data model of an HD map in the map frame (ENU metres), independent of ROS and of the file format."""
from dataclasses import dataclass, field
import math
from typing import List

import numpy as np

PROJECTIONS = ("utm", "local_cartesian")


class MapError(Exception):
    """A user-facing map problem; str(error) is one line naming the file and the problem."""


def check_origin(path, projection, origin):
    """Validates projection and origin (lat [deg], lon [deg], alt [m]); raises MapError naming `path`."""
    if projection not in PROJECTIONS:
        raise MapError(f"{path}: unknown projection '{projection}' (expected utm or local_cartesian)")
    try:
        lat, lon, alt = (float(v) for v in origin)
    except (TypeError, ValueError):
        raise MapError(f"{path}: origin must be three numbers (latitude, longitude, altitude), got {origin!r}") \
            from None
    if not all(math.isfinite(v) for v in (lat, lon, alt)):
        raise MapError(f"{path}: origin {origin!r} is not finite")
    # UTM is defined from 80 S to 84 N; local_cartesian on the whole ellipsoid.
    lat_limits = (-80.0, 84.0) if projection == "utm" else (-90.0, 90.0)
    if not (lat_limits[0] <= lat <= lat_limits[1]) or not (-180.0 <= lon <= 180.0):
        raise MapError(f"{path}: origin latitude {lat} / longitude {lon} is outside the {projection} domain")
    return lat, lon, alt


@dataclass
class Polyline:
    """A map line string (lane marking, border, stop line, ...): points [m] (N, 3) in the map frame."""
    id: int
    type: str
    subtype: str
    points: np.ndarray

    def __post_init__(self):
        self.points = np.asarray(self.points, dtype=float).reshape(-1, 3)


@dataclass
class Landmark:
    """A point-like map element (sign, light, pole): its representative position [m] (3,) in the map frame."""
    id: int
    type: str
    subtype: str
    position: np.ndarray

    def __post_init__(self):
        self.position = np.asarray(self.position, dtype=float).reshape(3)


@dataclass
class HdMapData:
    """The elements the localizer matches against, with the projection that maps WGS84 onto the map frame."""
    projection: str = "utm"
    origin_latitude: float = 0.0    # [deg]
    origin_longitude: float = 0.0   # [deg]
    origin_altitude: float = 0.0    # [m]
    polylines: List[Polyline] = field(default_factory=list)
    landmarks: List[Landmark] = field(default_factory=list)

    @property
    def num_points(self):
        return sum(len(p.points) for p in self.polylines) + len(self.landmarks)

    def is_empty(self):
        return not self.polylines and not self.landmarks

    def subset(self, polyline_indices, landmark_indices):
        """A map with the same projection holding the given elements (by index, in the given order)."""
        return HdMapData(self.projection, self.origin_latitude, self.origin_longitude, self.origin_altitude,
                         [self.polylines[i] for i in polyline_indices],
                         [self.landmarks[i] for i in landmark_indices])

    def with_elevation(self, elevation):
        """A copy with elevation(x, y) -> dz [m] (vectorized) added to the z of every point."""
        polylines = []
        for p in self.polylines:
            pts = p.points.copy()
            if len(pts):
                pts[:, 2] += np.asarray(elevation(pts[:, 0], pts[:, 1]), dtype=float).reshape(len(pts))
            polylines.append(Polyline(p.id, p.type, p.subtype, pts))
        landmarks = []
        if self.landmarks:
            pos = np.array([m.position for m in self.landmarks])
            dz = np.asarray(elevation(pos[:, 0], pos[:, 1]), dtype=float).reshape(len(pos))
            for m, z in zip(self.landmarks, dz):
                landmarks.append(Landmark(m.id, m.type, m.subtype, m.position + np.array([0.0, 0.0, z])))
        return HdMapData(self.projection, self.origin_latitude, self.origin_longitude, self.origin_altitude,
                         polylines, landmarks)

    def validate(self, source):
        """Raises MapError naming `source` when a coordinate is not finite or an id does not fit a uint64."""
        for what, elements, coords in (("polyline", self.polylines, lambda e: e.points),
                                       ("landmark", self.landmarks, lambda e: e.position)):
            for e in elements:
                if not 0 <= int(e.id) < 2 ** 64:  # HdMap ids are uint64; JOSM marks unsaved objects < 0
                    raise MapError(f"{source}: {what} id {e.id} is outside [0, 2^64) (renumber the map)")
                if not np.all(np.isfinite(coords(e))):
                    raise MapError(f"{source}: {what} {e.id} has a non-finite coordinate")
