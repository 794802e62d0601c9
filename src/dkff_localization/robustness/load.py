"""Load generator and recorder: a vehicle driving straight at constant speed past a dense field of landmarks,
published on wall time at 1 kHz IMU and 30 Hz camera frames of 200 image points (plus GPS, odometry,
CameraInfo, the map and the static TF), while the localizer's receive counts (/diagnostics), fused counts
(~local_filters), fusion lag and CPU are recorded (docs/ROBUSTNESS.md)."""
import math
import threading
import time

import numpy as np
import rosgraph
import rospy
import tf2_ros
from diagnostic_msgs.msg import DiagnosticArray
from dkff_localization.msg import HdMap, ImagePoint, ImagePointArray, LocalFilterStatusArray, MapLandmark
from geometry_msgs.msg import Point, TransformStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, Imu, NavSatFix, NavSatStatus

from .process_stats import ProcessSampler, node_pid
from .soak import fusion_lag_s

ORIGIN = (49.0, 8.4, 100.0)            # local_cartesian origin [deg, deg, m]
FX, FY, CX, CY, WIDTH, HEIGHT = 800.0, 800.0, 640.0, 360.0, 1280, 720
CAMERA_IN_BASE = np.array([1.5, 0.0, 1.4])
R_BASE_OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])  # optical z = base x
GPS_IN_BASE = (1.0, 0.0, 1.5)
G = 9.80665


def enu_to_geodetic(e, n, u):
    """Tangent-plane inverse of ENU at ORIGIN (WGS84 radii; error of a few cm within a kilometre)."""
    a, f = 6378137.0, 1.0 / 298.257223563
    e2 = f * (2.0 - f)
    lat0 = math.radians(ORIGIN[0])
    w = math.sqrt(1.0 - e2 * math.sin(lat0) ** 2)
    r_n, r_m = a / w, a * (1.0 - e2) / w ** 3
    return (ORIGIN[0] + math.degrees(n / r_m), ORIGIN[1] + math.degrees(e / (r_n * math.cos(lat0))),
            ORIGIN[2] + u)


def landmark_field(length_m):
    """Landmarks every 2 m along x on six lines beside the road at three heights: (N, 3) [m]."""
    xs = np.arange(-20.0, length_m + 200.0, 2.0)
    ys, zs = [-12.0, -8.0, -5.0, 5.0, 8.0, 12.0], [1.0, 3.0, 5.0]
    return np.array([(x, y, z) for x in xs for y in ys for z in zs])


