"""A configured simulation: map, route, trajectory, sensors, and the time-ordered stream of measurements.

ROS-free: the node (nodes/simulator) only turns this stream into messages, /clock and TF. Times here are
relative to the start of the drive (t = 0); the node adds start_time_s for the ROS stamps.
"""
import heapq
import math
import os

import numpy as np
import yaml

from .camera import CameraSensor
from .detections import LandmarkSensor3D
from .elevation import ElevationProfile
from .frames import R_CAMERA_OPTICAL, Transform
from .geodesy import MapGeodesy
from .params import ConfigError, Section
from .route import load_lanelet_map, plan_route, route_polyline
from .sensors import (GpsSensor, GroundTruthSensor, ImuSensor, RoadHeightSensor, SteeringSensor,
                      WheelOdometrySensor, sensor_rng)
from .trajectory import RoutePath, Trajectory
from .vehicle import DrivenTrajectory

SENSOR_TYPES = {"gps": GpsSensor, "wheel_odometry": WheelOdometrySensor, "imu": ImuSensor,
                "steering": SteeringSensor, "road_height": RoadHeightSensor, "lidar": LandmarkSensor3D,
                "camera": CameraSensor, "ground_truth": GroundTruthSensor}


class World:
    """What the sensors observe: the true trajectory, the map as served, the WGS84 conversion."""

    def __init__(self, trajectory, hd_map, geodesy):
        self.trajectory, self.hd_map, self.geodesy = trajectory, hd_map, geodesy


def resolve_path(path, package_dir):
    path = os.path.expanduser(str(path))
    return path if os.path.isabs(path) or package_dir is None else os.path.join(package_dir, path)


def load_profile_file(path):
    try:
        with open(path) as f:
            return ElevationProfile.from_dict(yaml.safe_load(f))
    except (OSError, yaml.YAMLError) as e:
        raise ConfigError(f"map.base_elevation_file: cannot read {path} ({e})") from None


def smooth_height_error(sigma_m, length_m, rng, waves=64):
    """A stationary random field e(x, y) [m] with stddev sigma_m and a Gaussian correlation of length length_m
    (random Fourier features: wave vectors ~ N(0, I / length_m^2), uniform phases)."""
    k = rng.normal(0.0, 1.0 / length_m, size=(waves, 2))
    phase = rng.uniform(0.0, 2.0 * np.pi, size=waves)
    amplitude = sigma_m * np.sqrt(2.0 / waves)

    def error(x, y):
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        return amplitude * np.cos(np.multiply.outer(x, k[:, 0]) + np.multiply.outer(y, k[:, 1]) + phase).sum(-1)
    return error


