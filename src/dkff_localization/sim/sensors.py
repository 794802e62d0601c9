"""Vehicle sensor models: GPS, wheel odometry, IMU, steering angle, road height ahead, ground truth.

Each sensor has a rate [Hz], on/off, a latency [s] (stamped at measurement time, delivered later), a stamp
latency [s] (stamped that much after the instant the data describe: a stale measurement), its own seeded RNG and white Gaussian noise plus the listed biases. They read the true state (trajectory.TrueState)
and return plain measurement records; the ROS node turns them into messages. The camera and the 3D landmark
sensor live in camera.py and detections.py.
"""
from dataclasses import dataclass, field
from typing import Optional
import zlib

import numpy as np

from .frames import Transform, mount_from_dict, vehicle_rotation

GRAVITY_MPS2 = 9.80665


def sensor_rng(seed, name):
    """One independent, repeatable stream per sensor: switching a sensor off does not change the others."""
    return np.random.default_rng([int(seed) & 0xFFFFFFFF, zlib.crc32(name.encode())])


@dataclass
class Measurement:
    sensor: str
    stamp: float                      # [s] simulation time on the measurement's header
    frame_id: str
    data: dict = field(default_factory=dict)
    true_stamp: Optional[float] = None  # [s] instant the data describe when stamped late; None = stamp

    @property
    def describes_s(self):
        """[s] the instant the data describe (stamp - stamp_latency_s)."""
        return self.stamp if self.true_stamp is None else self.true_stamp


class Sensor:
    """Common parameters: enabled, rate_hz, latency_s, stamp_latency_s, frame_id, mount {xyz [m], rpy [rad]}."""
    default_rate_hz = 10.0
    default_frame = "base_link"
    default_mount = None

    def __init__(self, name, section, rng, world):
        self.name, self.rng, self.world = name, rng, world
        self.enabled = section.boolean("enabled", True)
        self.rate_hz = section.number("rate_hz", self.default_rate_hz, positive=True)
        self.latency_s = section.number("latency_s", 0.0, minimum=0.0)
        # A stale measurement (issue 8): the data describe t, the header says t + stamp_latency_s.
        self.stamp_latency_s = section.number("stamp_latency_s", 0.0, minimum=0.0)
        # The opposite: stamped this much *before* the instant the data describe (a receiver stamping a fix
        # with the time of its measurement epoch while the fix is for a later instant). Data at t, stamp t - lead.
        self.stamp_lead_s = section.number("stamp_lead_s", 0.0, minimum=0.0)
        if self.stamp_latency_s > 0.0 and self.stamp_lead_s > 0.0:
            section.fail("stamp_lead_s", "cannot be combined with stamp_latency_s (one of them must be 0)")
        self.frame_id = section.text("frame_id", self.default_frame)
        self.mount = mount_from_dict(section.raw("mount", self.default_mount), f"{section.where}.mount") \
            if self.default_mount is not None else Transform()
        self.configure(section)

    def configure(self, section):
        pass

    def measure(self, t, state):
        raise NotImplementedError

    def _gauss(self, sigma):
        return self.rng.normal(0.0, 1.0, np.shape(sigma)) * np.asarray(sigma, dtype=float)


def _cross(a, b):
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def base_pose(state):
    """map <- base_link transform of a true state."""
    return Transform(vehicle_rotation(state.yaw, state.alpha), state.position)


