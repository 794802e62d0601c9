"""Helpers shared by the localizer's rostest checks (imported from test/ros, not a node)."""
import math
import time

import numpy as np

WGS84_A = 6378137.0
WGS84_F = 1.0 / 298.257223563


def enu_to_geodetic(east_m, north_m, up_m, lat0_deg, lon0_deg, alt0_m):
    """ENU offsets from an origin -> (lat, lon, alt), on the tangent plane with the WGS84 radii of curvature.

    The error against GeographicLib's LocalCartesian is below 1 mm within 200 m of the origin (second-order
    terms east^2 / (2 R)), far below the GPS noise the tests use.
    """
    e2 = WGS84_F * (2.0 - WGS84_F)
    lat0 = math.radians(lat0_deg)
    s = math.sin(lat0)
    n_radius = WGS84_A / math.sqrt(1.0 - e2 * s * s)          # prime vertical
    m_radius = n_radius * (1.0 - e2) / (1.0 - e2 * s * s)      # meridian
    lat = lat0_deg + math.degrees(north_m / (m_radius + alt0_m))
    lon = lon0_deg + math.degrees(east_m / ((n_radius + alt0_m) * math.cos(lat0)))
    return lat, lon, alt0_m + up_m


def yaw_of(q):
    """Yaw [rad] of a geometry_msgs quaternion."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def wait_for(predicate, timeout_s, period_s=0.05):
    """Polls predicate() on the wall clock until it is true or timeout_s passes; returns its last value."""
    deadline = time.time() + timeout_s
    value = predicate()
    while not value and time.time() < deadline:
        time.sleep(period_s)
        value = predicate()
    return value


# base_link -> camera_optical: z forward, x right, y down (REP-103 optical frame).
R_BASE_OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


def hesse_line(a_map, b_map, base_xy_yaw, camera_in_base, fx, fy, cx, cy):
    """Image line (rho >= 0, gamma) of the map segment a-b seen by a camera on a vehicle on flat ground.

    Projects both endpoints with the pinhole model, joins them (l = p1 x p2) and writes the line as
    (u - cx) cos(gamma) + (v - cy) sin(gamma) = rho, the ImageLine convention. Also returns the endpoints.
    """
    x, y, yaw = base_xy_yaw
    R_map_base = np.array([[math.cos(yaw), -math.sin(yaw), 0.0], [math.sin(yaw), math.cos(yaw), 0.0],
                           [0.0, 0.0, 1.0]])
    R_map_cam = R_map_base @ R_BASE_OPTICAL
    t_map_cam = np.array([x, y, 0.0]) + R_map_base @ np.asarray(camera_in_base)
    pixels = []
    for p in (a_map, b_map):
        pc = R_map_cam.T @ (np.asarray(p) - t_map_cam)
        assert pc[2] > 0.1, "test segment must be in front of the camera"
        pixels.append(np.array([fx * pc[0] / pc[2] + cx, fy * pc[1] / pc[2] + cy, 1.0]))
    a, b, c = np.cross(pixels[0], pixels[1])
    norm = math.hypot(a, b)
    rho = -(c + a * cx + b * cy) / norm
    gamma = math.atan2(b, a)
    if rho < 0.0:
        rho, gamma = -rho, gamma + math.pi
    gamma = math.atan2(math.sin(gamma), math.cos(gamma))
    return rho, gamma, [pixels[0][0], pixels[0][1], pixels[1][0], pixels[1][1]]


class LocalizerWatch:
    """The localizer's outputs as a test sees them: the newest odometry/filtered and the newest ~local_filters
    status per input (rospy must be initialized)."""

    def __init__(self, node="/dkff_localization"):
        import threading
        import rospy
        from dkff_localization.msg import LocalFilterStatusArray
        from nav_msgs.msg import Odometry
        self.lock = threading.Lock()
        self.last = None
        self.status = {}
        rospy.Subscriber("odometry/filtered", Odometry, self._on_odom, queue_size=100)
        rospy.Subscriber(node + "/local_filters", LocalFilterStatusArray, self._on_status, queue_size=10)

    def _on_odom(self, msg):
        with self.lock:
            self.last = msg

    def _on_status(self, msg):
        with self.lock:
            self.status = {f.name: f for f in msg.filters}

    def estimate(self):
        """(x, y, yaw) of the newest output, None before the first."""
        with self.lock:
            m = self.last
        if m is None:
            return None
        p = m.pose.pose.position
        return p.x, p.y, yaw_of(m.pose.pose.orientation)

    def counter(self, name, field):
        """A field of input `name`'s newest status; -1 before the first status."""
        with self.lock:
            f = self.status.get(name)
        return getattr(f, field) if f is not None else -1
