"""Lanelet2 OSM maps -> HdMapData through the lanelet2 Python library (the PyPI wheel).

Line strings become Polylines (type and subtype from their attributes), except traffic_sign and traffic_light
line strings, which become Landmarks; points tagged pole / post / traffic_sign / traffic_light become Landmarks
too. Ids are the Lanelet2 ids. The representative point of a sign or light is the centre of its line string
(half its arc length) raised by half its `height` attribute when it has one: in Lanelet2 the line string is the
object's bottom edge, so this is the centre of the sign face (or of a tagged point object).
"""
import math
import os

import numpy as np

from .model import HdMapData, Landmark, MapError, Polyline, check_origin

LANDMARK_LINE_STRING_TYPES = ("traffic_sign", "traffic_light")
LANDMARK_POINT_TYPES = ("pole", "post", "traffic_sign", "traffic_light")


def _import_lanelet2(path):
    try:
        import lanelet2.io
        import lanelet2.projection
    except ImportError as e:
        raise MapError(f"{path}: the lanelet2 Python package is not importable ({e}); run `make setup` and source "
                       "the workspace") from None
    return lanelet2.io, lanelet2.projection


def _attribute(attributes, key):
    return str(attributes[key]) if key in attributes else ""


def _height_m(attributes, path, element_id):
    text = _attribute(attributes, "height")
    if not text:
        return 0.0
    try:
        height = float(text)
    except ValueError:
        raise MapError(f"{path}: element {element_id} has a non-numeric height '{text}'") from None
    if not math.isfinite(height):
        raise MapError(f"{path}: element {element_id} has a non-finite height '{text}'")
    return height


def line_string_centre(points):
    """The point at half the arc length of a polyline (N, 3); the single point when N == 1."""
    if len(points) == 1:
        return points[0].copy()
    seg_len = np.linalg.norm(np.diff(points, axis=0), axis=1)
    total = seg_len.sum()
    if total <= 0.0:
        return points[0].copy()
    s = np.concatenate(([0.0], np.cumsum(seg_len)))
    half = 0.5 * total
    i = min(int(np.searchsorted(s, half, side="right")) - 1, len(seg_len) - 1)
    t = (half - s[i]) / seg_len[i] if seg_len[i] > 0 else 0.0
    return points[i] + t * (points[i + 1] - points[i])


def load_lanelet2(path, projection="utm", origin=None):
    """Loads a Lanelet2 OSM file; origin = (lat [deg], lon [deg], alt [m]). Raises MapError on every failure.

    z follows the package convention for both projections: altitude minus the origin altitude ("utm": lanelet2's
    UtmProjector keeps the raw `ele`, so the origin altitude is subtracted here; "local_cartesian": ENU up).
    """
    if origin is None:
        raise MapError(f"{path}: a Lanelet2 map needs an origin (origin_latitude, origin_longitude)")
    lat, lon, alt = check_origin(path, projection, origin)
    if not os.path.isfile(path):
        raise MapError(f"{path}: no such map file")
    if not os.access(path, os.R_OK):
        raise MapError(f"{path}: map file is not readable")
    ll_io, ll_projection = _import_lanelet2(path)
    ll_origin = ll_io.Origin(lat, lon, alt)
    if projection == "utm":
        projector = ll_projection.UtmProjector(ll_origin)
        z_offset = -alt
    else:
        projector = ll_projection.LocalCartesianProjector(ll_origin)
        z_offset = 0.0
    try:
        ll_map = ll_io.load(path, projector)
    except Exception as e:  # lanelet2 raises RuntimeError for parse errors; any failure here is the file's
        reason = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise MapError(f"{path}: not a valid Lanelet2 OSM map ({reason})") from None

    polylines, landmarks = [], []
    for ls in ll_map.lineStringLayer:
        pts = np.array([(p.x, p.y, p.z + z_offset) for p in ls], dtype=float).reshape(-1, 3)
        if len(pts) == 0:
            continue
        kind, subtype = _attribute(ls.attributes, "type"), _attribute(ls.attributes, "subtype")
        if kind in LANDMARK_LINE_STRING_TYPES:
            centre = line_string_centre(pts)
            centre[2] += 0.5 * _height_m(ls.attributes, path, ls.id)
            landmarks.append(Landmark(int(ls.id), kind, subtype, centre))
        else:
            polylines.append(Polyline(int(ls.id), kind, subtype, pts))
    for p in ll_map.pointLayer:
        kind = _attribute(p.attributes, "type")
        if kind in LANDMARK_POINT_TYPES:
            z = p.z + z_offset + 0.5 * _height_m(p.attributes, path, p.id)
            landmarks.append(Landmark(int(p.id), kind, _attribute(p.attributes, "subtype"), (p.x, p.y, z)))
    # Lanelet2 layers iterate in hash order; sort by id so loads are reproducible.
    polylines.sort(key=lambda e: e.id)
    landmarks.sort(key=lambda e: e.id)
    return HdMapData(projection, lat, lon, alt, polylines, landmarks)
