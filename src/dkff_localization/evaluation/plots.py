"""PNG plots in the style of the paper's Figs. 13-15: the trajectory on the map, and the lateral,
longitudinal, vertical and heading errors over time with their 3-sigma bounds from the estimate's covariance.
Uses matplotlib's Agg canvas directly, so no display and no global backend switch are needed."""
from typing import List, Optional

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from dkff_localization.evaluation.metrics import ErrorSeries
from dkff_localization.evaluation.trajectory import Trajectory

TRUTH_COLOUR = "black"
ESTIMATE_COLOUR = "tab:blue"
GPS_COLOUR = "tab:orange"
MAP_COLOUR = "0.7"
BOUND_COLOUR = "tab:red"


def _save(fig: Figure, path):
    FigureCanvasAgg(fig)
    fig.savefig(str(path), dpi=110)


def plot_trajectory(path, truth: Trajectory, estimate: Trajectory, map_polylines: Optional[List] = None,
                    gps_xy_m: Optional[np.ndarray] = None, margin_m: float = 30.0):
    """Top view; the map is cut to the driven area plus margin_m, as a large map would hide the drive."""
    fig = Figure(figsize=(8.0, 7.0))
    ax = fig.add_subplot(1, 1, 1)
    xy = np.vstack([truth.position_m[:, :2], estimate.position_m[:, :2]])
    lo, hi = xy.min(axis=0) - margin_m, xy.max(axis=0) + margin_m
    for k, line in enumerate(map_polylines or []):
        line = np.asarray(line, dtype=float).reshape(-1, 3)
        if len(line) and np.any(np.all((line[:, :2] >= lo) & (line[:, :2] <= hi), axis=1)):
            ax.plot(line[:, 0], line[:, 1], color=MAP_COLOUR, lw=0.8, label="map" if k == 0 else None)
    if gps_xy_m is not None and len(gps_xy_m):
        ax.plot(gps_xy_m[:, 0], gps_xy_m[:, 1], ".", color=GPS_COLOUR, ms=3, label="GPS fixes")
    ax.plot(truth.position_m[:, 0], truth.position_m[:, 1], color=TRUTH_COLOUR, lw=1.5, label="ground truth")
    ax.plot(estimate.position_m[:, 0], estimate.position_m[:, 1], "--", color=ESTIMATE_COLOUR, lw=1.2,
            label="estimate")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (east) [m]")
    ax.set_ylabel("y (north) [m]")
    ax.set_title("Trajectory in the map frame")
    ax.grid(True, lw=0.3)
    ax.legend(loc="best", fontsize=8)
    _save(fig, path)


def plot_errors(path, errors: ErrorSeries, title: str = "Estimation error", skip_s: float = 0.0):
    """One panel per error with the +-3 sigma band of the estimate's own covariance (absent when unknown).
    The first skip_s seconds (initial convergence, left out of the statistics) are shaded, and the y range
    is set by the rest, so that the steady state stays readable; the transient may run off the scale."""
    t = errors.stamps_s - errors.stamps_s[0]
    counted = t >= skip_s
    panels = [("lateral [m]", errors.lateral_m, errors.sigma_lateral_m, 1.0),
              ("longitudinal [m]", errors.longitudinal_m, errors.sigma_longitudinal_m, 1.0),
              ("vertical [m]", errors.vertical_m, errors.sigma_vertical_m, 1.0),
              ("heading [deg]", errors.heading_rad, errors.sigma_heading_rad, np.degrees(1.0))]
    fig = Figure(figsize=(9.0, 9.0))
    axes = fig.subplots(len(panels), 1, sharex=True)
    for ax, (label, e, sigma, scale) in zip(axes, panels):
        e, bound = e * scale, 3.0 * sigma * scale
        ax.plot(t, e, color=ESTIMATE_COLOUR, lw=1.0, label="error")
        extent = [np.nanmax(np.abs(e[counted]))] if np.any(counted) else []
        if np.any(np.isfinite(bound)):
            ax.plot(t, bound, color=BOUND_COLOUR, lw=0.8, ls="--", label="3 sigma")
            ax.plot(t, -bound, color=BOUND_COLOUR, lw=0.8, ls="--")
            finite = bound[counted & np.isfinite(bound)]
            if len(finite):
                extent.append(np.percentile(finite, 95))    # ignore a few huge, uninitialized sigmas
        if skip_s > 0.0:
            ax.axvspan(t[0], min(skip_s, t[-1]), color="0.85", label="left out of the statistics")
        limit = max(extent + [1e-3]) * 1.2
        ax.set_ylim(-limit, limit)
        ax.axhline(0.0, color="0.5", lw=0.5)
        ax.set_ylabel(label)
        ax.grid(True, lw=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[0].set_title(title)
    axes[-1].set_xlabel("time [s]")
    _save(fig, path)


def plot_nees(path, errors: ErrorSeries, sample_low: float, sample_high: float, band=None):
    """Position NEES over time against its per-sample chi-square interval (and the time-average band)."""
    t = errors.stamps_s - errors.stamps_s[0]
    fig = Figure(figsize=(9.0, 3.5))
    ax = fig.add_subplot(1, 1, 1)
    ax.semilogy(t, np.maximum(errors.position_nees, 1e-6), color=ESTIMATE_COLOUR, lw=0.8, label="position NEES")
    ax.axhline(sample_low, color=BOUND_COLOUR, ls="--", lw=0.8, label="per-sample 95% interval")
    ax.axhline(sample_high, color=BOUND_COLOUR, ls="--", lw=0.8)
    if band is not None:
        ax.axhspan(band[0], band[1], color="tab:green", alpha=0.25, label="band of the time average")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("NEES (dof %d)" % errors.position_nees_dof)
    ax.grid(True, lw=0.3, which="both")
    ax.legend(loc="upper right", fontsize=8)
    _save(fig, path)
