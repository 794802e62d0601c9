"""The package's own YAML map format (map-frame metres), for synthetic and hand-made maps:

    projection: utm            # or local_cartesian
    origin: {latitude: 49.0, longitude: 8.4, altitude: 0.0}
    polylines:
      - {id: 1001, type: line_thin, subtype: dashed, points: [[x, y, z], ...]}
    landmarks:
      - {id: 5001, type: traffic_sign, subtype: de206, position: [x, y, z]}

`projection` and `origin` may be left out only when the caller supplies them; `subtype` is optional.
"""
import json
import os

import numpy as np
import yaml

from .model import PROJECTIONS, HdMapData, Landmark, MapError, Polyline, check_origin

_Loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def _read_yaml(path):
    if not os.path.isfile(path):
        raise MapError(f"{path}: no such map file")
    try:
        with open(path, "rb") as f:
            return yaml.load(f, Loader=_Loader)
    except OSError as e:
        raise MapError(f"{path}: cannot read map file ({e.strerror})") from None
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise MapError(f"{path}: malformed YAML{where}: {problem}") from None


def _element_id(entry, what, path, seen):
    raw = entry.get("id")
    if isinstance(raw, bool) or not isinstance(raw, int) or raw < 0 or raw >= 2 ** 64:
        raise MapError(f"{path}: {what} id {raw!r} is not an integer in [0, 2^64)")
    if raw in seen:
        raise MapError(f"{path}: duplicate {what} id {raw}")
    seen.add(raw)
    return raw


def _text(entry, key, what, element_id, path, required):
    value = entry.get(key, None)
    if value is None:
        if required:
            raise MapError(f"{path}: {what} {element_id} has no '{key}'")
        return ""
    if isinstance(value, (dict, list)):
        raise MapError(f"{path}: {what} {element_id} has a non-scalar '{key}'")
    return str(value)


def _coordinates(value, shape, what, element_id, path):
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise MapError(f"{path}: {what} {element_id} has non-numeric coordinates") from None
    ok = arr.ndim == len(shape) and all(s is None or s == n for s, n in zip(shape, arr.shape))
    if not ok or arr.size == 0:
        expected = "[[x, y, z], ...]" if len(shape) == 2 else "[x, y, z]"
        raise MapError(f"{path}: {what} {element_id} coordinates must be {expected}")
    if not np.all(np.isfinite(arr)):
        raise MapError(f"{path}: {what} {element_id} has a non-finite coordinate")
    return arr


def _entries(doc, key, path):
    entries = doc.get(key)
    if entries is None:
        return []
    if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries):
        raise MapError(f"{path}: '{key}' must be a list of mappings")
    return entries


def load_yaml(path, projection=None, origin=None):
    """Loads a YAML map; `projection` / `origin` (lat, lon, alt) override the file's. Raises MapError."""
    doc = _read_yaml(path)
    if doc is None:
        doc = {}
    if not isinstance(doc, dict):
        raise MapError(f"{path}: the top level must be a mapping with polylines and landmarks")
    projection = projection if projection is not None else doc.get("projection")
    if projection is None:
        raise MapError(f"{path}: no 'projection' in the file and none given")
    if projection not in PROJECTIONS:
        raise MapError(f"{path}: unknown projection '{projection}' (expected utm or local_cartesian)")
    if origin is None:
        o = doc.get("origin")
        if not isinstance(o, dict) or "latitude" not in o or "longitude" not in o:
            raise MapError(f"{path}: no 'origin' {{latitude, longitude[, altitude]}} in the file and none given")
        origin = (o["latitude"], o["longitude"], o.get("altitude", 0.0))
    lat, lon, alt = check_origin(path, projection, origin)

    polylines, seen = [], set()
    for e in _entries(doc, "polylines", path):
        pid = _element_id(e, "polyline", path, seen)
        pts = _coordinates(e.get("points"), (None, 3), "polyline", pid, path)
        polylines.append(Polyline(pid, _text(e, "type", "polyline", pid, path, True),
                                  _text(e, "subtype", "polyline", pid, path, False), pts))
    landmarks, seen = [], set()
    for e in _entries(doc, "landmarks", path):
        lid = _element_id(e, "landmark", path, seen)
        pos = _coordinates(e.get("position"), (3,), "landmark", lid, path)
        landmarks.append(Landmark(lid, _text(e, "type", "landmark", lid, path, True),
                                  _text(e, "subtype", "landmark", lid, path, False), pos))
    return HdMapData(projection, lat, lon, alt, polylines, landmarks)


def _number(x):
    # repr() round-trips a float exactly; YAML 1.1 (PyYAML) only reads exponents with a '.' as floats.
    s = repr(float(x))
    if "e" in s and "." not in s:
        s = s.replace("e", ".0e")
    return s


def _xyz(p):
    return "[" + ", ".join(_number(v) for v in p) + "]"


def save_yaml(hd_map, path):
    """Writes `hd_map` in the YAML map format (one element per line, floats exact). Raises MapError."""
    hd_map.validate(path)
    if hd_map.projection not in PROJECTIONS:
        raise MapError(f"{path}: unknown projection '{hd_map.projection}' (expected utm or local_cartesian)")
    # json.dumps gives quoted scalars that YAML reads back as strings (e.g. subtype "30" stays a string).
    lines = [f"projection: {hd_map.projection}",
             f"origin: {{latitude: {_number(hd_map.origin_latitude)}, longitude: {_number(hd_map.origin_longitude)}, "
             f"altitude: {_number(hd_map.origin_altitude)}}}",
             "polylines:" if hd_map.polylines else "polylines: []"]
    for p in hd_map.polylines:
        pts = ", ".join(_xyz(q) for q in p.points)
        lines.append(f"  - {{id: {int(p.id)}, type: {json.dumps(p.type)}, subtype: {json.dumps(p.subtype)}, "
                     f"points: [{pts}]}}")
    lines.append("landmarks:" if hd_map.landmarks else "landmarks: []")
    for m in hd_map.landmarks:
        lines.append(f"  - {{id: {int(m.id)}, type: {json.dumps(m.type)}, subtype: {json.dumps(m.subtype)}, "
                     f"position: {_xyz(m.position)}}}")
    try:
        with open(path, "w", encoding="utf-8") as f:
            f.write("\n".join(lines) + "\n")
    except OSError as e:
        raise MapError(f"{path}: cannot write map file ({e.strerror})") from None
