"""Batch experiments (issue 6): simulate a drive straight into a bag (sim_bag.py), replay it with dkff_replay
under several localizer configurations, score the estimate against the simulator's truth and compare with
the PCRLB of the same measurements (pcrlb_sim.py). scripts/reproduce_paper runs the paper's tables and more
(paper_runs.py); the regression test runs a few short ones.

Everything a run needs is in RunSpec: the simulator overrides (over config/simulator.yaml), the feature
selection, and the localizer configurations to replay on the same bag (dicts merged over
config/default.yaml, like the node's rosparam files).
"""
import copy
import json
import os
import subprocess
import time
from dataclasses import dataclass, field
from typing import Dict, List, Optional

import numpy as np
import yaml

from dkff_localization import paths
from dkff_localization.evaluation import metrics, recorder
from dkff_localization.evaluation.pcrlb import rms_bound
from dkff_localization.evaluation.pcrlb_sim import SimPcrlb
from dkff_localization.evaluation.sim_bag import FeatureSelection, write_bag
from dkff_localization.evaluation.trajectory import Trajectory
from dkff_localization.sim.params import deep_merge

PACKAGE_DIR = paths.package_dir()
REAL_MAP = os.path.join(paths.shared_data_dir(), "lanelet2", "mapping_example.osm")


class ExperimentError(Exception):
    """A user-facing failure: no dkff_replay, a replay that failed, a broken configuration."""


def read_yaml(path):
    with open(path) as f:
        return yaml.safe_load(f) or {}


def find_replay():
    """The dkff_replay executable: $DKFF_REPLAY, else the sourced catkin devel space, else on PATH."""
    if os.environ.get("DKFF_REPLAY"):
        return os.environ["DKFF_REPLAY"]
    for prefix in os.environ.get("CMAKE_PREFIX_PATH", "").split(":"):
        candidate = os.path.join(prefix, "lib", "dkff_localization", "dkff_replay")
        if prefix and os.access(candidate, os.X_OK):
            return candidate
    raise ExperimentError("dkff_replay not found: build the workspace and source its devel/setup.bash, "
                          "or set DKFF_REPLAY")


# --- localizer inputs (the topics the bag has) -------------------------------------------------------------

def base_inputs(model):
    """Odometry speed and yaw rate, steering, the IMU gyro (and in 3d road height and IMU pitch rate): what
    every run has besides the map features under test. No GPS: the features alone must hold the position."""
    out = [{"name": "wheel_odometry", "type": "odometry", "topic": "wheel/odom"},
           {"name": "steering", "type": "steering", "topic": "vehicle/steering_angle"},
           {"name": "imu", "type": "imu", "topic": "imu/data", "use_pitch_rate": model == "3d"}]
    if model == "3d":
        out.append({"name": "road_height", "type": "road_height", "topic": "road_height"})
    return out


def feature_input(kind, topic=None):
    """One map-feature input: 'points3d', 'camera_points' or 'camera_lines'."""
    if kind == "points3d":
        return {"name": "lidar_landmarks", "type": "points3d", "topic": topic or "lidar/landmarks", "max_range": 60.0}
    if kind == "camera_points":
        return {"name": "camera_landmarks", "type": "camera_points", "topic": topic or "camera/landmarks",
                "camera_info_topic": "camera/camera_info", "max_range": 90.0}
    if kind == "camera_lines":
        return {"name": "camera_lane_lines", "type": "camera_lines", "topic": topic or "camera/lane_lines",
                "camera_info_topic": "camera/camera_info", "max_range": 50.0, "max_iterations": 2,
                "polyline_types": ["line_thin", "line_thick", "stop_line"]}
    raise ValueError(kind)


def localizer_config(model, features, initial_pose, extra=None):
    """config/default.yaml with the experiment's model, inputs and a pose start at the true initial pose."""
    cfg = deep_merge(read_yaml(os.path.join(PACKAGE_DIR, "config", "default.yaml")), {
        "model": model, "vehicle_profile": "car", "motion": {"wheelbase": 2.8},
        "initialization": {"mode": "pose", "pose": [float(v) for v in initial_pose]},
        "map": {"source": "topic"}})
    cfg["inputs"] = base_inputs(model) + [feature_input(*f) if isinstance(f, tuple) else feature_input(f)
                                          for f in features]
    return deep_merge(cfg, extra or {})


@dataclass
class LocalizerRun:
    name: str
    model: str
    features: list                       # feature kinds, or (kind, topic) tuples
    selection: Optional[FeatureSelection] = None   # what the PCRLB sees of that topic (a bag variant)
    extra: dict = field(default_factory=dict)      # more localizer parameters
    bound: bool = True                   # compute the PCRLB (not for a model that cannot describe the drive)


@dataclass
class RunSpec:
    name: str
    sim: dict                            # overrides over config/simulator.yaml
    selection: Optional[FeatureSelection]
    runs: List[LocalizerRun]
    variants: Dict[str, FeatureSelection] = field(default_factory=dict)
    skip_s: float = 15.0                 # [s] convergence left out of the statistics


def make_scenario(sim_overrides, seed):
    from dkff_localization.sim.scenario import Scenario
    cfg = deep_merge(read_yaml(os.path.join(PACKAGE_DIR, "config", "simulator.yaml")), sim_overrides)
    cfg["seed"] = int(seed)
    return Scenario(cfg, package_dir=PACKAGE_DIR)


def truth_trajectory(scenario, rate_hz=50.0):
    t = np.arange(0.0, scenario.duration_s + 1e-9, 1.0 / rate_hz)
    states = [scenario.trajectory.state(x) for x in t]
    return Trajectory.from_arrays(t + scenario.start_time_s, np.array([s.position for s in states]),
                                  np.array([s.yaw for s in states]))


