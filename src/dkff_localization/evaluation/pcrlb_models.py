"""Motion and measurement models for the posterior Cramér-Rao lower bound (pcrlb.py), in numpy.

Written from the model's equations (paper eq 1-5, 9-18; the continuous model of the Filter3D/Filter2D
process noise), independently of the C++ core: the motion model is the continuous ODE, linearized by central
differences and discretized with the matrix exponential (Van Loan), and every measurement Jacobian is a
central difference of h(x). All functions are vectorized over a leading batch axis of states.

State layout (13, Filter3D, eq 5): x y z vx vy vz yaw yaw_rate alpha alpha_rate phi c0 c1; Filter2D (eq 6)
is the subspace x y vx vy yaw yaw_rate phi of the flat road (z, vz, alpha, alpha_rate, c0, c1 = 0).
R_map_base = Rz(yaw) Ry(-alpha), alpha the climb angle (nose up positive).
"""
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

X, Y, Z, VX, VY, VZ, YAW, YAW_RATE, ALPHA, ALPHA_RATE, PHI, C0, C1 = range(13)
FULL_SIZE = 13
LAYOUT_2D = np.array([X, Y, VX, VY, YAW, YAW_RATE, PHI])
LAYOUT_3D = np.arange(FULL_SIZE)


def layout(model):
    """Indices into the 13-state vector of the filter's states: '3d' or '2d'."""
    if model == "3d":
        return LAYOUT_3D
    if model == "2d":
        return LAYOUT_2D
    raise ValueError("model must be '2d' or '3d', got %r" % (model,))


@dataclass
class MotionNoise:
    """The process model's parameters (config/default.yaml `motion`; the same names without units)."""
    wheelbase_m: float = 2.7
    car: bool = True
    accel_psd: float = 1.0                 # [m^2/s^3] forward acceleration
    side_slip_psd: float = 0.01            # [m^2/s^3] body-lateral and body-vertical acceleration
    side_slip_time_constant_s: float = 0.5
    yaw_accel_psd: float = 0.1             # [rad^2/s^3] skid: yaw-rate random walk
    yaw_slip_psd: float = 0.05             # [rad^2/s^3] car: yaw-rate deviation from the bicycle rate
    yaw_slip_time_constant_s: float = 1.0
    steering_rate_psd: float = 0.1         # [rad^2/s]
    pitch_accel_psd: float = 1e-4          # [rad^2/s^3]
    pitch_time_constant_s: float = 0.5
    c1_psd: float = 1e-10                  # [1/(m^4 s)]

    @staticmethod
    def from_config(motion: dict, car: bool = True):
        """From the localizer's `motion` parameter dict (missing keys keep their defaults)."""
        keys = {"wheelbase": "wheelbase_m", "accel_psd": "accel_psd", "side_slip_psd": "side_slip_psd",
                "side_slip_time_constant": "side_slip_time_constant_s", "yaw_accel_psd": "yaw_accel_psd",
                "yaw_slip_psd": "yaw_slip_psd", "yaw_slip_time_constant": "yaw_slip_time_constant_s",
                "steering_rate_psd": "steering_rate_psd", "pitch_accel_psd": "pitch_accel_psd",
                "pitch_time_constant": "pitch_time_constant_s", "c1_psd": "c1_psd"}
        n = MotionNoise(car=car)
        for key, attr in keys.items():
            if key in (motion or {}):
                setattr(n, attr, float(motion[key]))
        return n


def rotation(yaw, alpha):
    """R_map_base = Rz(yaw) Ry(-alpha), batched: (..., 3, 3)."""
    yaw, alpha = np.asarray(yaw, dtype=float), np.asarray(alpha, dtype=float)
    cy, sy, ca, sa = np.cos(yaw), np.sin(yaw), np.cos(alpha), np.sin(alpha)
    R = np.zeros(yaw.shape + (3, 3))
    R[..., 0, 0], R[..., 0, 1], R[..., 0, 2] = cy * ca, -sy, -cy * sa
    R[..., 1, 0], R[..., 1, 1], R[..., 1, 2] = sy * ca, cy, -sy * sa
    R[..., 2, 0], R[..., 2, 1], R[..., 2, 2] = sa, 0.0, ca
    return R


def body_velocity(x):
    """(..., 3) the map velocity in base_link: forward u, lateral, vertical."""
    R = rotation(x[..., YAW], x[..., ALPHA])
    return np.einsum("...ji,...j->...i", R, x[..., VX:VZ + 1])


