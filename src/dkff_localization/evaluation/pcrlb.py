"""Posterior Cramér-Rao lower bound (PCRLB) along the true trajectory (Tichavský, Muravchik, Nehorai 1998).

For x_{k+1} = f(x_k) + w_k, w_k ~ N(0, Q_k), z_k = h(x_k) + v_k, v_k ~ N(0, R_k), the Fisher information J_k of
the state obeys J_{k+1} = D22 - D21 (J_k + D11)^-1 D12 with D11 = E[F^T Q^-1 F], D12 = D21^T = -E[F]^T Q^-1,
D22 = Q^-1 + E[H^T R^-1 H]. The expectations are taken at the true states (the simulator's), with the model's
process noise and the sensors' true measurement noise, so RMSE / sqrt(PCRLB) says how far an estimator is
from the best any estimator could do under the filter's own model (1 = efficient).

The same recursion in covariance form, J_{k+1} = (F J_k^-1 F^T + Q)^-1 + H^T R^-1 H (matrix inversion lemma),
also holds for a singular Q; the step uses it when Q is too ill-conditioned to invert.
"""
import numpy as np

from . import pcrlb_models as pm


def _spd_inverse(A):
    """Inverse of a symmetric positive definite matrix through its Cholesky factor (symmetrized)."""
    A = 0.5 * (A + A.T)
    L = np.linalg.cholesky(A)
    Li = np.linalg.solve(L, np.eye(len(A)))
    return Li.T @ Li


def tichavsky_step(J, F, Q, info):
    """One step of the Tichavský recursion (needs an invertible Q)."""
    Qi = _spd_inverse(Q)
    D11 = F.T @ Qi @ F
    D12 = -F.T @ Qi
    D22 = Qi + info
    J1 = D22 - D12.T @ np.linalg.solve(J + D11, D12)
    return 0.5 * (J1 + J1.T)


def covariance_form_step(J, F, Q, info):
    """The same step through the predicted covariance F J^-1 F^T + Q (any positive semidefinite Q)."""
    P = F @ _spd_inverse(J) @ F.T + Q
    J1 = _spd_inverse(P) + info
    return 0.5 * (J1 + J1.T)


def pcrlb_step(J, F, Q, info, max_condition=1e9):
    """Tichavský's step when Q is safely invertible, else the equivalent covariance form."""
    w = np.linalg.eigvalsh(0.5 * (Q + Q.T))
    if w[0] > 0.0 and w[-1] / w[0] < max_condition:
        return tichavsky_step(J, F, Q, info)
    return covariance_form_step(J, F, Q, info)


def true_filter_state(trajectory, t_s, dt_s=0.05):
    """The simulator's true state at t_s in the 13-state layout. c0 = d alpha / d l along the 3D arc length
    (eq 4: d alpha/dt = c0 v); c1 = d c0 / d l by a central difference over +-dt_s (eq 3)."""
    def c0_of(s):
        return s.alpha_rate / s.speed if s.speed > 0.1 else 0.0
    s = trajectory.state(t_s)
    x = np.zeros(pm.FULL_SIZE)
    x[pm.X:pm.Z + 1] = s.position
    x[pm.VX:pm.VZ + 1] = s.velocity
    x[pm.YAW], x[pm.YAW_RATE], x[pm.ALPHA], x[pm.ALPHA_RATE] = s.yaw, s.yaw_rate, s.alpha, s.alpha_rate
    x[pm.PHI] = s.steering
    x[pm.C0] = c0_of(s)
    if s.speed > 0.1:
        ahead, behind = trajectory.state(t_s + dt_s), trajectory.state(max(t_s - dt_s, 0.0))
        dl = ahead.distance - behind.distance
        x[pm.C1] = (c0_of(ahead) - c0_of(behind)) / dl if dl > 1e-6 else 0.0
    return x


class PcrlbRecursion:
    """The bound along a sequence of epochs: start(t, J0), then for each later epoch step(t, x_true, info)
    where info is the summed H^T R^-1 H of the measurements at t on the layout's states."""

    def __init__(self, model: str, noise: pm.MotionNoise):
        self.columns = pm.layout(model)
        self.noise = noise
        self.J = None
        self.t = None
        self.stamps, self.covariances, self.truth = [], [], []

    @property
    def size(self):
        return len(self.columns)

    def start(self, t_s, x_true, J0):
        self.J, self.t = np.array(J0, dtype=float), float(t_s)
        self._record(x_true)

    def step(self, t_s, x_true, info):
        if self.J is None:
            raise RuntimeError("PcrlbRecursion.step before start")
        dt = float(t_s) - self.t
        if dt > 0.0:
            F, Q = pm.discretize(x_true, dt, self.noise, self.columns)
            self.J = pcrlb_step(self.J, F, Q, info)
        else:                                   # same epoch: only information is added
            self.J = self.J + info
        self.t = float(t_s)
        self._record(x_true)

    def _record(self, x_true):
        self.stamps.append(self.t)
        self.covariances.append(_spd_inverse(self.J))
        self.truth.append(np.asarray(x_true, dtype=float).copy())

    def position_bounds(self):
        """(stamps [s], lateral variance, longitudinal variance [m^2]) of the bound, rotated into the true
        heading frame like evaluation.metrics."""
        P = np.array(self.covariances)
        x = np.array(self.truth)
        ix = list(self.columns).index(pm.X)
        iy = list(self.columns).index(pm.Y)
        c, s = np.cos(x[:, pm.YAW]), np.sin(x[:, pm.YAW])
        pxx, pyy, pxy = P[:, ix, ix], P[:, iy, iy], P[:, ix, iy]
        lon = c * c * pxx + 2 * c * s * pxy + s * s * pyy
        lat = s * s * pxx - 2 * c * s * pxy + c * c * pyy
        return np.array(self.stamps), lat, lon


def rms_bound(stamps_s, variance, t_from_s=None, t_to_s=None):
    """sqrt of the time-averaged bound variance over [t_from, t_to]: the lowest achievable RMSE there."""
    t = np.asarray(stamps_s, dtype=float)
    keep = np.ones(len(t), dtype=bool)
    if t_from_s is not None:
        keep &= t >= t_from_s
    if t_to_s is not None:
        keep &= t <= t_to_s
    v = np.asarray(variance, dtype=float)[keep]
    return float(np.sqrt(np.mean(v))) if len(v) else float("nan")
