"""Reads estimate, ground truth, GPS fixes, the map and local filter statuses from a bag (rosbag Python API)
or CSV, and writes trajectories as CSV.

CSV format (one header line, comma separated, one row per pose): stamp_s, x_m, y_m, z_m, and yaw_rad or the
quaternion qx, qy, qz, qw; optionally the 36 row-major entries cov_00 .. cov_55 of the 6x6 ROS pose covariance
(x, y, z, rotation about x, y, z) in the map frame.
"""
import csv
from dataclasses import dataclass, field
from typing import List, Optional

import numpy as np

from dkff_localization.evaluation.trajectory import EvaluationError, Trajectory, yaw_from_quaternion

COV_COLUMNS = ["cov_%d%d" % (r, c) for r in range(6) for c in range(6)]


def write_csv(path, trajectory: Trajectory):
    cov = trajectory.covariance
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["stamp_s", "x_m", "y_m", "z_m", "yaw_rad"] + (COV_COLUMNS if cov is not None else []))
        for k in range(len(trajectory)):
            row = ["%.9f" % trajectory.stamps_s[k]] + ["%.6f" % v for v in trajectory.position_m[k]]
            row.append("%.9f" % trajectory.yaw_rad[k])
            if cov is not None:
                row += ["%.9g" % v for v in cov[k].reshape(-1)]
            w.writerow(row)


def read_csv(path) -> Trajectory:
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        raise EvaluationError("%s: cannot read (%s)" % (path, e.strerror))
    if not rows:
        raise EvaluationError("%s: empty file" % path)
    header = [h.strip() for h in rows[0]]
    col = {name: i for i, name in enumerate(header)}
    missing = [c for c in ("stamp_s", "x_m", "y_m") if c not in col]
    has_quaternion = all(q in col for q in ("qx", "qy", "qz", "qw"))
    if "yaw_rad" not in col and not has_quaternion:
        missing.append("yaw_rad (or qx, qy, qz, qw)")
    if missing:
        raise EvaluationError("%s: missing column(s) %s" % (path, ", ".join(missing)))

    def number(text):
        try:
            return float(text)
        except ValueError:
            return np.nan       # a malformed cell drops its row (Trajectory.from_arrays) instead of failing
    table = np.array([[number(r[i]) if i < len(r) else np.nan for i in range(len(header))] for r in rows[1:]],
                     dtype=float).reshape(-1, len(header))

    def column(name, default=0.0):
        return table[:, col[name]] if name in col else np.full(len(table), default)
    yaw = column("yaw_rad") if "yaw_rad" in col else yaw_from_quaternion(
        column("qx"), column("qy"), column("qz"), column("qw"))
    cov = None
    if all(c in col for c in COV_COLUMNS):
        cov = table[:, [col[c] for c in COV_COLUMNS]].reshape(-1, 6, 6)
    position = np.column_stack([column("x_m"), column("y_m"), column("z_m")])
    return Trajectory.from_arrays(column("stamp_s"), position, yaw, cov)


@dataclass
class GpsFixes:
    stamps_s: np.ndarray
    latitude_deg: np.ndarray
    longitude_deg: np.ndarray
    altitude_m: np.ndarray


@dataclass
class MapOutline:
    """What the plots and the GPS projection need of an HdMap message."""
    projection: str
    origin: tuple                          # (latitude [deg], longitude [deg], altitude [m])
    polylines: List[np.ndarray] = field(default_factory=list)   # each (N, 3) [m]


@dataclass
class BagData:
    estimate: Trajectory
    truth: Trajectory
    gps: Optional[GpsFixes] = None
    map_outline: Optional[MapOutline] = None
    local_filters: list = field(default_factory=list)   # dicts of the last LocalFilterStatusArray


def make_projector(projection: str, origin):
    """WGS84 -> map frame with lanelet2's projectors (the projection the map server uses): 'utm' is UTM
    minus the origin's UTM coordinates, 'local_cartesian' is ENU at the origin. Returns f(lat, lon, alt)."""
    import lanelet2  # lazy: only the GPS display and plots need it
    o = lanelet2.io.Origin(*origin)
    if projection == "utm":
        # lanelet2's UtmProjector keeps the altitude; the package's convention is z = alt - origin alt.
        projector, dz = lanelet2.projection.UtmProjector(o), -float(origin[2])
    elif projection == "local_cartesian":
        projector, dz = lanelet2.projection.LocalCartesianProjector(o), 0.0
    else:
        raise EvaluationError("unknown map projection '%s' (utm or local_cartesian)" % projection)

    def forward(latitude_deg, longitude_deg, altitude_m):
        p = projector.forward(lanelet2.core.GPSPoint(float(latitude_deg), float(longitude_deg), float(altitude_m)))
        return np.array([p.x, p.y, p.z + dz])
    return forward


def project_to_map(fixes: GpsFixes, projection: str, origin) -> np.ndarray:
    """GPS fixes in the map frame, (N, 3) [m]."""
    forward = make_projector(projection, origin)
    return np.array([forward(*f) for f in zip(fixes.latitude_deg, fixes.longitude_deg, fixes.altitude_m)]
                    ).reshape(-1, 3)


