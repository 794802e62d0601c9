"""A time series of planar-heading poses with optional covariance, and its time alignment to ground truth."""
from dataclasses import dataclass
from typing import Optional

import numpy as np

# ROS pose covariance order (nav_msgs/Odometry): x, y, z, rotation about x, y, z.
IX, IY, IZ, IROLL, IPITCH, IYAW = range(6)


class EvaluationError(Exception):
    """A user-facing failure of the evaluation (missing topic, unreadable file, no overlap in time)."""


def wrap_angle(angle_rad):
    """Wraps to (-pi, pi]."""
    a = np.mod(np.asarray(angle_rad, dtype=float) + np.pi, 2.0 * np.pi) - np.pi
    return np.where(a == -np.pi, np.pi, a)


def yaw_from_quaternion(qx, qy, qz, qw):
    """Yaw of R = Rz(yaw) Ry(pitch) Rx(roll) (REP-103), vectorized."""
    qx, qy, qz, qw = (np.asarray(q, dtype=float) for q in (qx, qy, qz, qw))
    return np.arctan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


@dataclass
class Trajectory:
    """Poses over time. covariance is the 6x6 ROS pose covariance in the map frame, NaN where unknown."""
    stamps_s: np.ndarray                  # (N,) [s]
    position_m: np.ndarray                # (N, 3) [m] map frame
    yaw_rad: np.ndarray                   # (N,) [rad]
    covariance: Optional[np.ndarray] = None   # (N, 6, 6) or None

    def __len__(self):
        return len(self.stamps_s)

    @staticmethod
    def from_arrays(stamps_s, position_m, yaw_rad, covariance=None):
        """Builds a clean trajectory: rows with non-finite stamp, position or yaw are dropped, rows are
        sorted by stamp and a repeated stamp keeps its first row. A covariance row that is non-finite or
        marked unknown (ROS convention: element 0 is -1) becomes NaN so that it never enters a statistic."""
        t = np.asarray(stamps_s, dtype=float).reshape(-1)
        p = np.asarray(position_m, dtype=float).reshape(-1, 3)
        yaw = np.asarray(yaw_rad, dtype=float).reshape(-1)
        if not len(t) == len(p) == len(yaw):
            raise EvaluationError("trajectory arrays differ in length: %d stamps, %d positions, %d yaws"
                                  % (len(t), len(p), len(yaw)))
        cov = None
        if covariance is not None:
            cov = np.array(covariance, dtype=float).reshape(-1, 6, 6)
            if len(cov) != len(t):
                raise EvaluationError("%d covariances for %d stamps" % (len(cov), len(t)))
            bad = ~np.all(np.isfinite(cov), axis=(1, 2)) | (cov[:, 0, 0] < 0.0)
            cov[bad] = np.nan
        keep = np.isfinite(t) & np.all(np.isfinite(p), axis=1) & np.isfinite(yaw)
        order = np.argsort(t[keep], kind="stable")
        t, p, yaw = t[keep][order], p[keep][order], yaw[keep][order]
        cov = cov[keep][order] if cov is not None else None
        first = np.concatenate(([True], np.diff(t) > 0.0)) if len(t) else np.zeros(0, dtype=bool)
        return Trajectory(t[first], p[first], wrap_angle(yaw[first]), cov[first] if cov is not None else None)


@dataclass
class AlignedPair:
    """Estimate and ground truth at the estimate's stamps."""
    stamps_s: np.ndarray
    estimate_position_m: np.ndarray
    truth_position_m: np.ndarray
    estimate_yaw_rad: np.ndarray
    truth_yaw_rad: np.ndarray
    covariance: np.ndarray                # (N, 6, 6), NaN where the estimate gave none


def align(estimate: Trajectory, truth: Trajectory, max_gap_s: float = 0.5) -> AlignedPair:
    """Interpolates the truth at every estimate stamp (linear in position, in unwrapped yaw). Estimates
    outside the truth's time span, or inside a truth gap longer than max_gap_s, are dropped rather than
    compared against an extrapolated truth."""
    if len(truth) < 2:
        raise EvaluationError("ground truth has %d valid samples; at least 2 are needed" % len(truth))
    if len(estimate) == 0:
        raise EvaluationError("the estimate has no valid samples")
    tt = truth.stamps_s
    te = estimate.stamps_s
    inside = (te >= tt[0]) & (te <= tt[-1])
    if not np.any(inside):
        raise EvaluationError("estimate (%.3f..%.3f s) and ground truth (%.3f..%.3f s) do not overlap in time"
                              % (te[0], te[-1], tt[0], tt[-1]))
    j = np.clip(np.searchsorted(tt, te, side="left"), 1, len(tt) - 1)
    gap = tt[j] - tt[j - 1]
    inside &= gap <= max_gap_s
    if not np.any(inside):
        raise EvaluationError("every estimate stamp falls into a ground-truth gap longer than %g s" % max_gap_s)
    te, j, gap = te[inside], j[inside], gap[inside]
    w = ((te - tt[j - 1]) / gap)[:, None]
    truth_p = (1.0 - w) * truth.position_m[j - 1] + w * truth.position_m[j]
    yaw_u = np.unwrap(truth.yaw_rad)
    truth_yaw = wrap_angle((1.0 - w[:, 0]) * yaw_u[j - 1] + w[:, 0] * yaw_u[j])
    n = len(te)
    cov = estimate.covariance[inside] if estimate.covariance is not None else np.full((n, 6, 6), np.nan)
    return AlignedPair(te, estimate.position_m[inside], truth_p, estimate.yaw_rad[inside], truth_yaw, cov)
