"""The PCRLB of a simulated drive: the measurement information H^T R^-1 H of each simulator record at the true
state, for the inputs the localizer is configured with, and the recursion over the drive (pcrlb.py).

Only true detections carry information here (map_id known): the bound assumes perfect association, the best
case for any estimator. R is the sensor's true noise (the covariance the simulator drew it from).
"""
import numpy as np

from . import pcrlb_models as pm
from .pcrlb import PcrlbRecursion, true_filter_state
from ..sim.camera import clip_segment_to_box

# simulator sensor -> localizer input type
SENSOR_INPUT = {"gps": "gps", "wheel_odometry": "odometry", "imu": "imu", "steering": "steering",
                "road_height": "road_height", "lidar": "points3d"}


def used_inputs(localizer_config):
    """{input type: its options dict} of the localizer config's `inputs` list."""
    return {i["type"]: i for i in localizer_config.get("inputs", [])}


class SimInformation:
    """H^T R^-1 H of simulator records (sim.sensors Measurement) on the layout's states."""

    def __init__(self, scenario, model, uses):
        self.scenario, self.model, self.uses = scenario, model, uses
        self.columns = pm.layout(model)
        self.is3d = model == "3d"
        cam = scenario.sensor("camera")
        self.camera = cam
        self.landmarks = {}
        for lm in scenario.hd_map.landmarks:
            self.landmarks[int(lm.id)] = np.asarray(lm.position, dtype=float)

    def _info(self, h, x, R, angle_rows=()):
        return pm.information(h, x, self.columns, R, angle_rows)

    def of(self, m, x):
        """Summed information of record m at the true state x (13-vector); None when it carries none."""
        kind = SENSOR_INPUT.get(m.sensor)
        d, sensor = m.data, self.scenario.sensor(m.sensor)
        if m.sensor == "camera":
            return self._camera(d, x)
        if kind is None or kind not in self.uses:
            return None
        opt = self.uses[kind]
        if kind == "gps":
            rows = [0, 1, 2] if (self.is3d and opt.get("use_altitude", True)) else [0, 1]
            R = np.asarray(d["covariance"], dtype=float)[np.ix_(rows, rows)]
            return self._info(lambda b: pm.h_gps(b, sensor.mount.t)[:, rows], x, R)
        if kind == "odometry":
            speed, yaw_rate = opt.get("use_speed", True), opt.get("use_yaw_rate", True)
            lateral = opt.get("use_lateral_velocity", False)
            var = list(d["twist_variance"][:1]) * speed + list(d["twist_variance"][1:2]) * yaw_rate
            var += [float(opt.get("lateral_velocity_variance", 0.01))] * lateral
            if not var:
                return None
            return self._info(lambda b: pm.h_odometry(b, speed, yaw_rate, lateral), x, np.diag(var))
        if kind == "imu":
            yaw_rate = opt.get("use_yaw_rate", True)
            pitch = self.is3d and opt.get("use_pitch_rate", self.is3d)
            if not (yaw_rate or pitch):
                return None
            var = np.full(int(yaw_rate) + int(pitch), d["angular_velocity_variance"])
            return self._info(lambda b: pm.h_imu_rates(b, yaw_rate, pitch), x, np.diag(var))
        if kind == "steering":
            return self._info(pm.h_steering, x, [[d["variance"]]])
        if kind == "road_height":
            if not self.is3d:
                return None
            return self._info(lambda b: pm.h_road_height(b, d["distance"]), x, [[d["variance"]]])
        if kind == "points3d":
            dets = [q for q in d["detections"] if q["true_id"] in self.landmarks]
            if not dets:
                return None
            X = np.array([self.landmarks[q["true_id"]] for q in dets])
            R = _block_diag([np.asarray(q["covariance"], dtype=float) for q in dets])
            return self._info(lambda b: pm.h_point3d(b, X, sensor.mount.R, sensor.mount.t), x, R)
        return None

    def _camera(self, d, x):
        cam = self.camera
        info = None
        if "camera_points" in self.uses and d.get("points"):
            pts = [p for p in d["points"] if p["true_id"] in self.landmarks]
            if pts:
                X = np.array([self.landmarks[p["true_id"]] for p in pts])
                R = _block_diag([np.asarray(p["covariance"], dtype=float) for p in pts])
                info = self._info(lambda b: pm.h_camera_points(b, X, cam.optical.R, cam.optical.t, cam.camera.K), x, R)
        if "camera_lines" in self.uses and d.get("lines"):
            segs = [(self._segment_3d(ln, x), ln) for ln in d["lines"] if ln["true_id"] != 0]
            segs = [(s, ln) for s, ln in segs if s is not None]
            if segs:
                A = np.array([s[0] for s, _ in segs])
                B = np.array([s[1] for s, _ in segs])
                R = _block_diag([np.asarray(ln["covariance"], dtype=float) for _, ln in segs])
                angle_rows = list(range(1, 2 * len(segs), 2))
                li = self._info(lambda b: pm.h_camera_lines(b, A, B, cam.optical.R, cam.optical.t, cam.camera.K),
                                x, R, angle_rows)
                info = li if info is None else info + li
        return info

    def _segment_3d(self, line, x):
        """Two map points of the 3D segment behind a detected line, both in front of the camera: the map
        segment of polyline true_id whose image at the true state is the detection's true image segment."""
        cam = self.camera
        pose = cam.pose(_true_state_proxy(x))
        target = np.asarray(line["true_endpoints"], dtype=float)
        ids = cam.segment_ids == np.uint64(line["true_id"])
        best, best_err = None, 1.0        # [px] tolerance on the endpoints
        for a, b in zip(cam.segment_a[ids], cam.segment_b[ids]):
            ao, bo = pose.apply_inverse(a), pose.apply_inverse(b)
            seg = cam.camera.image_segment(ao, bo, cam.min_depth, cam.line_range)
            if seg is None:
                continue
            err = np.max(np.abs(np.concatenate(seg) - target))
            if err < best_err:
                # The part of a-b at depths [min_depth, range]: its image is the detected line.
                za, zb = ao[2], bo[2]
                clipped = clip_segment_to_box(np.array([za]), np.array([zb]), [cam.min_depth], [cam.line_range])
                if clipped is None:
                    continue
                ta, tb = (0.0, 1.0) if za == zb else ((clipped[0][0] - za) / (zb - za), (clipped[1][0] - za) / (zb - za))
                best, best_err = (a + ta * (b - a), a + tb * (b - a)), err
        return best