def resolve_topic(available, wanted: str, path="bag") -> str:
    """Accepts 'odometry/filtered' or '/odometry/filtered' for either spelling in the bag (rosbag record keeps
    relative names as given), or a unique namespaced '/ns/odometry/filtered'."""
    name = wanted.strip("/")
    exact = [t for t in available if t.strip("/") == name]
    if exact:
        return exact[0]
    matches = sorted(t for t in available if t.strip("/").endswith("/" + name))
    if len(matches) == 1:
        return matches[0]
    if matches:
        raise EvaluationError("%s: topic '%s' is ambiguous: %s" % (path, wanted, ", ".join(matches)))
    raise EvaluationError("%s: no topic '%s'; the bag has %s" % (path, wanted, ", ".join(sorted(available))))


def _odometry_to_trajectory(messages) -> Trajectory:
    n = len(messages)
    t, p, q, cov = np.zeros(n), np.zeros((n, 3)), np.zeros((n, 4)), np.zeros((n, 36))
    for k, m in enumerate(messages):
        t[k] = m.header.stamp.to_sec()
        pose = m.pose.pose
        p[k] = (pose.position.x, pose.position.y, pose.position.z)
        q[k] = (pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w)
        cov[k] = m.pose.covariance
    return Trajectory.from_arrays(t, p, yaw_from_quaternion(*q.T), cov)


def _check_type(types, topic, expected, path):
    if types[topic].msg_type != expected:
        raise EvaluationError("%s: topic %s is %s, expected %s" % (path, topic, types[topic].msg_type, expected))


def read_bag(path, estimate_topic="odometry/filtered", truth_topic="ground_truth/odom", gps_topic="gps/fix",
             map_topic="map", local_filters_topic="dkff_localization/local_filters") -> BagData:
    """Estimate and truth are required; GPS, map and local filters are read when the bag has them. Header
    stamps (not record times) are used, so a bag recorded with use_sim_time aligns exactly."""
    try:
        import rosbag
        bag = rosbag.Bag(str(path))
    except ImportError:
        raise EvaluationError("reading bags needs the rosbag Python package (python3-rosbag)")
    except Exception as e:   # rosbag raises ROSBagException, OSError, ... for unreadable files
        hint = " (an unclosed .bag.active can be repaired with `rosbag reindex`)" if ".active" in str(path) else ""
        raise EvaluationError("%s: cannot open bag: %s%s" % (path, e, hint))
    with bag:
        types = bag.get_type_and_topic_info().topics
        est = resolve_topic(types, estimate_topic, path)
        tru = resolve_topic(types, truth_topic, path)
        if est == tru:
            raise EvaluationError("%s: estimate and truth are the same topic %s" % (path, est))
        _check_type(types, est, "nav_msgs/Odometry", path)
        _check_type(types, tru, "nav_msgs/Odometry", path)
        optional = {}
        for key, wanted, expected in (("gps", gps_topic, "sensor_msgs/NavSatFix"),
                                      ("map", map_topic, "dkff_localization/HdMap"),
                                      ("filters", local_filters_topic, "dkff_localization/LocalFilterStatusArray")):
            if not wanted:
                continue
            try:
                topic = resolve_topic(types, wanted, path)
            except EvaluationError:
                continue
            if types[topic].msg_type == expected:
                optional[key] = topic
        by_topic = {t: [] for t in [est, tru] + list(optional.values())}
        map_only = optional.get("map")
        for topic, msg, _ in bag.read_messages(topics=list(by_topic)):
            if topic == map_only and by_topic[topic]:
                continue          # the latched map: the first copy is enough
            by_topic[topic].append(msg)
    data = BagData(_odometry_to_trajectory(by_topic[est]), _odometry_to_trajectory(by_topic[tru]))
    if "gps" in optional:
        fixes = [m for m in by_topic[optional["gps"]] if m.status.status >= 0]   # -1 = NO_FIX
        data.gps = GpsFixes(np.array([m.header.stamp.to_sec() for m in fixes]),
                            np.array([m.latitude for m in fixes]), np.array([m.longitude for m in fixes]),
                            np.array([m.altitude for m in fixes]))
    if by_topic.get(optional.get("map")):
        m = by_topic[optional["map"]][0]
        data.map_outline = MapOutline(m.projection, (m.origin_latitude, m.origin_longitude, m.origin_altitude),
                                      [np.array([(p.x, p.y, p.z) for p in line.points]).reshape(-1, 3)
                                       for line in m.polylines])
    if by_topic.get(optional.get("filters")):
        data.local_filters = [{"name": f.name, "type": f.type, "used": f.used, "rejected_gate": f.rejected_gate,
                               "rejected_invalid": f.rejected_invalid, "dropped_late": f.dropped_late,
                               "nis_average": f.nis_average, "excluded": f.excluded}
                              for f in by_topic[optional["filters"]][-1].filters]
    return data
