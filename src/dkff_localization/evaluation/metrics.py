"""Accuracy and consistency of an estimate against ground truth (issue 6).

Errors are estimate minus truth, rotated into the ground-truth heading frame: longitudinal along the true
heading, lateral to its left (REP-103 y), vertical up; heading error is wrapped to (-pi, pi].
"""
from dataclasses import dataclass, field
from typing import Dict, List, Optional

import numpy as np
from scipy.stats import chi2

from dkff_localization.evaluation.trajectory import (IX, IY, IYAW, IZ, AlignedPair, Trajectory, align,
                                                     wrap_angle)

WITHIN_THRESHOLDS_M = (0.1, 0.2, 0.5)
# A variance this large [m^2] (100 m standard deviation) means "not estimated", e.g. z of a 2D filter.
UNESTIMATED_VARIANCE = 1e4


@dataclass
class ErrorSeries:
    """Per-sample errors and their one-sigma bounds from the estimate's covariance (NaN where unknown)."""
    stamps_s: np.ndarray
    lateral_m: np.ndarray
    longitudinal_m: np.ndarray
    vertical_m: np.ndarray
    heading_rad: np.ndarray
    sigma_lateral_m: np.ndarray
    sigma_longitudinal_m: np.ndarray
    sigma_vertical_m: np.ndarray
    sigma_heading_rad: np.ndarray
    position_nees: np.ndarray
    position_nees_dof: int
    pose_nees: np.ndarray
    pose_nees_dof: int

    @property
    def horizontal_m(self):
        return np.hypot(self.lateral_m, self.longitudinal_m)

    def since(self, skip_s: float) -> "ErrorSeries":
        """The samples from skip_s after the first one on, e.g. to leave the initial convergence out."""
        if len(self.stamps_s) == 0 or skip_s <= 0.0:
            return self
        keep = self.stamps_s >= self.stamps_s[0] + skip_s
        fields = {k: (v[keep] if isinstance(v, np.ndarray) else v) for k, v in vars(self).items()}
        return ErrorSeries(**fields)


def _sigma(variance):
    v = np.asarray(variance, dtype=float)
    return np.where(np.isfinite(v) & (v >= 0.0), np.sqrt(np.abs(v)), np.nan)


def nees(errors, covariances):
    """Normalized estimation error squared e^T P^-1 e per sample; NaN where P is not positive definite."""
    e = np.asarray(errors, dtype=float)
    p = np.asarray(covariances, dtype=float)
    out = np.full(len(e), np.nan)
    for k in range(len(e)):
        if not (np.all(np.isfinite(p[k])) and np.all(np.isfinite(e[k]))):
            continue
        try:
            lower = np.linalg.cholesky(0.5 * (p[k] + p[k].T))
        except np.linalg.LinAlgError:
            continue
        y = np.linalg.solve(lower, e[k])     # ||L^-1 e||^2 = e^T P^-1 e without forming P^-1
        out[k] = float(y @ y)
    return out


def _estimated_position_dims(cov):
    """x, y, and z when every known covariance gives z a usable variance (a 2D filter does not)."""
    pzz = cov[:, IZ, IZ]
    known = np.isfinite(pzz)
    if np.any(known) and np.all((pzz[known] > 0.0) & (pzz[known] < UNESTIMATED_VARIANCE)):
        return [IX, IY, IZ]
    return [IX, IY]


def compute_errors(pair: AlignedPair) -> ErrorSeries:
    d = pair.estimate_position_m - pair.truth_position_m
    c, s = np.cos(pair.truth_yaw_rad), np.sin(pair.truth_yaw_rad)
    longitudinal = c * d[:, 0] + s * d[:, 1]
    lateral = -s * d[:, 0] + c * d[:, 1]
    heading = wrap_angle(pair.estimate_yaw_rad - pair.truth_yaw_rad)
    cov = pair.covariance
    pxx, pyy, pxy = cov[:, IX, IX], cov[:, IY, IY], 0.5 * (cov[:, IX, IY] + cov[:, IY, IX])
    var_lon = c * c * pxx + 2.0 * c * s * pxy + s * s * pyy
    var_lat = s * s * pxx - 2.0 * c * s * pxy + c * c * pyy
    pos_dims = _estimated_position_dims(cov)
    pose_dims = pos_dims + [IYAW]
    pose_err = np.column_stack([d[:, i] for i in pos_dims] + [heading])
    pos_nees = nees(d[:, pos_dims], cov[:, pos_dims][:, :, pos_dims])
    pose_nees = nees(pose_err, cov[:, pose_dims][:, :, pose_dims])
    return ErrorSeries(pair.stamps_s, lateral, longitudinal, d[:, 2], heading, _sigma(var_lat),
                       _sigma(var_lon), _sigma(cov[:, IZ, IZ]), _sigma(cov[:, IYAW, IYAW]),
                       pos_nees, len(pos_dims), pose_nees, len(pose_dims))


def evaluate_trajectories(estimate: Trajectory, truth: Trajectory, max_gap_s: float = 0.5) -> ErrorSeries:
    return compute_errors(align(estimate, truth, max_gap_s))


@dataclass
class ErrorStats:
    count: int
    rmse: float
    mean: float
    max_abs: float
    p95_abs: float
    fraction_within: Dict[float, float] = field(default_factory=dict)   # threshold [m] -> fraction