def continuous_dynamics(x, noise: MotionNoise):
    """dx/dt of the mean (no noise) for states (..., 13).

    The body velocity b = R^T v keeps its forward part and relaxes its lateral/vertical slip to zero; yaw and
    alpha integrate their rates; the yaw rate relaxes to the bicycle rate u tan(phi) / (L cos(alpha)) (car,
    eq 1); the pitch rate relaxes to c0 u (eq 4) whose own derivative is c1 u^2 (eq 3); dc0/dt = c1 u."""
    x = np.asarray(x, dtype=float)
    yaw, r, alpha, q = x[..., YAW], x[..., YAW_RATE], x[..., ALPHA], x[..., ALPHA_RATE]
    phi, c0, c1 = x[..., PHI], x[..., C0], x[..., C1]
    R = rotation(yaw, alpha)
    b = np.einsum("...ji,...j->...i", R, x[..., VX:VZ + 1])
    u = b[..., 0]
    # dR/dt = R [w]x with the body angular velocity w = (r sin a, -q, r cos a) of R = Rz(yaw) Ry(-alpha).
    w = np.stack([r * np.sin(alpha), -q, r * np.cos(alpha)], axis=-1)
    b_dot = np.zeros_like(b)
    b_dot[..., 1:] = -b[..., 1:] / noise.side_slip_time_constant_s
    v_dot = np.einsum("...ij,...j->...i", R, np.cross(w, b) + b_dot)
    dx = np.zeros_like(x)
    dx[..., X:Z + 1] = x[..., VX:VZ + 1]
    dx[..., VX:VZ + 1] = v_dot
    dx[..., YAW] = r
    if noise.car:
        r_bicycle = u * np.tan(phi) / (noise.wheelbase_m * np.cos(alpha))
        dx[..., YAW_RATE] = (r_bicycle - r) / noise.yaw_slip_time_constant_s
    dx[..., ALPHA] = q
    dx[..., ALPHA_RATE] = (c0 * u - q) / noise.pitch_time_constant_s + c1 * u * u
    dx[..., C0] = c1 * u
    return dx


def noise_input(x, noise: MotionNoise):
    """(G (13, 7), Qc (7,)): where each white-noise input enters dx/dt, and its spectral density."""
    R = rotation(x[YAW], x[ALPHA])
    G = np.zeros((FULL_SIZE, 7))
    G[VX:VZ + 1, 0:3] = R                  # body forward, lateral, vertical acceleration
    G[YAW_RATE, 3] = 1.0
    G[PHI, 4] = 1.0
    G[ALPHA_RATE, 5] = 1.0
    G[C1, 6] = 1.0
    qc = np.array([noise.accel_psd, noise.side_slip_psd, noise.side_slip_psd,
                   noise.yaw_slip_psd if noise.car else noise.yaw_accel_psd, noise.steering_rate_psd,
                   noise.pitch_accel_psd, noise.c1_psd])
    return G, qc


def numeric_jacobian(f, x, columns, step=1e-6):
    """d f / d x[columns] by central differences, with f vectorized over a leading batch axis."""
    x = np.asarray(x, dtype=float)
    n = len(columns)
    batch = np.repeat(x[None, :], 2 * n, axis=0)
    h = step * np.maximum(1.0, np.abs(x[columns]))
    for k, c in enumerate(columns):
        batch[2 * k, c] += h[k]
        batch[2 * k + 1, c] -= h[k]
    out = np.asarray(f(batch), dtype=float)
    diff = out[0::2] - out[1::2]
    return (diff.reshape(n, -1) / (2.0 * h[:, None])).T


def discretize(x_true, dt_s, noise: MotionNoise, columns):
    """(F, Q) of the model linearized at x_true over dt_s, on the states `columns` (Van Loan, 1978):
    F = expm(A dt), Q = integral of expm(A s) G Qc G^T expm(A s)^T ds."""
    A = numeric_jacobian(lambda b: continuous_dynamics(b, noise), x_true, columns)[columns]
    G, qc = noise_input(x_true, noise)
    G = G[columns]
    n = len(columns)
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n] = -A
    M[:n, n:] = (G * qc) @ G.T
    M[n:, n:] = A.T
    E = expm(M * dt_s)
    F = E[n:, n:].T
    Q = F @ E[:n, n:]
    return F, 0.5 * (Q + Q.T)


# --- measurement functions h(x), batched over states (..., 13) -------------------------------------------

def _to_frame(x, X_map, mount_R, mount_t):
    """Map points (M, 3) in a sensor frame mounted at (mount_R, mount_t) on base_link: (..., M, 3)."""
    R = rotation(x[..., YAW], x[..., ALPHA])
    d = np.asarray(X_map, dtype=float)[None, :, :] - x[..., None, X:Z + 1].reshape(-1, 1, 3)
    q_base = np.einsum("bji,bmj->bmi", R.reshape(-1, 3, 3), d)
    return np.einsum("ji,bmj->bmi", mount_R, q_base - mount_t)


def h_point3d(x, X_map, mount_R, mount_t):
    """Landmarks seen by a 3D sensor (eq 12): (batch, 3 M)."""
    return _to_frame(np.atleast_2d(x), X_map, mount_R, mount_t).reshape(len(np.atleast_2d(x)), -1)