class GpsSensor(Sensor):
    """Antenna position (lever arm from the mount) + constant map-frame bias + white noise, as WGS84."""
    default_rate_hz, default_frame = 10.0, "gps"
    default_mount = {"xyz": [1.0, 0.0, 1.8], "rpy": [0.0, 0.0, 0.0]}

    def configure(self, s):
        self.sigma_m = np.array([s.number("sigma_horizontal_m", 0.5, minimum=0.0)] * 2
                                + [s.number("sigma_vertical_m", 1.0, minimum=0.0)])
        self.bias_m = s.vector("bias_m", [0.0, 0.0, 0.0], 3)
        self.outages = s.windows("outages_s")
        # Gauss-Markov (first-order, exponentially correlated) error on top of the white noise: the slowly
        # wandering error of a real receiver (multipath, atmosphere). Stationary from the first fix on.
        self.markov_sigma_m = np.array([s.number("markov_sigma_horizontal_m", 0.0, minimum=0.0)] * 2
                                       + [s.number("markov_sigma_vertical_m", 0.0, minimum=0.0)])
        self.markov_tau_s = s.number("markov_time_constant_s", 45.0, positive=True)
        # What the fix's covariance says: white only, or white + Gauss-Markov variance (a receiver's total).
        self.covariance_includes_markov = s.boolean("covariance_includes_markov", True)
        # Drawn only when configured, so that the white noise stream stays what it was without it.
        self.markov_on = bool(np.any(self.markov_sigma_m > 0.0))
        self.markov_m = self._gauss(self.markov_sigma_m) if self.markov_on else np.zeros(3)
        self.last_t = None

    def _step_markov(self, t):
        if self.markov_on and self.last_t is not None and t >= self.last_t:
            phi = np.exp(-(t - self.last_t) / self.markov_tau_s)
            self.markov_m = phi * self.markov_m + np.sqrt(1.0 - phi * phi) * self._gauss(self.markov_sigma_m)
        self.last_t = t

    def measure(self, t, state):
        self._step_markov(t)   # the error process runs through outages too
        if any(t0 <= t < t1 for t0, t1 in self.outages):
            return None
        antenna = base_pose(state).apply(self.mount.t)
        noisy = antenna + self.bias_m + self.markov_m + self._gauss(self.sigma_m)
        lat, lon, alt = self.world.geodesy.to_wgs84(noisy)
        variance = self.sigma_m**2 + (self.markov_sigma_m**2 if self.covariance_includes_markov else 0.0)
        return Measurement(self.name, t, self.frame_id, {
            "latitude": lat, "longitude": lon, "altitude": alt, "covariance": np.diag(variance),
            "true_position": antenna, "position": noisy, "markov_error": self.markov_m.copy()})


class WheelOdometrySensor(Sensor):
    """Speed along the road and body yaw rate (wheel speeds), and its own dead-reckoned odom pose.

    v_meas = v (1 + scale_error) + n_v; yaw_rate_meas = omega_z + bias + n_w with omega_z = yaw_rate cos(alpha)
    the rotation rate about base_link's z axis. The pose integrates these in the odom plane (midpoint rule).
    """
    default_rate_hz, default_frame = 50.0, "odom"

    def configure(self, s):
        self.child_frame_id = s.text("child_frame_id", "base_link")
        self.sigma_speed = s.number("sigma_speed_mps", 0.05, minimum=0.0)
        self.scale_error = s.number("speed_scale_error", 0.0)
        # A scale error drawn per drive (uniform in [low, high], this sensor's stream) replaces the fixed one.
        drawn = s.raw("speed_scale_error_range", None)
        if drawn is not None:
            low, high = s.vector("speed_scale_error_range", None, 2)
            if not -0.5 < low <= high < 0.5:
                s.fail("speed_scale_error_range", "must be [low, high] with -0.5 < low <= high < 0.5")
            self.scale_error = float(self.rng.uniform(low, high))
        self.sigma_yaw_rate = s.number("sigma_yaw_rate_radps", 0.005, minimum=0.0)
        self.yaw_rate_bias = s.number("yaw_rate_bias_radps", 0.0)
        self.pose = np.zeros(3)          # x [m], y [m], yaw [rad] in odom
        self.pose_variance = np.zeros(3)
        self.last_t = None

    def measure(self, t, state):
        v = state.speed * (1.0 + self.scale_error) + self._gauss(self.sigma_speed)
        w = state.body_rates[2] + self.yaw_rate_bias + self._gauss(self.sigma_yaw_rate)
        if self.last_t is not None:
            dt = t - self.last_t
            yaw_mid = self.pose[2] + 0.5 * w * dt
            self.pose += np.array([v * dt * np.cos(yaw_mid), v * dt * np.sin(yaw_mid), w * dt])
            # Growth of the dead-reckoning variance: white speed noise, and position error from heading error.
            self.pose_variance[2] += (self.sigma_yaw_rate * dt) ** 2
            self.pose_variance[:2] += (self.sigma_speed * dt) ** 2 + (v * dt) ** 2 * self.pose_variance[2]
        self.last_t = t
        return Measurement(self.name, t, self.frame_id, {
            "child_frame_id": self.child_frame_id, "speed": v, "yaw_rate": w, "pose": self.pose.copy(),
            "pose_variance": self.pose_variance.copy(),
            "twist_variance": np.array([self.sigma_speed**2, self.sigma_yaw_rate**2])})