class Scenario:
    """Builds everything from the parameter dict (config/simulator.yaml documents every key)."""

    def __init__(self, config, package_dir=None, hd_map=None):
        root = Section(config, "")
        self.warnings = []
        self.seed = int(root.number("seed", 1))
        self.duration_s = root.number("duration", 60.0, positive=True)
        self.start_time_s = root.number("start_time_s", 1000.0, positive=True)
        self.rate_factor = root.number("rate_factor", 5.0, minimum=0.0)
        self.clock_hz = root.number("clock_hz", 100.0, positive=True)
        self.start_delay_s = root.number("start_delay_s", 1.0, minimum=0.0)
        self.base_frame = root.text("base_frame", "base_link")

        m = root.section("map")
        self.map_file = resolve_path(m.text("file", "maps/demo_town.osm"), package_dir)
        self.projection = m.text("projection", "utm", ("utm", "local_cartesian"))
        o = m.section("origin")
        self.origin = (o.number("latitude", 49.02), o.number("longitude", 8.43), o.number("altitude", 0.0))
        map_height_error = (m.number("height_error_m", 0.0, minimum=0.0),
                            m.number("height_error_length_m", 30.0, positive=True))
        base_file = m.text("base_elevation_file", "")
        self.base_surface = load_profile_file(resolve_path(base_file, package_dir)) if base_file else None
        try:
            self.elevation = ElevationProfile.from_dict(root.raw("elevation", {}))
        except ValueError as e:
            raise ConfigError(f"elevation: {e}") from None

        r = root.section("route")
        start, goal = r.raw("start", "auto"), r.raw("goal", "auto")
        loop = r.boolean("loop", True)
        smoothing_m = r.number("smoothing_m", 1.0, minimum=0.0)
        min_loop_m = r.number("min_loop_m", 300.0, minimum=0.0)

        v = root.section("vehicle")
        wheelbase = v.number("wheelbase_m", 2.8, positive=True)
        speed = v.number("speed_mps", 10.0, positive=True)
        initial = v.raw("initial_speed_mps", None)
        speed_changes = v.raw("speed_changes", []) or []
        if not isinstance(speed_changes, list) or not all(
                isinstance(c, dict) and set(c) == {"at_m", "speed_mps"} for c in speed_changes):
            raise ConfigError("vehicle.speed_changes: must be a list of {at_m, speed_mps}")
        vehicle_model = v.text("model", "path", ("path", "bicycle"))
        stops = v.raw("stops", []) or []
        if not isinstance(stops, list) or not all(
                isinstance(c, dict) and set(c) == {"at_m", "duration_s"} for c in stops):
            raise ConfigError("vehicle.stops: must be a list of {at_m, duration_s}")
        b = v.section("bicycle")
        bicycle = dict(lookahead_min_m=b.number("lookahead_min_m", 3.0, positive=True),
                       lookahead_time_s=b.number("lookahead_time_s", 0.6, minimum=0.0),
                       steering_rate_limit_radps=b.number("steering_rate_limit_radps", 0.6, positive=True),
                       steering_time_constant_s=b.number("steering_time_constant_s", 0.1, minimum=0.0),
                       max_steering_rad=b.number("max_steering_rad", 0.7, positive=True),
                       understeer_k_s2pm2=b.number("understeer_k_s2pm2", 0.002, minimum=0.0),
                       slip_rad_per_mps2=b.number("slip_rad_per_mps2", 0.004, minimum=0.0),
                       step_s=b.number("step_s", 0.005, positive=True))
        if vehicle_model == "path" and stops:
            raise ConfigError("vehicle.stops: needs vehicle.model bicycle")
        motion = dict(wheelbase_m=wheelbase, speed_mps=speed,
                      initial_speed_mps=None if initial is None else v.number("initial_speed_mps", 0.0, minimum=0.0),
                      max_lateral_accel_mps2=v.number("max_lateral_accel_mps2", 2.0, positive=True),
                      accel_mps2=v.number("accel_mps2", 1.0, positive=True),
                      decel_mps2=v.number("decel_mps2", 2.0, positive=True), speed_changes=speed_changes)

        lanelet_map, z_offset = load_lanelet_map(self.map_file, self.projection, self.origin)
        self.route_lanelets, self.route_closed = plan_route(lanelet_map, start, goal, loop, min_loop_m)
        polyline = route_polyline(self.route_lanelets, z_offset)
        laps = 1
        self.route_length_m = float(np.sum(np.linalg.norm(np.diff(polyline[:, :2], axis=0), axis=1)))
        if self.route_closed:
            lap_m = self.route_length_m
            top = max([speed] + [float(c["speed_mps"]) for c in speed_changes])
            laps = int(math.ceil((self.duration_s * top + 50.0) / max(lap_m, 1.0))) + 1
        path = RoutePath(polyline, closed=self.route_closed, laps=laps, elevation=self.elevation,
                         base_surface=self.base_surface, smoothing_m=smoothing_m)
        if vehicle_model == "bicycle":
            self.trajectory = DrivenTrajectory(path, self.duration_s, stops=stops, **motion, **bicycle)
        else:
            self.trajectory = Trajectory(path, **motion)
        if self.base_surface is not None:
            gap = np.max(np.abs(polyline[:, 2] - self.base_surface.height(polyline[:, 0], polyline[:, 1])))
            if gap > 0.05:
                self.warnings.append(f"map heights differ from map.base_elevation_file by up to {gap:.2f} m: "
                                     "is it the profile this map was made with?")
        if self.trajectory.end_time_s < self.duration_s:
            self.warnings.append(f"the route ends after {self.trajectory.end_time_s:.1f} s; the vehicle then "
                                 "stands still until the end of the drive")

        if hd_map is None:
            from dkff_localization.hd_map.loader import load_map
            hd_map = load_map(self.map_file, self.projection, self.origin,
                              elevation=None if self.elevation.is_flat() else self.elevation.height)
        self.hd_map = hd_map
        # What the localizer gets: the map with its survey's height error (the truth keeps the true heights).
        self.published_map = hd_map if map_height_error[0] == 0.0 else hd_map.with_elevation(
            smooth_height_error(*map_height_error, sensor_rng(self.seed, "map_height_error")))
        self.world = World(self.trajectory, hd_map, MapGeodesy(self.projection, *self.origin))

        s = root.section("sensors")
        self.sensors, self.all_sensors = [], []
        for name, cls in SENSOR_TYPES.items():
            section = s.section(name)
            sensor = cls(name, section, sensor_rng(self.seed, name), self.world)
            if sensor.enabled:
                self.sensors.append(sensor)
            self.all_sensors.append(sensor)
        root.check_unused()

    def sensor(self, name):
        return next((x for x in self.all_sensors if x.name == name), None)

    def static_transforms(self):
        """(parent, child, Transform) of every sensor mount, and camera -> camera_optical."""
        out = []
        for x in self.all_sensors:
            if x.default_mount is not None:
                out.append((self.base_frame, x.frame_id, x.mount))
            if isinstance(x, CameraSensor):
                out.append((x.frame_id, x.optical_frame_id, Transform(R_CAMERA_OPTICAL)))
        return out

    def events(self):
        """Yields (publish_time [s], Measurement or None for a clock tick) in time order up to the duration.

        Sensors sample at k / rate_hz; a measurement describes that instant, is stamped stamp_latency_s later
        (or stamp_lead_s earlier) and delivered latency_s after its stamp, but not before the instant.
        """
        due = [(0.0, k, x, 0) for k, x in enumerate(self.sensors)]
        heapq.heapify(due)
        pending = []                      # (publish time, sequence, measurement)
        sequence, tick = 0, 0
        cached_t, cached_state = None, None
        while True:
            t_clock = tick / self.clock_hz
            t_sensor = due[0][0] if due else math.inf
            t_pending = pending[0][0] if pending else math.inf
            if min(t_clock, t_sensor, t_pending) > self.duration_s:
                return
            # At equal times: the clock tick first, then the sensors measure, then deliveries.
            if t_clock <= t_sensor and t_clock <= t_pending:
                tick += 1
                yield t_clock, None
            elif t_sensor <= t_pending:
                t, k, sensor, n = heapq.heappop(due)
                heapq.heappush(due, ((n + 1) / sensor.rate_hz, k, sensor, n + 1))
                if cached_t != t:
                    cached_t, cached_state = t, self.trajectory.state(t)
                m = sensor.measure(t, cached_state)
                if m is not None:
                    if sensor.stamp_latency_s > 0.0:   # stamped late: on reception of a stale measurement
                        m.true_stamp, m.stamp = t, t + sensor.stamp_latency_s
                    elif sensor.stamp_lead_s > 0.0:    # stamped early: describes stamp + stamp_lead_s
                        m.true_stamp, m.stamp = t, t - sensor.stamp_lead_s
                    # Never delivered before the instant it describes.
                    heapq.heappush(pending, (max(m.stamp + sensor.latency_s, t), sequence, m))
                    sequence += 1
            else:
                t, _, m = heapq.heappop(pending)
                yield t, m