class _true_state_proxy:
    """The attributes of sim TrueState that sensors.base_pose reads, from a 13-state vector."""

    def __init__(self, x):
        self.position, self.yaw, self.alpha = x[pm.X:pm.Z + 1], x[pm.YAW], x[pm.ALPHA]


def _block_diag(blocks):
    n = sum(len(b) for b in blocks)
    out = np.zeros((n, n))
    k = 0
    for b in blocks:
        out[k:k + len(b), k:k + len(b)] = b
        k += len(b)
    return out


def initial_information(model, initialization):
    """J0 = P0^-1 from the localizer's `initialization` stddevs (config/default.yaml defaults)."""
    ini = dict(initialization or {})
    sd = {pm.X: ini.get("position_stddev", 1.0), pm.Y: ini.get("position_stddev", 1.0),
          pm.Z: ini.get("position_stddev", 1.0), pm.VX: ini.get("velocity_stddev", 1.0),
          pm.VY: ini.get("velocity_stddev", 1.0), pm.VZ: ini.get("velocity_stddev", 1.0),
          pm.YAW: ini.get("yaw_stddev", 0.1), pm.YAW_RATE: ini.get("yaw_rate_stddev", 0.2),
          pm.ALPHA: ini.get("alpha_stddev", 0.05), pm.ALPHA_RATE: ini.get("alpha_rate_stddev", 0.02),
          pm.PHI: ini.get("phi_stddev", 0.1), pm.C0: ini.get("c0_stddev", 1e-3), pm.C1: ini.get("c1_stddev", 1e-4)}
    return np.diag([1.0 / float(sd[c]) ** 2 for c in pm.layout(model)])


class SimPcrlb:
    """Collects records during a drive (use .add as sim_bag.write_bag's on_measurement), then computes the
    bound from t_start_s on (the localizer's start) with one epoch per distinct stamp."""

    def __init__(self, scenario, localizer_config, model=None):
        self.scenario = scenario
        self.model = model or localizer_config.get("model", "3d")
        self.config = localizer_config
        self.records = []

    def add(self, m):
        if m.sensor in SENSOR_INPUT or m.sensor == "camera":
            self.records.append(m)

    def compute(self, t_start_s=0.0):
        cfg = self.config
        car = cfg.get("vehicle_profile", "car") != "skid"
        noise = pm.MotionNoise.from_config(cfg.get("motion", {}), car=car)
        info_of = SimInformation(self.scenario, self.model, used_inputs(cfg))
        rec = PcrlbRecursion(self.model, noise)
        traj = self.scenario.trajectory
        by_stamp = {}
        for m in self.records:
            if m.stamp >= t_start_s:
                by_stamp.setdefault(round(m.stamp, 9), []).append(m)
        rec.start(t_start_s, true_filter_state(traj, t_start_s), initial_information(self.model, cfg.get("initialization")))
        n = len(rec.columns)
        for t in sorted(by_stamp):
            x = true_filter_state(traj, t)
            info = np.zeros((n, n))
            for m in by_stamp[t]:
                i = info_of.of(m, x)
                if i is not None:
                    info += i
            rec.step(t, x, info)
        return rec
