"""HdMapData <-> dkff_localization/HdMap, and HdMapData -> visualization_msgs/MarkerArray for rviz."""
import numpy as np
import rospy
from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from dkff_localization.msg import HdMap, MapLandmark, MapPolyline

from .model import HdMapData, Landmark, Polyline

# RGBA per element type; lane markings white/yellow as painted, borders grey, stop lines red.
_COLOURS = {
    "line_thin": (1.0, 1.0, 1.0, 1.0), "line_thick": (1.0, 1.0, 1.0, 1.0),
    "stop_line": (1.0, 0.15, 0.1, 1.0), "pedestrian_marking": (1.0, 0.85, 0.1, 1.0),
    "zebra_marking": (1.0, 0.85, 0.1, 1.0), "bike_marking": (0.2, 0.6, 1.0, 1.0),
    "curbstone": (0.6, 0.6, 0.6, 1.0), "road_border": (0.45, 0.45, 0.45, 1.0),
    "guard_rail": (0.75, 0.75, 0.8, 1.0), "fence": (0.55, 0.4, 0.25, 1.0), "wall": (0.5, 0.35, 0.3, 1.0),
    "virtual": (0.2, 0.9, 0.9, 0.5),
    "traffic_sign": (0.1, 0.3, 1.0, 1.0), "traffic_light": (0.1, 0.8, 0.2, 1.0),
    "pole": (0.8, 0.8, 0.8, 1.0), "post": (0.8, 0.8, 0.8, 1.0),
}
_DEFAULT_COLOUR = (0.9, 0.3, 0.9, 1.0)
_LINE_WIDTH_M = {"line_thick": 0.3, "line_thin": 0.15, "stop_line": 0.3}
_DEFAULT_LINE_WIDTH_M = 0.1
# Marker shape and size [m] per landmark type.
_LANDMARK_SHAPES = {
    "traffic_sign": (Marker.CUBE, (0.6, 0.6, 0.6)),
    "traffic_light": (Marker.CUBE, (0.35, 0.35, 1.0)),
    "pole": (Marker.CYLINDER, (0.2, 0.2, 2.0)),
    "post": (Marker.CYLINDER, (0.2, 0.2, 1.0)),
}
_DEFAULT_LANDMARK_SHAPE = (Marker.SPHERE, (0.5, 0.5, 0.5))
_LABEL_HEIGHT_M = 0.5


def _points(array):
    return [Point(x, y, z) for x, y, z in np.asarray(array, dtype=float).reshape(-1, 3).tolist()]


def polyline_to_msg(polyline):
    return MapPolyline(id=int(polyline.id), type=polyline.type, subtype=polyline.subtype,
                       points=_points(polyline.points))


def landmark_to_msg(landmark):
    x, y, z = (float(v) for v in landmark.position)
    return MapLandmark(id=int(landmark.id), type=landmark.type, subtype=landmark.subtype, position=Point(x, y, z))


def to_msg(hd_map, frame_id="map", stamp=None, polyline_msgs=None, landmark_msgs=None):
    """The HdMap message of `hd_map`; pre-converted element messages may be passed to avoid re-conversion."""
    msg = HdMap()
    msg.header.frame_id = frame_id
    msg.header.stamp = stamp if stamp is not None else rospy.Time()
    msg.projection = hd_map.projection
    msg.origin_latitude = float(hd_map.origin_latitude)
    msg.origin_longitude = float(hd_map.origin_longitude)
    msg.origin_altitude = float(hd_map.origin_altitude)
    msg.polylines = polyline_msgs if polyline_msgs is not None else [polyline_to_msg(p) for p in hd_map.polylines]
    msg.landmarks = landmark_msgs if landmark_msgs is not None else [landmark_to_msg(m) for m in hd_map.landmarks]
    return msg


def from_msg(msg):
    """HdMapData from an HdMap message (the inverse of to_msg)."""
    polylines = [Polyline(p.id, p.type, p.subtype, [(q.x, q.y, q.z) for q in p.points]) for p in msg.polylines]
    landmarks = [Landmark(m.id, m.type, m.subtype, (m.position.x, m.position.y, m.position.z))
                 for m in msg.landmarks]
    return HdMapData(msg.projection, msg.origin_latitude, msg.origin_longitude, msg.origin_altitude,
                     polylines, landmarks)


def colour_of(element_type):
    return ColorRGBA(*_COLOURS.get(element_type, _DEFAULT_COLOUR))


def _marker(frame_id, stamp, ns, marker_id, marker_type):
    m = Marker()
    m.header.frame_id = frame_id
    m.header.stamp = stamp
    m.ns = ns
    m.id = marker_id
    m.type = marker_type
    m.action = Marker.ADD
    m.pose.orientation.w = 1.0
    return m


def to_markers(hd_map, frame_id="map", stamp=None):
    """Markers: a DELETEALL first (clears a previous server's markers), then per polyline a LINE_STRIP (POINTS
    for a single point) in namespace 'polyline/<type>', per landmark a shape in 'landmark/<type>' and a TEXT
    label '<type> <subtype> #<id>' in 'landmark_label'. Marker ids count up per namespace (Lanelet2 ids do not fit
    the int32 marker id; the label carries them)."""
    stamp = stamp if stamp is not None else rospy.Time()
    clear = Marker()
    clear.header.frame_id = frame_id
    clear.action = Marker.DELETEALL
    markers = [clear]
    counters = {}

    def next_id(ns):
        counters[ns] = counters.get(ns, -1) + 1
        return counters[ns]

    for p in hd_map.polylines:
        ns = "polyline/" + (p.type or "untyped")
        kind = Marker.LINE_STRIP if len(p.points) >= 2 else Marker.POINTS
        m = _marker(frame_id, stamp, ns, next_id(ns), kind)
        width = _LINE_WIDTH_M.get(p.type, _DEFAULT_LINE_WIDTH_M)
        m.scale.x = m.scale.y = width
        m.color = colour_of(p.type)
        m.points = _points(p.points)
        markers.append(m)
    for lm in hd_map.landmarks:
        x, y, z = (float(v) for v in lm.position)
        ns = "landmark/" + (lm.type or "untyped")
        shape, size = _LANDMARK_SHAPES.get(lm.type, _DEFAULT_LANDMARK_SHAPE)
        m = _marker(frame_id, stamp, ns, next_id(ns), shape)
        m.pose.position = Point(x, y, z)
        m.scale.x, m.scale.y, m.scale.z = size
        m.color = colour_of(lm.type)
        markers.append(m)
        label = _marker(frame_id, stamp, "landmark_label", next_id("landmark_label"), Marker.TEXT_VIEW_FACING)
        label.pose.position = Point(x, y, z + 0.5 * size[2] + _LABEL_HEIGHT_M)
        label.scale.z = _LABEL_HEIGHT_M
        label.color = ColorRGBA(1.0, 1.0, 1.0, 1.0)
        label.text = " ".join(t for t in (lm.type, lm.subtype, f"#{lm.id}") if t)
        markers.append(label)
    return MarkerArray(markers=markers)
