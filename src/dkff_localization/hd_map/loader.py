"""load_map(): one entry point for every map format, with type filtering and an optional elevation profile."""
import os

from .lanelet2_loader import load_lanelet2
from .model import MapError
from .yaml_loader import load_yaml

# A camera or lidar cannot see a virtual line (a lane boundary with no paint), so they are not served unless
# asked for by name in `types`.
DEFAULT_EXCLUDED_TYPES = ("virtual",)


def _check_types(path, types):
    if types is None:
        return []
    if isinstance(types, str) or not all(isinstance(t, str) for t in types):
        raise MapError(f"{path}: types must be a list of type names, got {types!r}")
    return list(types)


def load_map(path, projection=None, origin=None, types=None, elevation=None):
    """Loads a map by its extension: .osm (Lanelet2) or .yaml/.yml (the package's format).

    projection: "utm" | "local_cartesian"; None = the YAML file's own, "utm" for Lanelet2.
    origin: (latitude [deg], longitude [deg], altitude [m]); None = the YAML file's own (required for .osm).
    types: element types to keep; None or empty = every type except DEFAULT_EXCLUDED_TYPES.
    elevation: optional vectorized callable (x [m], y [m]) -> dz [m] added to the z of every point.
    Raises MapError with a one-line message naming the file and the problem.
    """
    path = os.fspath(path)
    wanted = _check_types(path, types)
    ext = os.path.splitext(path)[1].lower()
    if ext == ".osm":
        hd_map = load_lanelet2(path, projection if projection is not None else "utm", origin)
    elif ext in (".yaml", ".yml"):
        hd_map = load_yaml(path, projection, origin)
    else:
        raise MapError(f"{path}: unknown map format '{ext}' (expected .osm, .yaml or .yml)")
    keep = (lambda t: t in wanted) if wanted else (lambda t: t not in DEFAULT_EXCLUDED_TYPES)
    hd_map.polylines = [p for p in hd_map.polylines if keep(p.type)]
    hd_map.landmarks = [m for m in hd_map.landmarks if keep(m.type)]
    if elevation is not None:
        try:
            hd_map = hd_map.with_elevation(elevation)
        except MapError:
            raise
        except Exception as e:  # a user-supplied profile: report, do not crash
            raise MapError(f"{path}: the elevation profile failed ({type(e).__name__}: {e})") from None
    hd_map.validate(path)
    return hd_map


def elevation_from_dict(config, source):
    """The `height(x, y)` of dkff_localization.sim.elevation.ElevationProfile.from_dict(config)."""
    if not isinstance(config, dict):
        raise MapError(f"{source}: the elevation parameter must be a dict, got {config!r}")
    try:
        from dkff_localization.sim.elevation import ElevationProfile
    except ImportError as e:
        raise MapError(f"{source}: elevation given but dkff_localization.sim.elevation is unavailable ({e})") \
            from None
    try:
        return ElevationProfile.from_dict(config).height
    except Exception as e:  # the profile validates its own parameters; report them as a map problem
        raise MapError(f"{source}: invalid elevation profile ({type(e).__name__}: {e})") from None
