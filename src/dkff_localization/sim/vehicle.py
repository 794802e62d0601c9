"""A driven vehicle: a kinematic bicycle steered along the route by a controller, instead of a point that
follows the centreline exactly (trajectory.Trajectory).

The localizer's car profile assumes yaw_rate = v tan(phi) / L with the steering angle phi measured and no
side slip. A real car differs, and so does this model (vehicle.model: bicycle, docs/SIMULATOR.md):
- a pure-pursuit steering controller (lookahead max(lookahead_min_m, lookahead_time_s v)) commands the wheel
  angle, which follows at most steering_rate_limit_radps and lags with steering_time_constant_s, so the car
  cuts into curves and swings out of them instead of riding the centreline;
- understeer: the body yaw rate is r = v tan(delta) / (L (1 + K v^2)) (K = understeer_k_s2pm2), the driver
  steering more to hold the curve (the command divides by the same factor);
- lateral slip of the rear axle: side slip angle beta = -slip_rad_per_mps2 a_y (outwards in a turn, a_y =
  v r the lateral acceleration), so the rear axle moves with a lateral speed v tan(beta);
- a speed controller tracking the route's speed profile (slower in curves, `stops`: brake to a standstill at
  a distance along the route and wait there).

Integrated with a fixed step (Euler, step_s) up to the end of the drive and interpolated in between.
"""
import math

import numpy as np

from .trajectory import Trajectory, TrajectoryError, TrueState


