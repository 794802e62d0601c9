"""The true vehicle motion along a route: path geometry, speed profile and the state over time.

Geometry is tabulated over the horizontal arc length sigma [m] at a fine uniform step. The road height is
z = z_base(x, y) + elevation(x, y): z_base is either an analytic ElevationProfile the map's own heights were
made with (the demo town) or the map centreline's heights; the climb angle alpha = atan(dz/dsigma).
The vehicle (base_link under the rear axle, no side slip) follows the path: yaw = path heading,
yaw rate = kappa * v cos(alpha) (kappa the horizontal curvature), steering phi = atan(L kappa) (bicycle model,
reference at the rear axle), alpha rate = dalpha/dsigma * v cos(alpha). The speed v is along the 3D road;
between table samples the acceleration is constant, so position, speed and time are mutually exact.
"""
from dataclasses import dataclass

import numpy as np


class TrajectoryError(ValueError):
    pass


def _gaussian_smooth(values, sigma_samples, closed):
    """Gaussian smoothing along axis 0; open ends are extended by point reflection so lines stay lines."""
    if sigma_samples <= 0.0 or len(values) < 3:
        return values.copy()
    half = int(np.ceil(3.0 * sigma_samples))
    k = np.arange(-half, half + 1)
    w = np.exp(-0.5 * (k / sigma_samples) ** 2)
    w /= w.sum()
    n = len(values)
    if closed:
        idx = np.arange(-half, n + half) % n
        padded = values[idx]
    else:
        half_eff = min(half, n - 1)
        head = 2.0 * values[0] - values[half_eff:0:-1]
        tail = 2.0 * values[-1] - values[-2:-half_eff - 2:-1]
        padded = np.concatenate([np.repeat(head[:1], half - half_eff, axis=0), head, values, tail,
                                 np.repeat(tail[-1:], half - half_eff, axis=0)])
    out = np.empty_like(values)
    for j in range(values.shape[1]):
        out[:, j] = np.convolve(padded[:, j], w, mode="valid")
    return out


def _resample(points, step_m):
    """Points at uniform horizontal arc length step (linear between input points)."""
    d = np.linalg.norm(np.diff(points[:, :2], axis=0), axis=1)
    s = np.concatenate(([0.0], np.cumsum(d)))
    n = max(2, int(np.round(s[-1] / step_m)) + 1)
    s_new = np.linspace(0.0, s[-1], n)
    return np.column_stack([np.interp(s_new, s, points[:, j]) for j in range(points.shape[1])])


def _extend(v, k, closed):
    """v with k samples added at each end: wrapped around a closed route (last sample = first), else
    point-reflected (a straight or linear end continues straight). Angles are unwrapped, so this holds too."""
    if closed:
        period = v[-1] - v[0]
        return np.concatenate([v[-k - 1:-1] - period, v, v[1:k + 1] + period])
    return np.concatenate([2.0 * v[0] - v[k:0:-1], v, 2.0 * v[-1] - v[-2:-k - 2:-1]])


