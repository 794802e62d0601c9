"""The table of the realistic evaluation: one row per replay and one per profile x sensor set (aggregate),
with a pass/fail column per target (real_roads_score.TARGETS); and the command line (scripts/evaluate_real_roads).
"""
import argparse
import json
import os
import sys

import numpy as np

from dkff_localization.evaluation import real_roads as rr
from dkff_localization.evaluation import real_roads_score as rs
from dkff_localization.evaluation.experiments import ExperimentError, read_yaml

COLUMNS = [("max_horizontal_m", "max", "%.2f"), ("horizontal_rmse_m", "rmse", "%.3f"),
           ("lateral_rmse_m", "lat", "%.3f"), ("longitudinal_rmse_m", "lon", "%.3f"),
           ("nees_mean", "NEES", "%.1f"), ("nees_in95", "in95", "%.2f"), ("gps_alone_rmse_m", "gps", "%.3f"),
           ("scale_error_after_60s", "scale_err", "%.4f"), ("gyro_bias_error_radps", "bias_err", "%.4f"),
           ("time_offset_final_s", "gps_dt", "%.3f")]
TARGET_KEYS = [t[0] for t in rs.TARGETS]


def verdicts(run):
    """{target: "pass" | "FAIL" | "n/a"} of one run."""
    out = {}
    for key, _, check in rs.TARGETS:
        v = check(run)
        out[key] = "n/a" if v is None else ("pass" if v else "FAIL")
    return out


def aggregate(results):
    """Per (profile, set): worst max error, mean RMSEs and NEES, min in95, worst calibration errors; the
    verdict of a target is FAIL if any drive fails it."""
    groups = {}
    for r in results:
        groups.setdefault((r["profile"], r["set"]), []).append(r)
    out = []
    for (profile, sensor_set), runs in sorted(groups.items()):
        def values(k):
            return [r[k] for r in runs if r.get(k) is not None]

        def reduce(k, f):
            v = values(k)
            return float(f(v)) if v else None
        row = {"drive": "ALL (%d)" % len(runs), "seed": "", "profile": profile, "set": sensor_set,
               "max_horizontal_m": reduce("max_horizontal_m", np.max),
               "horizontal_rmse_m": reduce("horizontal_rmse_m", lambda v: np.sqrt(np.mean(np.square(v)))),
               "lateral_rmse_m": reduce("lateral_rmse_m", lambda v: np.sqrt(np.mean(np.square(v)))),
               "longitudinal_rmse_m": reduce("longitudinal_rmse_m", lambda v: np.sqrt(np.mean(np.square(v)))),
               "nees_mean": reduce("nees_mean", np.mean), "nees_in95": reduce("nees_in95", np.min),
               "gps_alone_rmse_m": reduce("gps_alone_rmse_m", lambda v: np.sqrt(np.mean(np.square(v)))),
               "scale_error_after_60s": reduce("scale_error_after_60s", np.max),
               "gyro_bias_error_radps": reduce("gyro_bias_error_radps", np.max),
               "time_offset_final_s": reduce("time_offset_final_s", np.mean)}
        per_run = [verdicts(r) for r in runs]
        row["verdicts"] = {k: ("FAIL" if any(v[k] == "FAIL" for v in per_run) else
                               "pass" if any(v[k] == "pass" for v in per_run) else "n/a") for k in TARGET_KEYS}
        row["failed_drives"] = {k: sum(v[k] == "FAIL" for v in per_run) for k in TARGET_KEYS}
        out.append(row)
    return out


def table(rows):
    """Plain-text table (also valid Markdown)."""
    head = ["drive", "seed", "prof", "set"] + [c[1] for c in COLUMNS] + TARGET_KEYS
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        v = r.get("verdicts") or verdicts(r)
        cells = [str(r["drive"]), str(r["seed"]), r["profile"], r["set"]]
        cells += ["n/a" if r.get(k) is None else f % r[k] for k, _, f in COLUMNS]
        cells += [v[k] for k in TARGET_KEYS]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def legend():
    return "\n".join("- %s: %s" % (k, d) for k, d, _ in rs.TARGETS)


