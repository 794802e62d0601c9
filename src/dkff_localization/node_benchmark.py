"""Node benchmark (scripts/benchmark_node, docs/PERFORMANCE.md): the localizer node on a ROS master of its
own, fed on wall time with 100 Hz IMU, 50 Hz odometry, 10 Hz GPS and 30 Hz camera points and lines of a
straight drive past landmarks and lane markings. Measures per input message the latency from publishing it to
receiving the first odometry/filtered stamped at or after it, and the node's CPU time per input message."""
import bisect
import math
import os
import socket
import subprocess
import tempfile
import time
import xmlrpc.client

import numpy as np
import rosgraph
import rospy
import tf2_ros
from dkff_localization.msg import (HdMap, ImageLine, ImageLineArray, ImagePoint, ImagePointArray,
                                   LocalFilterStatusArray, MapLandmark, MapPolyline)
from geometry_msgs.msg import Point, TransformStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, Imu, NavSatFix, NavSatStatus

RATES_HZ = {"imu": 100.0, "odometry": 50.0, "gps": 10.0, "camera_points": 30.0, "camera_lines": 30.0}
ORIGIN = (49.0, 8.4, 0.0)             # local_cartesian origin of the drive [deg, deg, m]
SPEED_MPS = 10.0
GPS_LEVER_M = (1.0, 0.0, 1.5)
CAMERA_IN_BASE_M = (1.5, 0.0, 1.4)
FX = FY = 1000.0
CX, CY, WIDTH, HEIGHT = 640.0, 360.0, 1280, 720
R_BASE_OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
LANE_LINES_Y_M = (-5.25, -1.75, 1.75, 5.25)
CLOCK_TICKS_PER_S = os.sysconf("SC_CLK_TCK")

CONFIG = """
model: 3d
frequency: {frequency}
initialization: {{mode: pose, pose: [0.0, 0.0, 0.0, 0.0]}}
gps_origin: {{projection: local_cartesian, latitude: {lat}, longitude: {lon}, altitude: {alt}}}
inputs:
  - {{name: gps, type: gps, topic: gps/fix}}
  - {{name: wheel_odometry, type: odometry, topic: wheel/odom, use_lateral_velocity: true}}
  - {{name: imu, type: imu, topic: imu/data, use_longitudinal_accel: true}}
  - {{name: camera_landmarks, type: camera_points, topic: camera/landmarks, camera_info_topic: camera/camera_info}}
  - {{name: camera_lane_lines, type: camera_lines, topic: camera/lane_lines, camera_info_topic: camera/camera_info}}
"""


def free_port():
    with socket.socket() as s:
        s.bind(("localhost", 0))
        return s.getsockname()[1]


def cpu_s(pid):
    """User + system CPU time [s] of a process (/proc/<pid>/stat fields 14, 15)."""
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS_PER_S


def enu_to_geodetic(east_m, north_m, up_m):
    """Tangent-plane inverse of the local_cartesian projection (sub-mm within 2 km of the origin at these
    noise levels is irrelevant: the GPS noise is 0.3 m)."""
    a, f = 6378137.0, 1.0 / 298.257223563
    e2 = f * (2.0 - f)
    lat0 = math.radians(ORIGIN[0])
    s = math.sin(lat0)
    n_radius = a / math.sqrt(1.0 - e2 * s * s)
    m_radius = n_radius * (1.0 - e2) / (1.0 - e2 * s * s)
    return (ORIGIN[0] + math.degrees(north_m / m_radius),
            ORIGIN[1] + math.degrees(east_m / (n_radius * math.cos(lat0))), ORIGIN[2] + up_m)