class RoutePath:
    """Horizontal and vertical geometry of a route polyline, tabulated over sigma."""

    def __init__(self, points, closed=False, laps=1, elevation=None, base_surface=None, smoothing_m=1.0,
                 step_m=0.25):
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] not in (2, 3) or not np.all(np.isfinite(pts)):
            raise TrajectoryError("route points must be a finite (N, 2) or (N, 3) array")
        if pts.shape[1] == 2:
            pts = np.column_stack([pts, np.zeros(len(pts))])
        keep = np.concatenate(([True], np.linalg.norm(np.diff(pts[:, :2], axis=0), axis=1) > 1e-6))
        pts = pts[keep]
        if closed and len(pts) > 2 and np.linalg.norm(pts[-1, :2] - pts[0, :2]) < 1e-6:
            pts = pts[:-1]
        if len(pts) < 2:
            raise TrajectoryError("a route needs at least two distinct points")
        if closed:
            pts = np.vstack([pts] * max(1, int(laps)) + [pts[:1]])
        self.closed = closed
        fine = _resample(pts, step_m)
        if closed:   # periodic smoothing: the last sample repeats the first
            fine = _gaussian_smooth(fine[:-1], smoothing_m / step_m, closed=True)
            fine = _resample(np.vstack([fine, fine[:1]]), step_m)
        else:
            fine = _resample(_gaussian_smooth(fine, smoothing_m / step_m, closed=False), step_m)
        x, y, z_map = fine[:, 0], fine[:, 1], fine[:, 2]
        seg = np.linalg.norm(np.diff(fine[:, :2], axis=0), axis=1)
        self.sigma = np.concatenate(([0.0], np.cumsum(seg)))
        self.x, self.y = x, y
        # Heading and curvature from central differences over +-1 m: a chord between symmetric samples is
        # parallel to the tangent of a circle, and the wide baseline keeps resampling noise out of kappa.
        k = min(max(1, int(round(1.0 / step_m))), len(x) - 1)
        xe, ye, se = (_extend(v, k, closed) for v in (x, y, self.sigma))
        yaw = np.unwrap(np.arctan2(ye[2 * k:] - ye[:-2 * k], xe[2 * k:] - xe[:-2 * k]))
        yaw_e = _extend(yaw, k, closed)
        self.yaw = yaw
        self.kappa = (yaw_e[2 * k:] - yaw_e[:-2 * k]) / (se[2 * k:] - se[:-2 * k])
        t = np.column_stack([np.cos(self.yaw), np.sin(self.yaw)])
        if base_surface is not None:
            z = base_surface.height(x, y)
            grade = np.sum(base_surface.gradient(x, y) * t, axis=1)
        else:
            z = z_map
            grade = np.gradient(z_map, self.sigma)
        if elevation is not None:
            z = z + elevation.height(x, y)
            grade = grade + np.sum(elevation.gradient(x, y) * t, axis=1)
        self.z, self.grade = z, grade
        self.alpha = np.arctan(grade)
        self.dalpha_dsigma = np.gradient(self.alpha, self.sigma)
        # 3D arc length: dl = dsigma / cos(alpha), trapezoidal.
        sec = np.sqrt(1.0 + grade**2)
        self.l = np.concatenate(([0.0], np.cumsum(0.5 * (sec[1:] + sec[:-1]) * seg)))
        self._cos_yaw, self._sin_yaw = np.cos(self.yaw), np.sin(self.yaw)

    @property
    def length_m(self):
        return self.l[-1]

    def at_l(self, l_m):
        """Geometry at one 3D arc length l [m] (clamped to the route), as a dict of floats."""
        l_m = min(max(float(l_m), 0.0), float(self.l[-1]))
        i = min(max(int(np.searchsorted(self.l, l_m, side="right")) - 1, 0), len(self.l) - 2)
        sigma = self.sigma[i] + (self.sigma[i + 1] - self.sigma[i]) * (l_m - self.l[i]) / (self.l[i + 1] - self.l[i])
        h = self.sigma[i + 1] - self.sigma[i]
        u = (sigma - self.sigma[i]) / h
        h00, h10, h01, h11 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u, -2 * u**3 + 3 * u**2, u**3 - u**2

        def hermite(v, dv):
            return h00 * v[i] + h10 * h * dv[i] + h01 * v[i + 1] + h11 * h * dv[i + 1]

        def linear(v):
            return v[i] + u * (v[i + 1] - v[i])

        return {"sigma": sigma, "x": hermite(self.x, self._cos_yaw), "y": hermite(self.y, self._sin_yaw),
                "z": hermite(self.z, self.grade), "yaw": linear(self.yaw), "kappa": linear(self.kappa),
                "alpha": linear(self.alpha), "dalpha_dsigma": linear(self.dalpha_dsigma)}


@dataclass
class TrueState:
    """Ground truth of base_link at time t [s]: map-frame position [m], attitude and rates, speed [m/s]."""
    t: float
    position: np.ndarray
    yaw: float            # [rad], from the map x axis (unwrapped)
    alpha: float          # climb angle [rad], nose up positive
    yaw_rate: float       # d yaw / dt [rad/s] (map frame)
    alpha_rate: float     # d alpha / dt [rad/s]
    speed: float          # along the road [m/s]
    accel: float          # d speed / dt [m/s^2]
    steering: float       # front wheel angle phi [rad]
    kappa: float          # horizontal path curvature [1/m]
    distance: float       # 3D distance driven [m]
    lateral_speed: float = 0.0        # side slip: base_link y velocity [m/s] (vehicle.model bicycle)
    lateral_accel_extra: float = 0.0  # d lateral_speed / dt [m/s^2]

    @property
    def velocity(self):
        """Map-frame velocity [m/s]: horizontal v cos(alpha) along yaw (plus the side slip to its left),
        vertical v sin(alpha)."""
        ca = np.cos(self.alpha)
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        vy = self.lateral_speed
        return np.array([ca * (self.speed * c - vy * s), ca * (self.speed * s + vy * c),
                         self.speed * np.sin(self.alpha)])

    @property
    def body_rates(self):
        """Angular velocity in base_link for R = Rz(yaw) Ry(-alpha): (yaw_rate sin a, -alpha_rate, yaw_rate cos a)."""
        return np.array([self.yaw_rate * np.sin(self.alpha), -self.alpha_rate, self.yaw_rate * np.cos(self.alpha)])