def h_camera_points(x, X_map, optical_R, optical_t, K):
    """Pinhole pixels (u, v) of map landmarks (eq 14): (batch, 2 M)."""
    p = _to_frame(np.atleast_2d(x), X_map, optical_R, optical_t)
    u = K[0, 2] + K[0, 0] * p[..., 0] / p[..., 2]
    v = K[1, 2] + K[1, 1] * p[..., 1] / p[..., 2]
    return np.stack([u, v], axis=-1).reshape(len(p), -1)


def h_camera_lines(x, A_map, B_map, optical_R, optical_t, K):
    """Hesse form (rho [px], gamma [rad]) about the principal point (eq 18) of the image lines of the 3D
    lines through A and B (both in front of the camera): (batch, 2 M). The image line is l = a x b of the
    homogeneous pixels, equivalent to [l]x = P L P^T with the Pluecker matrix L = A B^T - B A^T (eq 16-17)."""
    x = np.atleast_2d(x)
    pa, pb = _to_frame(x, A_map, optical_R, optical_t), _to_frame(x, B_map, optical_R, optical_t)
    a, b = np.einsum("ij,bmj->bmi", K, pa), np.einsum("ij,bmj->bmi", K, pb)
    ln = np.cross(a, b)
    # Line in pixels l1 u + l2 v + l3 = 0; about the principal point: l1 (u-cx) + l2 (v-cy) + l3' = 0.
    l3 = ln[..., 2] + ln[..., 0] * K[0, 2] + ln[..., 1] * K[1, 2]
    norm = np.hypot(ln[..., 0], ln[..., 1])
    sign = np.where(l3 > 0.0, -1.0, 1.0)       # rho = -l3'/|n| >= 0
    gamma = np.arctan2(sign * ln[..., 1], sign * ln[..., 0])
    rho = -sign * l3 / norm
    return np.stack([rho, gamma], axis=-1).reshape(len(x), -1)


def h_gps(x, lever_arm_m):
    """Antenna position (eq 9 with the lever arm): (batch, 3)."""
    x = np.atleast_2d(x)
    R = rotation(x[:, YAW], x[:, ALPHA])
    return x[:, X:Z + 1] + R @ np.asarray(lever_arm_m, dtype=float)


def h_odometry(x, use_speed=True, use_yaw_rate=True, use_lateral_velocity=False):
    """(forward speed u, body yaw rate yaw_rate cos(alpha), lateral speed) subset (eq 11): (batch, k)."""
    x = np.atleast_2d(x)
    b = body_velocity(x)
    cols = []
    if use_speed:
        cols.append(b[:, 0])
    if use_yaw_rate:
        cols.append(x[:, YAW_RATE] * np.cos(x[:, ALPHA]))
    if use_lateral_velocity:
        cols.append(b[:, 1])
    return np.stack(cols, axis=-1)


def h_imu_rates(x, use_yaw_rate=True, use_pitch_rate=False):
    """Gyro z = yaw_rate cos(alpha), gyro y = -alpha_rate (body rates of Rz(yaw) Ry(-alpha)): (batch, k)."""
    x = np.atleast_2d(x)
    cols = []
    if use_yaw_rate:
        cols.append(x[:, YAW_RATE] * np.cos(x[:, ALPHA]))
    if use_pitch_rate:
        cols.append(-x[:, ALPHA_RATE])
    return np.stack(cols, axis=-1)


def h_steering(x):
    return np.atleast_2d(x)[:, PHI:PHI + 1]


def h_road_height(x, distance_m):
    """h = c0 d^2 / 2 + c1 d^3 / 6 (eq 10)."""
    x = np.atleast_2d(x)
    d = float(distance_m)
    return (x[:, C0] * d * d / 2.0 + x[:, C1] * d ** 3 / 6.0)[:, None]


def information(h, x_true, columns, R, angle_rows=()):
    """H^T R^-1 H on the states `columns` for a measurement function h at the true state. angle_rows: rows
    of h that are angles (their central differences are wrapped)."""
    H = numeric_jacobian(h, x_true, columns)
    if len(angle_rows):
        # Recompute angle rows with wrapped differences (gamma near +-pi).
        x = np.asarray(x_true, dtype=float)
        step = 1e-6 * np.maximum(1.0, np.abs(x[columns]))
        for k, c in enumerate(columns):
            xp, xm = x.copy(), x.copy()
            xp[c] += step[k]
            xm[c] -= step[k]
            d = np.asarray(h(np.stack([xp, xm])), dtype=float)
            rows = list(angle_rows)
            H[rows, k] = np.angle(np.exp(1j * (d[0, rows] - d[1, rows]))) / (2.0 * step[k])
    R = np.atleast_2d(np.asarray(R, dtype=float))
    return H.T @ np.linalg.solve(R, H)