class Drive:
    """A straight drive along x at SPEED_MPS past signs every 20 m (y = +-6 m) and four lane lines."""

    def __init__(self, seed=1):
        self.rng = np.random.RandomState(seed)
        self.landmarks = [(1000 + i, x, y, 2.0) for i, (x, y) in
                          enumerate((x, y) for x in range(0, 3001, 20) for y in (-6.0, 6.0))]

    def camera_pose(self, x_m):
        t = np.array([x_m, 0.0, 0.0]) + np.asarray(CAMERA_IN_BASE_M)
        return R_BASE_OPTICAL, t  # the vehicle's yaw is 0: R_map_base = I

    def project(self, p_map, x_m):
        R, t = self.camera_pose(x_m)
        pc = R.T @ (np.asarray(p_map) - t)
        if pc[2] < 1.0:
            return None
        return np.array([FX * pc[0] / pc[2] + CX, FY * pc[1] / pc[2] + CY])

    def image_points(self, x_m):
        out = []
        for lid, lx, ly, lz in self.landmarks:
            if 5.0 < lx - x_m < 60.0:
                uv = self.project((lx, ly, lz), x_m)
                if uv is not None and 0 <= uv[0] < WIDTH and 0 <= uv[1] < HEIGHT:
                    out.append((lid, uv + self.rng.normal(0.0, 1.0, 2)))
        return out

    def image_lines(self, x_m):
        out = []
        for i, y in enumerate(LANE_LINES_Y_M):
            a = self.project((x_m + 8.0, y, 0.0), x_m)
            b = self.project((x_m + 30.0, y, 0.0), x_m)
            pa, pb = np.append(a, 1.0), np.append(b, 1.0)
            la, lb, lc = np.cross(pa, pb)
            norm = math.hypot(la, lb)
            rho = -(lc + la * CX + lb * CY) / norm + self.rng.normal(0.0, 1.0)
            gamma = math.atan2(lb, la) + self.rng.normal(0.0, 0.002)
            if rho < 0.0:  # the message convention: rho >= 0
                rho, gamma = -rho, gamma + math.pi
            gamma = math.atan2(math.sin(gamma), math.cos(gamma))
            out.append((2001 + i, rho, gamma, [a[0], a[1], b[0], b[1]]))
        return out


def run(duration_s=20.0, frequency_hz=30.0, nodelet=False, warmup_s=3.0):
    """Runs the benchmark; returns a dict of per-input latencies [s] and CPU figures."""
    port = free_port()
    os.environ["ROS_MASTER_URI"] = "http://localhost:%d" % port
    config = tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False)
    config.write(CONFIG.format(frequency=frequency_hz, lat=ORIGIN[0], lon=ORIGIN[1], alt=ORIGIN[2]))
    config.close()
    launch = start_localizer(port, config.name, nodelet)
    try:
        return _measure(duration_s, warmup_s, nodelet)
    finally:
        stop(launch)
        os.unlink(config.name)


def start_localizer(port, config_path, nodelet, *args):
    """roslaunch of launch/localization.launch (and its own master) on `port`."""
    return subprocess.Popen(["roslaunch", "-p", str(port), "dkff_localization", "localization.launch",
                             "config:=" + config_path, "use_nodelet:=%s" % str(nodelet).lower()] + list(args),
                            stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT, start_new_session=True)


def stop(launch):
    """Ends the roslaunch that start_localizer started (and its master and node)."""
    launch.terminate()
    try:
        launch.wait(timeout=20)
    except subprocess.TimeoutExpired:
        launch.kill()


def _node_pid(name):
    uri = rosgraph.Master("/benchmark_node").lookupNode(name)
    code, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/benchmark_node")
    if code != 1:
        raise RuntimeError("cannot get the pid of " + name)
    return pid


