"""Markers and paths for rviz of what rviz cannot show by itself: GPS fixes (WGS84) in the map frame, 3D-sensor
detections (a package message), the map elements the camera detections refer to, and trails of the estimate
and the ground truth. Pure conversions; the rospy node is nodes/viz_helper."""
import collections
import math

from geometry_msgs.msg import Point, PoseStamped
from nav_msgs.msg import Path
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker

GPS_COLOUR = ColorRGBA(0.7, 0.5, 1.0, 1.0)           # violet (orange is the estimate, green the truth)
LIDAR_COLOUR = ColorRGBA(0.0, 1.0, 1.0, 1.0)          # cyan
CAMERA_COLOUR = ColorRGBA(1.0, 0.0, 1.0, 1.0)         # magenta: map elements seen by the camera


def _finite(*values):
    return all(math.isfinite(v) for v in values)


def _marker(frame_id, stamp, ns, kind, scale_m, colour):
    m = Marker()
    m.header.frame_id = frame_id
    m.header.stamp = stamp
    m.ns = ns
    m.type = kind
    m.action = Marker.ADD
    m.pose.orientation.w = 1.0
    m.scale.x = m.scale.y = m.scale.z = scale_m
    m.color = colour
    return m


def gps_fixes_marker(points_map_m, stamp, frame_id="map", scale_m=0.6):
    """The recent GPS fixes (already projected into the map frame) as spheres."""
    m = _marker(frame_id, stamp, "gps_fixes", Marker.SPHERE_LIST, scale_m, GPS_COLOUR)
    m.points = [Point(*p) for p in points_map_m if _finite(*p)]
    return m


def point_detections_marker(msg, scale_m=0.5):
    """A PointDetectionArray as spheres in its own sensor frame (rviz applies the TF)."""
    m = _marker(msg.header.frame_id, msg.header.stamp, "lidar_detections", Marker.SPHERE_LIST, scale_m,
                LIDAR_COLOUR)
    m.points = [Point(d.position.x, d.position.y, d.position.z) for d in msg.detections
                if _finite(d.position.x, d.position.y, d.position.z)]
    m.lifetime.secs = 1    # a detection shown longer than a second would be stale
    return m


def seen_map_elements_marker(map_msg, polyline_ids, landmark_ids, stamp, width_m=0.06):
    """The map polylines (camera lane lines) and landmarks (camera points) that carry a detection's map_id:
    a camera measures pixels, so the association is what can be shown in 3D. Drawn thinner than a lane
    marking (0.15 m) so that the map stays visible around it. Detections without map_id
    (0) have nothing to show."""
    m = _marker(map_msg.header.frame_id or "map", stamp, "camera_detections", Marker.LINE_LIST, width_m,
                CAMERA_COLOUR)
    for line in map_msg.polylines:
        if line.id in polyline_ids:
            for a, b in zip(line.points[:-1], line.points[1:]):
                m.points += [Point(a.x, a.y, a.z + 0.05), Point(b.x, b.y, b.z + 0.05)]
    for lm in map_msg.landmarks:
        if lm.id in landmark_ids:
            p = lm.position     # a vertical bar through the landmark
            m.points += [Point(p.x, p.y, p.z - 1.5), Point(p.x, p.y, p.z + 1.5)]
    m.lifetime.secs = 1
    return m


class Trail:
    """The last max_poses poses of an Odometry topic as a nav_msgs/Path, thinned to one per min_step_m."""

    def __init__(self, max_poses=2000, min_step_m=0.5):
        self.poses = collections.deque(maxlen=max_poses)
        self.min_step_m = min_step_m
        self.frame_id = "map"

    def add(self, odom):
        p = odom.pose.pose.position
        if not _finite(p.x, p.y, p.z):
            return
        if self.poses and odom.header.stamp < self.poses[-1].header.stamp:
            self.poses.clear()      # time jumped back (bag loop, simulator restart)
        if self.poses:
            last = self.poses[-1].pose.position
            if math.hypot(p.x - last.x, p.y - last.y) < self.min_step_m:
                return
        ps = PoseStamped()
        ps.header = odom.header
        ps.pose = odom.pose.pose
        self.frame_id = odom.header.frame_id or "map"
        self.poses.append(ps)

    def path(self, stamp):
        out = Path()
        out.header.frame_id = self.frame_id
        out.header.stamp = stamp
        out.poses = list(self.poses)
        return out