def main(argv=None):
    p = argparse.ArgumentParser(description="Realistic drives on real roads (docs/EVALUATION.md): simulate to "
                                "bags, replay with dkff_replay, score against the truth and the targets.")
    p.add_argument("--routes", type=int, default=10, help="routes of the real map (0: demo town only)")
    p.add_argument("--seeds", type=int, default=3, help="seeds per route: FIRST..FIRST+N-1")
    p.add_argument("--first-seed", type=int, default=1, help="first seed [1] (e.g. 4 for unseen drives)")
    p.add_argument("--profiles", default="car,skid", help="comma-separated: car, skid")
    p.add_argument("--sets", default="a,b",
                   help="comma-separated sensor sets: a (GPS+odometry+IMU), b (+lines, landmarks)")
    p.add_argument("--no-demo", action="store_true", help="leave out the demo town drive")
    p.add_argument("--duration", type=float, default=None, help="[s] cap every drive (default: the route, <= 90 s)")
    p.add_argument("--calibration", action="store_true",
                   help="merge config/real_roads_calibration.yaml (online scale and gyro bias states)")
    p.add_argument("--config", default=None, help="YAML merged over the localizer configuration (inputs by name)")
    p.add_argument("--quick", action="store_true", help="a subset: 2 routes, 1 seed, no demo town")
    p.add_argument("--keep-bags", action="store_true")
    p.add_argument("--out", default=".build/real_roads", help="output directory (results.json, table.md)")
    p.add_argument("--gps-error-figure", default=None, metavar="PNG",
                   help="instead: set (a) on one drive against the GPS's true Gauss-Markov error, as a figure")
    p.add_argument("--gps-error-drive", default="real01:3", metavar="DRIVE:SEED", help="its drive [real01:3]")
    a = p.parse_args(argv)
    if a.gps_error_figure:
        from dkff_localization.evaluation import real_roads_gps
        name, seed = a.gps_error_drive.split(":")
        numbers = real_roads_gps.figure(a.gps_error_figure, name, int(seed), os.path.join(a.out, "gps_error"),
                                        read_yaml(rr.CALIBRATION_CONFIG) if a.calibration else None)
        print(json.dumps(numbers, indent=1))
        return 0
    if a.quick:
        a.routes, a.seeds, a.no_demo = min(a.routes, 2), 1, True
    profiles = [x for x in a.profiles.split(",") if x]
    sets = [x for x in a.sets.split(",") if x]
    bad = [x for x in profiles if x not in rr.PROFILES] + [x for x in sets if x not in rr.SETS]
    if bad:
        p.error("unknown profile or set: %s" % ", ".join(bad))
    calibration = read_yaml(rr.CALIBRATION_CONFIG) if a.calibration else None
    override = read_yaml(a.config) if a.config else None
    drives = rr.drives(a.routes, not a.no_demo)
    if not drives:
        print("evaluate_real_roads: no drives (the real map is absent and --no-demo)", file=sys.stderr)
        return 1
    try:
        seeds = list(range(a.first_seed, a.first_seed + a.seeds))
        results = rr.run(drives, seeds, profiles, sets, a.out, calibration, override,
                         a.duration, a.keep_bags)
    except ExperimentError as e:
        print("evaluate_real_roads: %s" % e, file=sys.stderr)
        return 1
    unknown = sorted({k for r in results for k in r["unknown_parameters"]})
    rows = results + aggregate(results)
    text = table(rows) + "\n\nTargets:\n" + legend() + "\n"
    if unknown:
        text += ("\nThe localizer ignored unknown parameters (not available in this build): %s\n"
                 % ", ".join(unknown))
    print(text)
    with open(os.path.join(a.out, "results.json"), "w") as f:
        json.dump({"runs": results, "aggregate": aggregate(results), "unknown_parameters": unknown}, f, indent=1)
    with open(os.path.join(a.out, "table.md"), "w") as f:
        f.write(text)
    return 0