def error_stats(values, thresholds=WITHIN_THRESHOLDS_M) -> ErrorStats:
    """RMSE, mean (signed: a bias shows), max and 95th percentile of |e|, fraction of |e| <= threshold."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if len(v) == 0:
        return ErrorStats(0, np.nan, np.nan, np.nan, np.nan, {t: np.nan for t in thresholds})
    a = np.abs(v)
    return ErrorStats(len(v), float(np.sqrt(np.mean(v * v))), float(np.mean(v)), float(np.max(a)),
                      float(np.percentile(a, 95.0)), {t: float(np.mean(a <= t)) for t in thresholds})


@dataclass
class NeesStats:
    """Time-average NEES test (Bar-Shalom): with n independent samples of a consistent estimator,
    n * mean is chi-square with n * dof degrees of freedom, so mean lies in [low, high] with the given
    probability. Errors of one run are correlated in time, which makes that band optimistic (too narrow);
    the per-sample interval and the fraction inside it (expected: probability) do not rely on independence."""
    dof: int
    count: int
    mean: float
    band_low: float
    band_high: float
    sample_low: float
    sample_high: float
    fraction_in_sample_interval: float
    probability: float

    @property
    def consistent(self):
        return self.count > 0 and self.band_low <= self.mean <= self.band_high


def nees_stats(nees_values, dof: int, probability: float = 0.95) -> NeesStats:
    v = np.asarray(nees_values, dtype=float)
    v = v[np.isfinite(v)]
    lo_q, hi_q = 0.5 * (1.0 - probability), 0.5 * (1.0 + probability)
    sample_low, sample_high = float(chi2.ppf(lo_q, dof)), float(chi2.ppf(hi_q, dof))
    n = len(v)
    if n == 0:
        return NeesStats(dof, 0, np.nan, np.nan, np.nan, sample_low, sample_high, np.nan, probability)
    band_low, band_high = float(chi2.ppf(lo_q, n * dof) / n), float(chi2.ppf(hi_q, n * dof) / n)
    inside = float(np.mean((v >= sample_low) & (v <= sample_high)))
    return NeesStats(dof, n, float(np.mean(v)), band_low, band_high, sample_low, sample_high, inside,
                     probability)


@dataclass
class Summary:
    duration_s: float
    samples: int
    errors: Dict[str, ErrorStats]         # lateral, longitudinal, vertical, horizontal [m]; heading [rad]
    position_nees: NeesStats
    pose_nees: NeesStats

    def as_dict(self):
        def stats(s: ErrorStats):
            return {"count": s.count, "rmse": s.rmse, "mean": s.mean, "max_abs": s.max_abs, "p95_abs": s.p95_abs,
                    "fraction_within": {"%g" % t: f for t, f in s.fraction_within.items()}}

        def nees_dict(n: NeesStats):
            return {"dof": n.dof, "count": n.count, "mean": n.mean, "band": [n.band_low, n.band_high],
                    "sample_interval": [n.sample_low, n.sample_high],
                    "fraction_in_sample_interval": n.fraction_in_sample_interval,
                    "probability": n.probability, "consistent": n.consistent}
        return {"duration_s": self.duration_s, "samples": self.samples,
                "errors": {k: stats(v) for k, v in self.errors.items()},
                "position_nees": nees_dict(self.position_nees), "pose_nees": nees_dict(self.pose_nees)}


ERROR_ROWS: List[str] = ["lateral", "longitudinal", "vertical", "horizontal", "heading"]


def summarize(errors: ErrorSeries, probability: float = 0.95) -> Summary:
    t = errors.stamps_s
    rows = {"lateral": errors.lateral_m, "longitudinal": errors.longitudinal_m, "vertical": errors.vertical_m,
            "horizontal": errors.horizontal_m}
    stats = {k: error_stats(v) for k, v in rows.items()}
    stats["heading"] = error_stats(errors.heading_rad, thresholds=())
    return Summary(float(t[-1] - t[0]) if len(t) else 0.0, len(t), stats,
                   nees_stats(errors.position_nees, errors.position_nees_dof, probability),
                   nees_stats(errors.pose_nees, errors.pose_nees_dof, probability))


def format_summary(summary: Summary, rows: Optional[List[str]] = None) -> str:
    """A fixed-width table: metres for positions, degrees for heading."""
    rows = rows or ERROR_ROWS
    head = "%-17s %8s %8s %8s %8s" % ("error", "RMSE", "mean", "max", "p95")
    head += "".join(" %7s" % ("<=%gm" % t) for t in WITHIN_THRESHOLDS_M)
    lines = ["%d samples over %.1f s" % (summary.samples, summary.duration_s), head]
    for name in rows:
        s = summary.errors[name]
        scale, unit = (np.degrees(1.0), "deg") if name == "heading" else (1.0, "m")
        line = "%-17s" % ("%s [%s]" % (name, unit))
        line += "".join(" %8.3f" % (x * scale) for x in (s.rmse, s.mean, s.max_abs, s.p95_abs))
        line += "".join(" %6.1f%%" % (100.0 * s.fraction_within[t]) if t in s.fraction_within else " %7s" % "-"
                        for t in WITHIN_THRESHOLDS_M)
        lines.append(line)
    for label, n in (("position NEES", summary.position_nees), ("pose NEES", summary.pose_nees)):
        if n.count == 0:
            lines.append("%s: no covariance in the estimate" % label)
            continue
        lines.append("%s (dof %d): mean %.2f, %g%% band for the mean [%.2f, %.2f] -> %s; %.1f%% of samples in "
                     "[%.2f, %.2f]" % (label, n.dof, n.mean, 100 * n.probability, n.band_low, n.band_high,
                                      "consistent" if n.consistent else "INCONSISTENT",
                                      100.0 * n.fraction_in_sample_interval, n.sample_low, n.sample_high))
    return "\n".join(lines)