class ImuSensor(Sensor):
    """Gyro (all axes) and specific force including gravity (REP-145), at the IMU's mount point and axes.

    Body-frame truth for R = Rz(yaw) Ry(-alpha): omega = (yaw_rate sin a, -alpha_rate, yaw_rate cos a),
    base_link acceleration a = (dv/dt, v omega_z, -v omega_y), gravity adds g (sin a, 0, cos a); at a lever arm r
    the point also feels domega/dt x r + omega x (omega x r).
    """
    default_rate_hz, default_frame = 100.0, "imu"
    default_mount = {"xyz": [0.0, 0.0, 0.3], "rpy": [0.0, 0.0, 0.0]}

    def configure(self, s):
        self.sigma_gyro = s.number("sigma_gyro_radps", 0.002, minimum=0.0)
        self.gyro_bias = s.vector("gyro_bias_radps", [0.0, 0.0, 0.0], 3)
        self.sigma_accel = s.number("sigma_accel_mps2", 0.05, minimum=0.0)
        self.accel_bias = s.vector("accel_bias_mps2", [0.0, 0.0, 0.0], 3)
        # A slowly drifting gyro bias: a random walk of this density from gyro_bias_radps on.
        self.gyro_bias_walk = s.number("gyro_bias_random_walk_radps_per_sqrt_s", 0.0, minimum=0.0)
        self.last_t = None

    def true_reading(self, t, state):
        """(gyro [rad/s], specific force [m/s^2]) in the IMU frame without noise."""
        w = state.body_rates
        h = 1e-3
        w_dot = (self.world.trajectory.state(t + h).body_rates - self.world.trajectory.state(t - h).body_rates) / (2 * h)
        a_base = np.array([state.accel - state.lateral_speed * w[2],
                           state.speed * w[2] + state.lateral_accel_extra, -state.speed * w[1]])
        gravity = GRAVITY_MPS2 * np.array([np.sin(state.alpha), 0.0, np.cos(state.alpha)])
        r = self.mount.t
        f_body = a_base + gravity + _cross(w_dot, r) + _cross(w, _cross(w, r))
        return self.mount.R.T @ w, self.mount.R.T @ f_body

    def measure(self, t, state):
        gyro, accel = self.true_reading(t, state)
        if self.gyro_bias_walk > 0.0 and self.last_t is not None and t >= self.last_t:
            step = self.gyro_bias_walk * np.sqrt(t - self.last_t)
            self.gyro_bias = self.gyro_bias + self._gauss(np.full(3, step))
        self.last_t = t
        return Measurement(self.name, t, self.frame_id, {
            "angular_velocity": gyro + self.gyro_bias + self._gauss(np.full(3, self.sigma_gyro)),
            "linear_acceleration": accel + self.accel_bias + self._gauss(np.full(3, self.sigma_accel)),
            "angular_velocity_variance": self.sigma_gyro**2, "linear_acceleration_variance": self.sigma_accel**2,
            "true_gyro_bias": self.gyro_bias.copy()})


class SteeringSensor(Sensor):
    """Front wheel angle phi = atan(L kappa) of the bicycle model, + bias + noise."""
    default_rate_hz = 50.0

    def configure(self, s):
        self.sigma = s.number("sigma_rad", 0.002, minimum=0.0)
        self.bias = s.number("bias_rad", 0.0)

    def measure(self, t, state):
        return Measurement(self.name, t, self.frame_id, {
            "angle": state.steering + self.bias + self._gauss(self.sigma), "variance": self.sigma**2})


class RoadHeightSensor(Sensor):
    """Height h [m] of the road point at distance_m ahead along the route, in base_link (eq 10's h).

    The point is the route centre at 3D arc length d ahead; h is its z in base_link, i.e. relative to the
    vehicle's own plane (h ~ c0 d^2/2 + c1 d^3/6, no grade term). No measurement past the route's end.
    """
    default_rate_hz = 10.0

    def configure(self, s):
        self.distance_m = s.number("distance_m", 20.0, positive=True)
        self.sigma = s.number("sigma_m", 0.05, minimum=0.0)

    def true_height(self, state):
        ahead = self.world.trajectory.point_ahead(state, self.distance_m)
        return None if ahead is None else float(base_pose(state).apply_inverse(ahead)[2])

    def measure(self, t, state):
        h = self.true_height(state)
        if h is None:
            return None
        return Measurement(self.name, t, self.frame_id, {
            "distance": self.distance_m, "height": h + self._gauss(self.sigma), "variance": self.sigma**2})


class GroundTruthSensor(Sensor):
    """The true base_link pose in map and its twist in base_link (no noise)."""
    default_rate_hz, default_frame = 50.0, "map"

    def configure(self, s):
        self.child_frame_id = s.text("child_frame_id", "base_link")

    def measure(self, t, state):
        return Measurement(self.name, t, self.frame_id, {
            "child_frame_id": self.child_frame_id, "state": state,
            "rotation": vehicle_rotation(state.yaw, state.alpha),
            "linear": np.array([state.speed, state.lateral_speed, 0.0]), "angular": state.body_rates})
