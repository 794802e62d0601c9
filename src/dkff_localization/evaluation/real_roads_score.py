"""Scores of the realistic evaluation (real_roads.py): errors, 2D NEES, calibration estimates read from the
localizer's ~local_filters, the GPS-alone baseline, and the targets with their pass/fail.

Errors are estimate minus truth at the estimate's stamps after SKIP_S (horizontal, lateral and longitudinal
in the true heading frame). The 2D position NEES uses the estimate's x/y covariance; "in95" is the fraction
of samples whose error lies inside the 95 % ellipse (NEES <= chi2_2(0.95) = 5.99; 95 % for a consistent filter).
"""
import json
import os
import subprocess

import numpy as np
import yaml
from scipy.stats import chi2

from dkff_localization.evaluation import recorder
from dkff_localization.evaluation.experiments import ExperimentError, find_replay
from dkff_localization.evaluation.trajectory import align

SKIP_S = 5.0              # [s] left out of the statistics: the start from standstill
CALIBRATION_AFTER_S = 60.0   # [s] the scale factor must be converged from here on
NEES_95_2D = float(chi2.ppf(0.95, 2))
STATUS_TOPIC = "/dkff_localization/local_filters"

# Targets the filter must meet (docs/EVALUATION.md): name -> (description, function of a run -> bool/None).
TARGETS = [
    ("no_divergence", "max horizontal error < 2 m", lambda r: r["max_horizontal_m"] < 2.0),
    ("rmse_a", "set a: horizontal RMSE <= 0.35 m",
     lambda r: r["horizontal_rmse_m"] <= 0.35 if r["set"] == "a" else None),
    ("lateral_b", "set b: lateral RMSE <= 0.10 m", lambda r: r["lateral_rmse_m"] <= 0.10 if r["set"] == "b" else None),
    ("longitudinal_b", "set b: longitudinal RMSE <= 0.30 m",
     lambda r: r["longitudinal_rmse_m"] <= 0.30 if r["set"] == "b" else None),
    ("nees_mean", "2D NEES mean <= 3", lambda r: r["nees_mean"] <= 3.0),
    ("nees_in95", ">= 90 % inside the 95 % ellipse", lambda r: r["nees_in95"] >= 0.90),
    ("scale", "scale within 0.2 % after 60 s",
     lambda r: None if r["scale_error_after_60s"] is None else r["scale_error_after_60s"] <= 0.002),
    ("gyro_bias", "gyro bias within 0.001 rad/s",
     lambda r: None if r["gyro_bias_error_radps"] is None else r["gyro_bias_error_radps"] <= 0.001),
    ("beats_gps", "fused RMSE < GPS alone (at its true latency)",
     lambda r: r["horizontal_rmse_m"] < r["gps_alone_rmse_m"]),
]


def replay(bag, config, work_dir, name, out_bag):
    """dkff_replay on `bag` with `config`: (estimate Trajectory, summary dict, stderr). Unknown parameters are
    not an error here (the stderr tells which; see unknown_parameters)."""
    cfg_path = os.path.join(work_dir, name + ".yaml")
    csv_path, summary_path = os.path.join(work_dir, name + ".csv"), os.path.join(work_dir, name + ".json")
    with open(cfg_path, "w") as f:
        yaml.safe_dump(config, f)
    cmd = [find_replay(), "--config", cfg_path, "--csv", csv_path, "--summary", summary_path,
           "--output", out_bag, "--copy", "", bag]
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if proc.returncode != 0:
        raise ExperimentError("%s failed (%d): %s" % (" ".join(cmd), proc.returncode, proc.stderr[-2000:]))
    with open(summary_path) as f:
        summary = json.load(f)
    return recorder.read_csv(csv_path), summary, proc.stderr


def unknown_parameters(stderr):
    """The parameter names dkff_replay reported as unknown (ignored)."""
    out = []
    for line in stderr.splitlines():
        if "unknown parameter" in line:
            out.append(line.split("unknown parameter", 1)[1].split()[0])
    return out


def gps_alone_rmse(gps_records, skip_s):
    """Horizontal RMSE [m] of the fixes against the true antenna position at the instant each describes."""
    e = [np.hypot(*(p[:2] - q[:2])) for t, p, q in gps_records if t >= skip_s]
    return float(np.sqrt(np.mean(np.square(e)))) if e else float("nan")


def read_statuses(out_bag, start_time_s):
    """Per input: {"type", "series": [(t [s since start], status msg)]} from the replay's ~local_filters."""
    import rosbag
    out = {}
    with rosbag.Bag(out_bag) as bag:
        for _, msg, stamp in bag.read_messages(topics=[STATUS_TOPIC]):
            t = stamp.to_sec() - start_time_s
            for f in msg.filters:
                out.setdefault(f.name, {"type": f.type, "series": []})["series"].append((t, f))
    return out