class LoadGenerator:
    def __init__(self, imu_hz=1000.0, camera_hz=30.0, detections=200, speed_mps=10.0, duration_s=30.0,
                 pixel_sigma=1.0, seed=1):
        self.imu_hz, self.camera_hz, self.detections = imu_hz, camera_hz, detections
        self.speed, self.duration = speed_mps, duration_s
        self.pixel_sigma = pixel_sigma
        self.rng = np.random.RandomState(seed)
        self.landmarks = landmark_field(speed_mps * duration_s)
        self.published = {"imu": 0, "camera": 0, "gps": 0, "odometry": 0}
        self.short_frames = 0   # camera frames with fewer than `detections` points in view
        self.camera_times = []  # time.monotonic() of each camera frame published
        self.pubs = {
            "imu": rospy.Publisher("imu/data", Imu, queue_size=1000),
            "camera": rospy.Publisher("camera/landmarks", ImagePointArray, queue_size=100),
            "gps": rospy.Publisher("gps/fix", NavSatFix, queue_size=10),
            "odometry": rospy.Publisher("wheel/odom", Odometry, queue_size=100),
        }
        self.info_pub = rospy.Publisher("camera/camera_info", CameraInfo, queue_size=1, latch=True)
        self.map_pub = rospy.Publisher("map", HdMap, queue_size=1, latch=True)
        self.static_tf = tf2_ros.StaticTransformBroadcaster()

    def publish_static(self):
        tfs = []
        for child, xyz, q in (("gps", GPS_IN_BASE, (1, 0, 0, 0)), ("imu", (0.0, 0.0, 0.3), (1, 0, 0, 0)),
                              ("camera_optical", CAMERA_IN_BASE, (0.5, -0.5, 0.5, -0.5))):
            t = TransformStamped()
            t.header.stamp = rospy.Time.now()
            t.header.frame_id, t.child_frame_id = "base_link", child
            t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = xyz
            t.transform.rotation.w, t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z = q
            tfs.append(t)
        self.static_tf.sendTransform(tfs)
        m = HdMap(projection="local_cartesian", origin_latitude=ORIGIN[0], origin_longitude=ORIGIN[1],
                  origin_altitude=ORIGIN[2])
        m.header.frame_id = "map"
        m.landmarks = [MapLandmark(id=i + 1, type="pole", subtype="", position=Point(*p))
                       for i, p in enumerate(self.landmarks)]
        self.map_pub.publish(m)
        info = CameraInfo(width=WIDTH, height=HEIGHT, distortion_model="plumb_bob", D=[0.0] * 5)
        info.header.frame_id = "camera_optical"
        info.K = [FX, 0, CX, 0, FY, CY, 0, 0, 1]
        info.R = [1, 0, 0, 0, 1, 0, 0, 0, 1]
        info.P = [FX, 0, CX, 0, 0, FY, CY, 0, 0, 0, 1, 0]
        self.info_pub.publish(info)

    # --- messages at time t [s] of the drive (x = speed t, y = 0, yaw = 0, flat) ---------------------------
    def imu(self, stamp):
        m = Imu()
        m.header.stamp, m.header.frame_id = stamp, "imu"
        m.orientation_covariance[0] = -1.0
        m.angular_velocity.z = self.rng.normal(0.0, 0.002)
        m.linear_acceleration.z = G + self.rng.normal(0.0, 0.05)
        m.angular_velocity_covariance = [4e-6, 0, 0, 0, 4e-6, 0, 0, 0, 4e-6]
        m.linear_acceleration_covariance = [2.5e-3, 0, 0, 0, 2.5e-3, 0, 0, 0, 2.5e-3]
        return m

    def camera(self, stamp, t):
        cam = np.array([self.speed * t, 0.0, 0.0]) + CAMERA_IN_BASE
        q = (self.landmarks - cam) @ R_BASE_OPTICAL         # optical coordinates (R_map_base = I)
        depth = q[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            u, v = CX + FX * q[:, 0] / depth, CY + FY * q[:, 1] / depth
        visible = np.flatnonzero((depth > 3.0) & (depth < 100.0) & (u >= 0) & (u < WIDTH) & (v >= 0) & (v < HEIGHT))
        chosen = visible[np.argsort(depth[visible])[:self.detections]]
        if len(chosen) < self.detections:
            self.short_frames += 1
        noise = self.rng.normal(0.0, self.pixel_sigma, (len(chosen), 2))
        var = self.pixel_sigma ** 2
        m = ImagePointArray()
        m.header.stamp, m.header.frame_id = stamp, "camera_optical"
        m.points = [ImagePoint(map_id=int(i) + 1, u=u[i] + du, v=v[i] + dv, covariance=[var, 0.0, 0.0, var])
                    for i, (du, dv) in zip(chosen, noise)]
        return m

    def gps(self, stamp, t):
        lat, lon, alt = enu_to_geodetic(self.speed * t + GPS_IN_BASE[0] + self.rng.normal(0, 0.3),
                                        self.rng.normal(0, 0.3), GPS_IN_BASE[2] + self.rng.normal(0, 0.5))
        m = NavSatFix(latitude=lat, longitude=lon, altitude=alt)
        m.header.stamp, m.header.frame_id = stamp, "gps"
        m.status.status, m.status.service = NavSatStatus.STATUS_FIX, NavSatStatus.SERVICE_GPS
        m.position_covariance = [0.09, 0, 0, 0, 0.09, 0, 0, 0, 0.25]
        m.position_covariance_type = NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN
        return m

    def odometry(self, stamp):
        m = Odometry()
        m.header.stamp, m.header.frame_id, m.child_frame_id = stamp, "odom", "base_link"
        m.twist.twist.linear.x = self.speed + self.rng.normal(0.0, 0.05)
        m.twist.twist.angular.z = self.rng.normal(0.0, 0.005)
        m.twist.covariance = [0.0] * 36
        return m

    def run(self):
        """Publishes on schedule (messages that fall due while the loop is late go out at once, as bursts)."""
        self.publish_static()
        # Start once the node's subscriptions have connected: messages published before would count as drops.
        deadline = time.monotonic() + 10.0
        while any(p.get_num_connections() == 0 for p in self.pubs.values()) and time.monotonic() < deadline:
            time.sleep(0.05)
        periods = {"imu": 1.0 / self.imu_hz, "camera": 1.0 / self.camera_hz, "gps": 0.1, "odometry": 0.02}
        k = {name: 0 for name in periods}
        t0_wall, t0_ros = time.monotonic(), rospy.Time.now()
        while not rospy.is_shutdown():
            t = time.monotonic() - t0_wall
            if t >= self.duration:
                break
            for name, period in periods.items():
                while k[name] * period <= t:
                    t_msg = k[name] * period
                    stamp = t0_ros + rospy.Duration.from_sec(t_msg)
                    msg = {"imu": lambda: self.imu(stamp), "camera": lambda: self.camera(stamp, t_msg),
                           "gps": lambda: self.gps(stamp, t_msg), "odometry": lambda: self.odometry(stamp)}[name]()
                    self.pubs[name].publish(msg)
                    self.published[name] += 1
                    if name == "camera":
                        self.camera_times.append(time.monotonic())
                    k[name] += 1
            next_due = min(k[n] * p for n, p in periods.items())
            time.sleep(max(0.0, next_due - (time.monotonic() - t0_wall)))
        return dict(self.published)


class LoadRecorder:
    """The localizer's side: receive counts per input from /diagnostics, fused counts and lag from
    ~local_filters, CPU and RSS from /proc."""

    def __init__(self, node="/dkff_localization", process_node=None):
        """process_node: the ROS node whose process runs the localizer (a nodelet's manager); default node."""
        self.node = node
        self.lock = threading.Lock()
        self.diag = {}
        self.status = None
        self.lags = []
        self.first_estimate = None   # time.monotonic() of the first odometry/filtered (the node initialized)
        rospy.Subscriber("odometry/filtered", Odometry, self._on_estimate, queue_size=10)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self._on_diag, queue_size=20)
        rospy.Subscriber(node + "/local_filters", LocalFilterStatusArray, self._on_status, queue_size=50)
        self.sampler = ProcessSampler(node_pid(rosgraph.Master("/load_recorder"), process_node or node))

    def _on_diag(self, msg):
        with self.lock:
            for s in msg.status:
                if " input " in s.name:
                    self.diag[s.name.split(" input ", 1)[1]] = {kv.key: kv.value for kv in s.values}

    def _on_estimate(self, msg):
        if self.first_estimate is None:
            self.first_estimate = time.monotonic()

    def frames_after_init(self, generator):
        """Camera frames published after the node's first estimate (the earlier ones wait for initialization)."""
        if self.first_estimate is None:
            return 0
        return sum(1 for t in generator.camera_times if t > self.first_estimate)

    def _on_status(self, msg):
        with self.lock:
            self.status = msg
            self.lags.append(fusion_lag_s(msg))

    def received(self, name):
        with self.lock:
            d = self.diag.get(name)
            return int(d["messages"]) if d else 0

    def filters(self):
        with self.lock:
            return {f.name: f for f in self.status.filters} if self.status else {}

    def lag_stats(self, skip=0):
        with self.lock:
            lags = sorted(v for v in self.lags[skip:] if math.isfinite(v))
        if not lags:
            return float("nan"), float("nan")
        return lags[len(lags) // 2], lags[-1]