def initial_pose(scenario):
    s = scenario.trajectory.state(0.0)
    return [s.position[0], s.position[1], s.position[2], s.yaw]


def replay(bag, config, work_dir, name):
    """Runs dkff_replay on `bag` with `config`; returns (estimate Trajectory, summary dict)."""
    cfg_path = os.path.join(work_dir, name + ".yaml")
    csv_path, summary_path = os.path.join(work_dir, name + ".csv"), os.path.join(work_dir, name + ".json")
    with open(cfg_path, "w") as f:
        yaml.safe_dump(config, f)
    cmd = [find_replay(), "--config", cfg_path, "--csv", csv_path, "--summary", summary_path, bag]
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if proc.returncode != 0:
        raise ExperimentError("%s failed (%d): %s" % (" ".join(cmd), proc.returncode, proc.stderr[-2000:]))
    unknown = [line for line in proc.stderr.splitlines() if "unknown parameter" in line]
    if unknown:   # an experiment must not silently run with a parameter the localizer does not have
        raise ExperimentError("%s: %s" % (name, "; ".join(unknown)))
    with open(summary_path) as f:
        summary = json.load(f)
    return recorder.read_csv(csv_path), summary


def score(estimate, truth, skip_s):
    """Lateral/longitudinal RMSE and mean |e| [m], heading RMSE [rad], position NEES statistics, after skip_s."""
    errors = metrics.evaluate_trajectories(estimate, truth).since(skip_s)
    s = metrics.summarize(errors)
    return {"lateral_rmse_m": s.errors["lateral"].rmse, "longitudinal_rmse_m": s.errors["longitudinal"].rmse,
            "lateral_mean_abs_m": float(np.nanmean(np.abs(errors.lateral_m))),
            "longitudinal_mean_abs_m": float(np.nanmean(np.abs(errors.longitudinal_m))),
            "vertical_rmse_m": s.errors["vertical"].rmse, "heading_rmse_rad": s.errors["heading"].rmse,
            "nees_mean": s.position_nees.mean, "nees_dof": s.position_nees.dof,
            "nees_band": [s.position_nees.band_low, s.position_nees.band_high],
            "nees_fraction_in_interval": s.position_nees.fraction_in_sample_interval,
            "samples": s.samples}


def run_spec(spec: RunSpec, seeds, work_dir, with_bound=True, log=print):
    """Every seed: one bag, every LocalizerRun replayed on it. The PCRLB (seed-independent up to the miss
    draws) is computed on the first seed. Returns {run name: {"seeds": [score...], "bound": {...}}}."""
    os.makedirs(work_dir, exist_ok=True)
    results = {r.name: {"seeds": [], "cpu_s": [], "real_time_factor": []} for r in spec.runs}
    for k, seed in enumerate(seeds):
        t0 = time.monotonic()
        scenario = make_scenario(spec.sim, seed)
        bag = os.path.join(work_dir, "%s_seed%d.bag" % (spec.name, seed))
        records = []
        write_bag(scenario, bag, spec.selection, records.append, spec.variants)
        log("%s seed %d: simulated %.0f s in %.1f s" % (spec.name, seed, scenario.duration_s, time.monotonic() - t0))
        truth = truth_trajectory(scenario)
        for run in spec.runs:
            cfg = localizer_config(run.model, run.features, initial_pose(scenario), run.extra)
            estimate, summary = replay(bag, cfg, work_dir, "%s_%s_seed%d" % (spec.name, run.name, seed))
            results[run.name]["seeds"].append(score(estimate, truth, spec.skip_s))
            results[run.name]["cpu_s"].append(summary["core_cpu_s"])
            results[run.name]["real_time_factor"].append(summary["real_time_factor"])
            if with_bound and run.bound and k == 0:
                t1 = time.monotonic()
                results[run.name]["bound"] = bound(scenario, records, cfg, run.selection, spec.skip_s)
                log("  %s: PCRLB in %.1f s" % (run.name, time.monotonic() - t1))
        os.remove(bag)
    return results


def bound(scenario, records, config, selection, skip_s):
    """RMS of the PCRLB's lateral and longitudinal standard deviation over the scored interval [m]."""
    pc = SimPcrlb(scenario, config)
    for m in records:
        pc.add(selection.apply(scenario, m) if selection is not None else m)
    rec = pc.compute(0.0)
    t, lat, lon = rec.position_bounds()
    return {"lateral_m": rms_bound(t, lat, skip_s), "longitudinal_m": rms_bound(t, lon, skip_s)}


def aggregate(result):
    """Mean over seeds of every score, plus the bound and RMSE / sqrt(PCRLB)."""
    seeds = result["seeds"]
    out = {k: float(np.mean([s[k] for s in seeds])) for k in seeds[0] if not isinstance(seeds[0][k], list)}
    out["nees_band"] = seeds[0]["nees_band"]
    out["seeds"] = len(seeds)
    out["cpu_s"] = float(np.mean(result["cpu_s"]))
    out["real_time_factor"] = float(np.mean(result["real_time_factor"]))
    if "bound" in result:
        out["bound_lateral_m"] = result["bound"]["lateral_m"]
        out["bound_longitudinal_m"] = result["bound"]["longitudinal_m"]
        out["ratio_lateral"] = out["lateral_rmse_m"] / out["bound_lateral_m"]
        out["ratio_longitudinal"] = out["longitudinal_rmse_m"] / out["bound_longitudinal_m"]
    return out


def copy_spec(spec, **changes):
    s = copy.deepcopy(spec)
    for k, v in changes.items():
        setattr(s, k, v)
    return s