class Trajectory:
    """Speed profile along a RoutePath and the state over time (starting at t = 0)."""

    def __init__(self, path, wheelbase_m=2.8, speed_mps=10.0, initial_speed_mps=None, max_lateral_accel_mps2=2.0,
                 accel_mps2=1.0, decel_mps2=2.0, speed_changes=()):
        if not (wheelbase_m > 0 and speed_mps > 0 and max_lateral_accel_mps2 > 0 and accel_mps2 > 0
                and decel_mps2 > 0):
            raise TrajectoryError("wheelbase, speed, lateral accel, accel and decel must be > 0")
        self.path, self.wheelbase_m = path, float(wheelbase_m)
        l = path.l
        v_set = np.full(len(l), float(speed_mps))
        for change in sorted(speed_changes, key=lambda c: float(c["at_m"])):
            v_new = float(change["speed_mps"])
            if not v_new > 0:
                raise TrajectoryError("speed_changes speed_mps must be > 0")
            v_set[l >= float(change["at_m"])] = v_new
        # Slower in curves: |kappa| v^2 <= a_lat.
        v_lim = np.minimum(v_set, np.sqrt(max_lateral_accel_mps2 / np.maximum(np.abs(path.kappa), 1e-9)))
        v0 = v_lim[0] if initial_speed_mps is None else min(float(initial_speed_mps), v_lim[0])
        v_lim[0] = max(v0, 0.0)
        v_lim[-1] = 0.0   # the vehicle brakes to a stop where the route (or the last lap) ends
        dl = np.diff(l)
        v2 = v_lim**2
        for i in range(len(l) - 1):          # acceleration limit, forward
            v2[i + 1] = min(v2[i + 1], v2[i] + 2.0 * accel_mps2 * dl[i])
        for i in range(len(l) - 2, -1, -1):  # braking limit, backward
            v2[i] = min(v2[i], v2[i + 1] + 2.0 * decel_mps2 * dl[i])
        self.v = np.sqrt(np.maximum(v2, 0.0))
        if self.v[0] <= 0.0 and self.v[1] <= 0.0:
            raise TrajectoryError("the vehicle cannot start moving")
        self.a = (v2[1:] - v2[:-1]) / (2.0 * dl)     # constant within each interval
        with np.errstate(divide="ignore"):
            dt = np.where(self.v[1:] + self.v[:-1] > 0.0, 2.0 * dl / (self.v[1:] + self.v[:-1]), np.inf)
        self.t = np.concatenate(([0.0], np.cumsum(dt)))
        self.end_time_s = self.t[np.isfinite(self.t)][-1]

    def _along(self, t_s):
        """(distance l [m], speed [m/s], accel [m/s^2]) at time t."""
        if t_s <= 0.0:
            return 0.0, self.v[0], self.a[0]
        if t_s >= self.end_time_s:
            return self.path.l[-1], 0.0, 0.0
        i = min(int(np.searchsorted(self.t, t_s, side="right")) - 1, len(self.a) - 1)
        tau, a = t_s - self.t[i], self.a[i]
        return self.path.l[i] + self.v[i] * tau + 0.5 * a * tau * tau, self.v[i] + a * tau, a

    def state(self, t_s):
        l_m, v, a = self._along(float(t_s))
        g = self.path.at_l(l_m)
        ca = np.cos(g["alpha"])
        kappa = float(g["kappa"])
        return TrueState(t=float(t_s), position=np.array([g["x"], g["y"], g["z"]], dtype=float), yaw=float(g["yaw"]),
                         alpha=float(g["alpha"]), yaw_rate=float(kappa * v * ca),
                         alpha_rate=float(g["dalpha_dsigma"] * v * ca), speed=float(v), accel=float(a),
                         steering=float(np.arctan(self.wheelbase_m * kappa)), kappa=kappa, distance=float(l_m))

    def point_ahead(self, state, distance_m):
        """Road point [m] (map frame) at 3D arc length distance_m ahead of the state, or None past the end."""
        l_m = state.distance + distance_m
        if l_m > self.path.l[-1]:
            return None
        g = self.path.at_l(l_m)
        return np.array([g["x"], g["y"], g["z"]], dtype=float)
