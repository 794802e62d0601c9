"""The map server's logic (the rospy node nodes/map_server is a thin wrapper): parameters -> map -> topics."""
import math

import rospy
from visualization_msgs.msg import MarkerArray

from dkff_localization.msg import HdMap
from dkff_localization.srv import GetMapRegion, GetMapRegionResponse

from . import conversion
from .loader import elevation_from_dict, load_map
from .model import MapError
from .spatial_index import SpatialIndex

DEFAULT_FRAME_ID = "map"
DEFAULT_CELL_SIZE_M = 25.0


def _unset(value):
    return value is None or (isinstance(value, str) and value.strip() == "")


def _number(params, key, source):
    value = params.get(key)
    if _unset(value):
        return None
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise MapError(f"{source}: parameter ~{key} must be a number, got {value!r}") from None
    if not math.isfinite(number):
        raise MapError(f"{source}: parameter ~{key} must be finite, got {value!r}")
    return number


def load_args_from_params(params):
    """(map_file, load_map keyword arguments, frame_id, cell_size_m) from the node's private parameters (a dict).

    Empty strings count as unset, so that launch arguments can default to "". Raises MapError.
    """
    map_file = params.get("map_file")
    if _unset(map_file):
        raise MapError("~map_file: required parameter not set (path to a .osm or .yaml map)")
    map_file = str(map_file)
    projection = params.get("projection")
    projection = None if _unset(projection) else str(projection).strip()
    lat = _number(params, "origin_latitude", map_file)
    lon = _number(params, "origin_longitude", map_file)
    alt = _number(params, "origin_altitude", map_file)
    origin = None
    if lat is not None or lon is not None:
        if lat is None or lon is None:
            raise MapError(f"{map_file}: ~origin_latitude and ~origin_longitude must be given together")
        origin = (lat, lon, alt if alt is not None else 0.0)
    elif alt is not None:
        raise MapError(f"{map_file}: ~origin_altitude needs ~origin_latitude and ~origin_longitude")
    types = params.get("types")
    if _unset(types):
        types = []
    elif isinstance(types, str):  # "line_thin, stop_line" from a launch argument
        types = [t for t in types.replace(",", " ").split() if t]
    elif not isinstance(types, list) or not all(isinstance(t, str) for t in types):
        raise MapError(f"{map_file}: parameter ~types must be a list of type names, got {types!r}")
    elevation = None
    if not _unset(params.get("elevation")):
        elevation = elevation_from_dict(params["elevation"], map_file)
    frame_id = params.get("frame_id")
    frame_id = DEFAULT_FRAME_ID if _unset(frame_id) else str(frame_id)
    cell = _number(params, "index_cell_size", map_file)
    cell = DEFAULT_CELL_SIZE_M if cell is None else cell
    if cell <= 0.0:
        raise MapError(f"{map_file}: parameter ~index_cell_size must be > 0 [m], got {cell}")
    kwargs = {"projection": projection, "origin": origin, "types": types, "elevation": elevation}
    return map_file, kwargs, frame_id, cell


class MapServer:
    """Publishes the latched `map` and `map_markers` and serves `get_map_region` from a SpatialIndex."""

    def __init__(self, params):
        self.map_file, kwargs, self.frame_id, cell = load_args_from_params(params)
        self.hd_map = load_map(self.map_file, **kwargs)
        self.index = SpatialIndex(self.hd_map, cell)
        # Element messages are converted once; region responses reuse them.
        self._polyline_msgs = [conversion.polyline_to_msg(p) for p in self.hd_map.polylines]
        self._landmark_msgs = [conversion.landmark_to_msg(m) for m in self.hd_map.landmarks]

    def start(self):
        stamp = rospy.Time.now()
        if self.hd_map.is_empty():
            rospy.logwarn(f"map_server: {self.map_file}: the map is empty (no elements of the served types); "
                          "serving it empty")
        self._map_pub = rospy.Publisher("map", HdMap, queue_size=1, latch=True)
        self._marker_pub = rospy.Publisher("map_markers", MarkerArray, queue_size=1, latch=True)
        self._map_pub.publish(conversion.to_msg(self.hd_map, self.frame_id, stamp, self._polyline_msgs,
                                                self._landmark_msgs))
        self._marker_pub.publish(conversion.to_markers(self.hd_map, self.frame_id, stamp))
        self._service = rospy.Service("get_map_region", GetMapRegion, self.handle_region)
        rospy.loginfo(f"map_server: serving {self.map_file} ({self.hd_map.projection}, origin "
                      f"{self.hd_map.origin_latitude}, {self.hd_map.origin_longitude}, "
                      f"{self.hd_map.origin_altitude}): {len(self.hd_map.polylines)} polylines, "
                      f"{len(self.hd_map.landmarks)} landmarks, {self.hd_map.num_points} points")

    def handle_region(self, request):
        try:
            poly_idx, lm_idx = self.index.query((request.center.x, request.center.y), request.radius)
        except ValueError as e:
            # rospy turns the exception into a failed call with this message for the caller.
            raise rospy.ServiceException(str(e)) from None
        region = self.hd_map.subset(poly_idx, lm_idx)
        msg = conversion.to_msg(region, self.frame_id, rospy.Time.now(),
                                [self._polyline_msgs[i] for i in poly_idx],
                                [self._landmark_msgs[i] for i in lm_idx])
        return GetMapRegionResponse(map=msg)
