"""One evaluation run: metrics, the printed table, plots, summary.json and errors.csv in an output folder.
Shared by scripts/evaluate and scripts/run_demo."""
import json
import os
import sys
from dataclasses import dataclass
from typing import Optional

import numpy as np

from dkff_localization.evaluation import plots
from dkff_localization.evaluation.metrics import ErrorSeries, Summary, evaluate_trajectories, format_summary, \
    summarize
from dkff_localization.evaluation.recorder import BagData, project_to_map
from dkff_localization.evaluation.trajectory import EvaluationError


@dataclass
class Report:
    summary: Summary
    errors: ErrorSeries
    files: list


def load_map_polylines(map_file: str):
    """Polylines of a map file through the map server's loader (.osm or .yaml)."""
    try:
        from dkff_localization.hd_map.loader import load_map
    except ImportError as e:
        raise EvaluationError("cannot load %s: the map loader is unavailable (%s)" % (map_file, e))
    try:
        hd_map = load_map(map_file)
    except Exception as e:   # the loader raises MapError with a one-line message
        raise EvaluationError("cannot load map %s: %s" % (map_file, e))
    return [p.points for p in hd_map.polylines], hd_map.projection, (
        hd_map.origin_latitude, hd_map.origin_longitude, hd_map.origin_altitude)


def write_errors_csv(path, errors: ErrorSeries):
    columns = [("stamp_s", errors.stamps_s), ("lateral_m", errors.lateral_m),
               ("longitudinal_m", errors.longitudinal_m), ("vertical_m", errors.vertical_m),
               ("heading_rad", errors.heading_rad), ("sigma_lateral_m", errors.sigma_lateral_m),
               ("sigma_longitudinal_m", errors.sigma_longitudinal_m), ("sigma_vertical_m", errors.sigma_vertical_m),
               ("sigma_heading_rad", errors.sigma_heading_rad), ("position_nees", errors.position_nees),
               ("pose_nees", errors.pose_nees)]
    table = np.column_stack([c for _, c in columns])
    np.savetxt(str(path), table, delimiter=",", header=",".join(n for n, _ in columns), comments="", fmt="%.9g")


def _finite_json(value):
    """json.dump writes NaN, which is not JSON; null is."""
    if isinstance(value, dict):
        return {k: _finite_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite_json(v) for v in value]
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def run(data: BagData, out_dir: str, title: str = "Estimation error", map_file: Optional[str] = None,
        max_gap_s: float = 0.5, probability: float = 0.95, skip_s: float = 0.0, log=sys.stdout) -> Report:
    """skip_s: statistics leave out the first skip_s seconds of the estimate (the plots show everything)."""
    errors = evaluate_trajectories(data.estimate, data.truth, max_gap_s)
    counted = errors.since(skip_s)
    if len(counted.stamps_s) == 0:
        raise EvaluationError("no estimate is left after skipping the first %g s" % skip_s)
    summary = summarize(counted, probability)
    os.makedirs(out_dir, exist_ok=True)
    polylines, projection, origin = [], None, None
    if data.map_outline is not None:
        polylines, projection, origin = data.map_outline.polylines, data.map_outline.projection, \
            data.map_outline.origin
    if map_file:
        polylines, projection, origin = load_map_polylines(map_file)
    gps_xy = None
    if data.gps is not None and len(data.gps.stamps_s) and projection:
        try:
            gps_xy = project_to_map(data.gps, projection, origin)
        except (ImportError, EvaluationError) as e:
            print("GPS fixes not plotted: %s" % e, file=log)
    files = [os.path.join(out_dir, n) for n in ("trajectory.png", "errors.png", "nees.png", "summary.json",
                                                 "errors.csv")]
    plots.plot_trajectory(files[0], data.truth, data.estimate, polylines, gps_xy)
    plots.plot_errors(files[1], errors, title, skip_s)
    pn = summary.position_nees
    plots.plot_nees(files[2], errors, pn.sample_low, pn.sample_high,
                    (pn.band_low, pn.band_high) if pn.count else None)
    record = summary.as_dict()
    record["skipped_s"] = skip_s
    record["local_filters"] = data.local_filters
    with open(files[3], "w") as f:
        json.dump(_finite_json(record), f, indent=2)
    write_errors_csv(files[4], errors)
    if skip_s > 0.0:
        print("statistics from %g s after the first estimate on (initial convergence left out)" % skip_s, file=log)
    print(format_summary(summary), file=log)
    if data.local_filters:
        print("local filters (last status): " + "; ".join(
            "%s used %d, gated %d, invalid %d%s" % (f["name"], f["used"], f["rejected_gate"], f["rejected_invalid"],
                                                   ", EXCLUDED" if f["excluded"] else "")
            for f in data.local_filters), file=log)
    print("plots and summary in %s" % out_dir, file=log)
    return Report(summary, errors, files)