def calibration(statuses, true_scale_error, true_gyro_bias_radps):
    """Scale-factor and gyro-bias estimates against the truth, from the LocalFilterStatus fields speed_scale
    (the factor v_measured / v_true = 1 + scale error) and gyro_bias [rad/s]; None where the input does not
    estimate them (stddev 0)."""
    out = {"scale_field": None, "scale_final": None, "scale_error_at_end": None, "scale_error_after_60s": None,
           "gyro_bias_field": None,
           "gyro_bias_final_radps": None, "gyro_bias_error_radps": None, "time_offset_final_s": None}
    for name, s in statuses.items():
        series = s["series"]
        if not series:
            continue
        last = series[-1][1]
        if s["type"] == "odometry" and getattr(last, "speed_scale_stddev", 0.0) > 0.0:
            late = [abs(m.speed_scale - 1.0 - true_scale_error) for t, m in series if t >= CALIBRATION_AFTER_S]
            out.update(scale_field="speed_scale", scale_final=float(last.speed_scale),
                       scale_error_at_end=float(abs(last.speed_scale - 1.0 - true_scale_error)),
                       scale_error_after_60s=float(max(late)) if late else None)
        elif s["type"] == "imu" and getattr(last, "gyro_bias_stddev", 0.0) > 0.0:
            out.update(gyro_bias_field="gyro_bias", gyro_bias_final_radps=float(last.gyro_bias),
                       gyro_bias_error_radps=float(abs(last.gyro_bias - true_gyro_bias_radps)))
        elif s["type"] == "gps":
            out["time_offset_final_s"] = float(last.time_offset)
    return out


def gating(statuses):
    """Per input: fraction of its measurements rejected by the gate, fraction of the time it was excluded,
    and when it was first excluded [s since start] (None if never)."""
    out = {}
    for name, s in statuses.items():
        series = s["series"]
        if not series:
            continue
        last = series[-1][1]
        seen = last.used + last.rejected_gate
        excluded = [t for t, m in series if m.excluded]
        out[name] = {"used": int(last.used), "rejected_gate": int(last.rejected_gate),
                     "rejected_fraction": float(last.rejected_gate) / seen if seen else 0.0,
                     "rejected_invalid": int(last.rejected_invalid), "dropped_late": int(last.dropped_late),
                     "no_map_candidate": int(getattr(last, "no_map_candidate", 0)),
                     "excluded_fraction": len(excluded) / len(series),
                     "first_excluded_s": float(excluded[0]) if excluded else None}
    return out


def errors(estimate, truth, start_time_s, skip_s=SKIP_S):
    """(t [s since start], horizontal, lateral, longitudinal [m], 2D NEES) after skip_s."""
    pair = align(estimate, truth)
    keep = pair.stamps_s >= start_time_s + skip_s
    d = (pair.estimate_position_m - pair.truth_position_m)[keep]
    yaw = pair.truth_yaw_rad[keep]
    c, s = np.cos(yaw), np.sin(yaw)
    lon, lat = c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]
    p = pair.covariance[keep][:, :2, :2]
    det = p[:, 0, 0] * p[:, 1, 1] - p[:, 0, 1] * p[:, 1, 0]
    with np.errstate(invalid="ignore", divide="ignore"):
        nees = (p[:, 1, 1] * d[:, 0] ** 2 - (p[:, 0, 1] + p[:, 1, 0]) * d[:, 0] * d[:, 1]
                + p[:, 0, 0] * d[:, 1] ** 2) / det
    nees[~(det > 0.0)] = np.nan
    return pair.stamps_s[keep] - start_time_s, np.hypot(d[:, 0], d[:, 1]), lat, lon, nees


def score_run(estimate, truth, records, out_bag, start_time_s, true_scale_error):
    """Every score of one replay (calibration fields None where the localizer does not publish them)."""
    t, h, lat, lon, nees = errors(estimate, truth, start_time_s)
    statuses = read_statuses(out_bag, start_time_s)
    bias = records.gyro_bias[-1][1] if records.gyro_bias else 0.0

    def rms(v):
        return float(np.sqrt(np.nanmean(np.square(v))))
    valid = nees[np.isfinite(nees)]
    out = {"samples": int(len(t)), "max_horizontal_m": float(np.max(h)), "horizontal_rmse_m": rms(h),
           "lateral_rmse_m": rms(lat), "longitudinal_rmse_m": rms(lon),
           "nees_mean": float(np.mean(valid)) if len(valid) else float("nan"),
           "nees_in95": float(np.mean(valid <= NEES_95_2D)) if len(valid) else 0.0,
           "time_of_max_s": float(t[int(np.argmax(h))]), "true_gyro_bias_radps": float(bias),
           "gating": gating(statuses)}
    out.update(calibration(statuses, true_scale_error, bias))
    return out