def _measure(duration_s, warmup_s, nodelet):
    deadline = time.time() + 30.0
    while not rosgraph.is_master_online():
        if time.time() > deadline:
            raise RuntimeError("the ROS master did not come up")
        time.sleep(0.2)
    rospy.init_node("benchmark_node", disable_signals=True)
    received = []  # (wall receive time, stamp)
    rospy.Subscriber("odometry/filtered", Odometry,
                     lambda m: received.append((time.monotonic(), m.header.stamp.to_sec())), queue_size=1000)
    status = []
    rospy.Subscriber("dkff_localization/local_filters", LocalFilterStatusArray, status.append, queue_size=10)
    pubs = {"gps": rospy.Publisher("gps/fix", NavSatFix, queue_size=100),
            "odometry": rospy.Publisher("wheel/odom", Odometry, queue_size=100),
            "imu": rospy.Publisher("imu/data", Imu, queue_size=100),
            "camera_points": rospy.Publisher("camera/landmarks", ImagePointArray, queue_size=100),
            "camera_lines": rospy.Publisher("camera/lane_lines", ImageLineArray, queue_size=100)}
    info_pub = rospy.Publisher("camera/camera_info", CameraInfo, queue_size=1, latch=True)
    map_pub = rospy.Publisher("map", HdMap, queue_size=1, latch=True)
    drive = Drive()

    static = tf2_ros.StaticTransformBroadcaster()
    transforms = []
    for child, xyz, q in (("gps", GPS_LEVER_M, (0, 0, 0, 1)), ("imu", (0.0, 0.0, 0.3), (0, 0, 0, 1)),
                          ("camera_optical", CAMERA_IN_BASE_M, (-0.5, 0.5, -0.5, 0.5))):
        t = TransformStamped()
        t.header.frame_id, t.child_frame_id = "base_link", child
        t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = xyz
        (t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z, t.transform.rotation.w) = q
        transforms.append(t)
    static.sendTransform(transforms)
    info = CameraInfo(width=WIDTH, height=HEIGHT)
    info.header.frame_id = "camera_optical"
    info.K = [FX, 0, CX, 0, FY, CY, 0, 0, 1]
    info.R = [1, 0, 0, 0, 1, 0, 0, 0, 1]
    info.P = [FX, 0, CX, 0, 0, FY, CY, 0, 0, 0, 1, 0]
    info_pub.publish(info)
    hd_map = HdMap()
    hd_map.header.frame_id = "map"
    hd_map.landmarks = [MapLandmark(id=i, type="traffic_sign", position=Point(x, y, z)) for i, x, y, z in drive.landmarks]
    hd_map.polylines = [MapPolyline(id=2001 + i, type="line_thin", points=[Point(x, y, 0.0) for x in range(-50, 3101, 10)])
                        for i, y in enumerate(LANE_LINES_Y_M)]
    map_pub.publish(hd_map)

    deadline = time.time() + 30.0
    while any(p.get_num_connections() == 0 for p in pubs.values()):
        if time.time() > deadline:
            raise RuntimeError("the localizer did not subscribe to every input")
        time.sleep(0.1)
    pid = _node_pid("/dkff_localization")
    time.sleep(1.0)

    sent = []  # (input, wall publish time, stamp)
    next_due = {k: 0.0 for k in RATES_HZ}
    t0 = time.monotonic()
    cpu_start = wall_start = None
    while True:
        now = time.monotonic() - t0
        if now > warmup_s + duration_s:
            break
        if cpu_start is None and now >= warmup_s:
            cpu_start, wall_start, first_counted = cpu_s(pid), time.monotonic(), len(sent)
        for kind, rate in RATES_HZ.items():
            if now < next_due[kind]:
                continue
            next_due[kind] += 1.0 / rate
            stamp = rospy.Time.now()
            x_m = SPEED_MPS * now
            msg = _message(kind, stamp, x_m, drive)
            pubs[kind].publish(msg)
            sent.append((kind, time.monotonic(), stamp.to_sec()))
        time.sleep(0.0005)
    cpu_used = cpu_s(pid) - cpu_start
    wall_used = time.monotonic() - wall_start
    time.sleep(1.0)
    rospy.signal_shutdown("benchmark done")

    counted = sent[first_counted:]
    recv_stamps = [s for _, s in received]
    latency = {k: [] for k in RATES_HZ}
    for kind, wall, stamp in counted:
        i = bisect.bisect_left(recv_stamps, stamp)
        if i < len(received):
            latency[kind].append(received[i][0] - wall)
    out_rate = sum(1 for w, _ in received if wall_start <= w <= wall_start + wall_used) / wall_used
    filters = {f.type: f for f in status[-1].filters} if status else {}
    return {"latency_s": latency, "messages": len(counted), "cpu_s": cpu_used, "wall_s": wall_used,
            "output_rate_hz": out_rate, "load_average": os.getloadavg(), "filters": filters}