class DrivenTrajectory:
    """The drive of a kinematic bicycle with steering and speed controllers along a RoutePath."""

    def __init__(self, path, duration_s, wheelbase_m=2.8, speed_mps=10.0, initial_speed_mps=None,
                 max_lateral_accel_mps2=2.0, accel_mps2=1.0, decel_mps2=2.0, speed_changes=(), stops=(),
                 lookahead_min_m=3.0, lookahead_time_s=0.6, steering_rate_limit_radps=0.6,
                 steering_time_constant_s=0.1, max_steering_rad=0.7, understeer_k_s2pm2=0.002,
                 slip_rad_per_mps2=0.004, step_s=0.005):
        if not (steering_rate_limit_radps > 0 and max_steering_rad > 0 and step_s > 0 and lookahead_min_m > 0):
            raise TrajectoryError("steering rate limit, max steering, lookahead and step must be > 0")
        self.path, self.wheelbase_m = path, float(wheelbase_m)
        # The reference speed over the route: the path-following profile (curve and braking limits).
        self.reference = Trajectory(path, wheelbase_m, speed_mps, initial_speed_mps, max_lateral_accel_mps2,
                                    accel_mps2, decel_mps2, speed_changes)
        self.stops = sorted((float(s["at_m"]), float(s["duration_s"])) for s in stops)
        self.step_s = float(step_s)
        self._integrate(float(duration_s) + 2.0, lookahead_min_m, lookahead_time_s, steering_rate_limit_radps,
                        steering_time_constant_s, max_steering_rad, understeer_k_s2pm2, slip_rad_per_mps2,
                        accel_mps2, decel_mps2)

    def _project(self, xy, i_guess):
        """Index of the path sample nearest to xy, searched in a window around the previous one."""
        lo, hi = max(0, i_guess - 20), min(len(self.path.x), i_guess + 60)
        d2 = (self.path.x[lo:hi] - xy[0]) ** 2 + (self.path.y[lo:hi] - xy[1]) ** 2
        return lo + int(np.argmin(d2))

    def _integrate(self, t_end, look_min, look_time, rate_limit, lag_s, max_delta, k_us, slip, accel, decel):
        p, L, dt = self.path, self.wheelbase_m, self.step_s
        n = int(math.ceil(t_end / dt)) + 1
        out = {k: np.zeros(n) for k in ("x", "y", "yaw", "v", "r", "delta", "vy", "l", "i")}
        x, y, yaw = p.x[0], p.y[0], p.yaw[0]
        v = float(self.reference.v[0])
        delta, i, stops = 0.0, 0, list(self.stops)
        hold_until, end_l = None, float(p.l[-1])
        for k in range(n):
            t = k * dt
            i = self._project((x, y), i)
            l_here = float(p.l[i])
            # Speed: track the profile looked ahead by the controller's reaction; brake for the next stop.
            v_ref = float(np.interp(l_here + max(0.5 * v, 2.0), p.l, self.reference.v))
            if stops:
                to_stop = stops[0][0] - l_here
                v_ref = min(v_ref, math.sqrt(max(2.0 * 0.8 * decel * max(to_stop - 0.3, 0.0), 0.0)))
                if to_stop < 1.0 and v <= 0.0 and hold_until is None:   # standing at the stop: wait
                    hold_until = t + stops[0][1]
            if hold_until is not None:
                v_ref = 0.0
                if t >= hold_until:
                    stops.pop(0)
                    hold_until = None
            if end_l - l_here < 0.6 and not p.closed:
                v_ref = 0.0
            # Proportional speed control; to a standstill with a firm brake rather than creeping.
            a = min(max((v_ref - v) / 0.4, -1.5 * decel), accel) if v_ref > 0.0 else -1.5 * decel
            # Steering: pure pursuit on the centreline, understeer compensated, rate limited and lagged.
            ld = max(look_min, look_time * v)
            j = min(int(np.searchsorted(p.l, l_here + ld)), len(p.x) - 1)
            dx, dy = p.x[j] - x, p.y[j] - y
            bearing = math.atan2(dy, dx) - yaw
            dist = max(math.hypot(dx, dy), 1e-3)
            kappa_cmd = 2.0 * math.sin(bearing) / dist
            delta_cmd = max(-max_delta, min(max_delta, math.atan(L * (1.0 + k_us * v * v) * kappa_cmd)))
            d_dot = (delta_cmd - delta) / max(lag_s, dt)
            d_dot = max(-rate_limit, min(rate_limit, d_dot))
            r = v * math.tan(delta) / (L * (1.0 + k_us * v * v))
            beta = -slip * v * r
            vy = v * math.tan(beta)
            ca = math.cos(float(p.alpha[i]))
            for key, value in (("x", x), ("y", y), ("yaw", yaw), ("v", v), ("r", r), ("delta", delta),
                               ("vy", vy), ("l", l_here), ("i", i)):
                out[key][k] = value
            c, s = math.cos(yaw), math.sin(yaw)
            x += (v * c - vy * s) * ca * dt
            y += (v * s + vy * c) * ca * dt
            yaw += r / ca * dt
            delta += d_dot * dt
            v = max(v + a * dt, 0.0)
        self._tab = out
        self._a = np.gradient(out["v"], dt)
        self._vy_dot = np.gradient(out["vy"], dt)
        moving = np.nonzero(out["v"] > 1e-3)[0]
        self.end_time_s = float(moving[-1] * dt) if len(moving) else 0.0

    def _interp(self, key, u, k):
        tab = self._tab[key]
        return float(tab[k] + u * (tab[k + 1] - tab[k]))

    def state(self, t_s):
        t_s = min(max(float(t_s), 0.0), (len(self._tab["x"]) - 2) * self.step_s)
        f = t_s / self.step_s
        k = min(int(f), len(self._tab["x"]) - 2)
        u = f - k
        g = self.path.at_l(self._interp("l", u, k))
        x, y = self._interp("x", u, k), self._interp("y", u, k)
        v, r = self._interp("v", u, k), self._interp("r", u, k)
        ca = math.cos(g["alpha"])
        return TrueState(t=t_s, position=np.array([x, y, g["z"]], dtype=float), yaw=self._interp("yaw", u, k),
                         alpha=float(g["alpha"]), yaw_rate=r / ca, alpha_rate=float(g["dalpha_dsigma"] * v * ca),
                         speed=v, accel=float(self._a[k] + u * (self._a[k + 1] - self._a[k])),
                         steering=self._interp("delta", u, k), kappa=r / v if v > 0.1 else float(g["kappa"]),
                         distance=self._interp("l", u, k), lateral_speed=self._interp("vy", u, k),
                         lateral_accel_extra=float(self._vy_dot[k]))

    # The road point distance_m ahead of the state's place on the route (state.distance), as for the path follower.
    point_ahead = Trajectory.point_ahead

    def max_cross_track_m(self):
        """Largest distance of the driven rear axle from the route centreline [m] (how far it deviates)."""
        i = self._tab["i"].astype(int)
        return float(np.max(np.hypot(self._tab["x"] - self.path.x[i], self._tab["y"] - self.path.y[i])))

    def peak(self, key):
        """max |value| of a tabulated quantity: r [rad/s], delta [rad], v [m/s], vy [m/s]."""
        return float(np.max(np.abs(self._tab[key])))