def _message(kind, stamp, x_m, drive):
    """One input message of the drive at position x_m."""
    rng = drive.rng
    if kind == "imu":
        m = Imu()
        m.header.stamp, m.header.frame_id = stamp, "imu"
        m.orientation_covariance[0] = -1.0
        m.angular_velocity.z = rng.normal(0.0, 0.002)
        m.angular_velocity_covariance = [4e-6, 0, 0, 0, 4e-6, 0, 0, 0, 4e-6]
        m.linear_acceleration.x = rng.normal(0.0, 0.05)
        m.linear_acceleration.z = 9.80665
        m.linear_acceleration_covariance = [2.5e-3, 0, 0, 0, 2.5e-3, 0, 0, 0, 2.5e-3]
        return m
    if kind == "odometry":
        m = Odometry()
        m.header.stamp, m.header.frame_id, m.child_frame_id = stamp, "odom", "base_link"
        m.twist.twist.linear.x = SPEED_MPS + rng.normal(0.0, 0.05)
        m.twist.covariance[0] = m.twist.covariance[7] = 2.5e-3
        m.twist.covariance[35] = 2.5e-5
        return m
    if kind == "gps":
        m = NavSatFix()
        m.header.stamp, m.header.frame_id = stamp, "gps"
        m.status.status = NavSatStatus.STATUS_FIX
        m.latitude, m.longitude, m.altitude = enu_to_geodetic(x_m + GPS_LEVER_M[0] + rng.normal(0.0, 0.3),
                                                              rng.normal(0.0, 0.3), GPS_LEVER_M[2] + rng.normal(0, 0.5))
        m.position_covariance = [0.09, 0, 0, 0, 0.09, 0, 0, 0, 0.25]
        m.position_covariance_type = NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN
        return m
    if kind == "camera_points":
        m = ImagePointArray()
        m.header.stamp, m.header.frame_id = stamp, "camera_optical"
        m.points = [ImagePoint(map_id=i, u=uv[0], v=uv[1], covariance=[1.0, 0, 0, 1.0])
                    for i, uv in drive.image_points(x_m)]
        return m
    m = ImageLineArray()
    m.header.stamp, m.header.frame_id = stamp, "camera_optical"
    m.lines = [ImageLine(map_id=i, rho=rho, gamma=gamma, covariance=[1.0, 0, 0, 4e-6], endpoints=ends)
               for i, rho, gamma, ends in drive.image_lines(x_m)]
    return m


def report(result, frequency_hz):
    """Markdown table of the result."""
    lines = ["| input | rate [Hz] | messages timed | latency p50 [ms] | latency p99 [ms] | measurements used / "
             "gated / invalid (whole run) |", "|---|---|---|---|---|---|"]
    for kind, values in result["latency_s"].items():
        v = np.array(values) * 1e3
        f = result["filters"].get(kind)
        counts = "%d / %d / %d" % (f.used, f.rejected_gate, f.rejected_invalid) if f else "-"
        lines.append("| %s | %.0f | %d | %.2f | %.2f | %s |" % (kind, RATES_HZ[kind], len(v),
                                                              np.percentile(v, 50) if len(v) else float("nan"),
                                                              np.percentile(v, 99) if len(v) else float("nan"),
                                                              counts))
    lines.append("")
    lines.append("output frequency %.0f Hz (measured %.1f Hz); node CPU %.3f s over %.1f s wall = %.1f %% of one core, "
                 "%.3f ms CPU per input message (%d messages); load average %.1f %.1f %.1f"
                 % (frequency_hz, result["output_rate_hz"], result["cpu_s"], result["wall_s"],
                    100.0 * result["cpu_s"] / result["wall_s"], 1e3 * result["cpu_s"] / result["messages"],
                    result["messages"], *result["load_average"]))
    return "\n".join(lines)
