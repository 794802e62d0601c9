"""Sensor latency evaluation (docs/EVALUATION.md "Sensor latency"): simulated drives whose GPS and camera measurements
are stale (stamped stamp_latency_s after the instant they describe), written to bags, replayed with
dkff_replay in four configurations, scored against the truth; the online offset estimates come from the
replay's status CSV (~local_filters once per second of bag time).

Turning drive: the demo town loop with its corners and cruise speed changes; odometry, steering, IMU, road
height, GPS and camera points (the poles). Runs: no latency; latency, not estimated; latency, both offsets
estimated online (prior 0 +- PRIOR_STDDEV_S); latency with the true offsets as fixed time_offset.
Unobservable drive: a straight, flat, constant-speed road (a map written for it) with stale GPS as the only
position reference, its offset estimated: nothing tells a GPS latency from an along-track position error,
so the estimate must keep its prior. The same road with lane lines (run_straight_lines) reproduces the known
limitation of docs/EVALUATION.md: the lines' offset is estimated where nothing makes it observable.
"""
import csv
import os
import subprocess
from dataclasses import dataclass, field
from typing import Dict

import numpy as np
import yaml

from dkff_localization.evaluation import experiments as ex
from dkff_localization.evaluation import recorder
from dkff_localization.evaluation.sim_bag import write_bag
from dkff_localization.sim.params import deep_merge

GPS_LATENCY_S = 0.15
CAMERA_LATENCY_S = 0.05
PRIOR_STDDEV_S = 0.2      # prior of the online offsets (mean 0): the truth is 0.75 and 0.25 sigma away
BOUND_S = 0.5
# [s^2/s] random walk of the offsets: 10x the default 1e-6 (docs/EVALUATION.md has the sweep: smaller values
# keep the early, poorly linearized estimate longer and end with a slightly larger position error).
PROCESS_NOISE_S2_PER_S = 1e-5

# Cruise speed changes along the loop [m]; the corners slow the car further (max lateral acceleration).
SPEED_CHANGES = [{"at_m": 120.0, "speed_mps": 14.0}, {"at_m": 380.0, "speed_mps": 7.0},
                 {"at_m": 620.0, "speed_mps": 12.0}, {"at_m": 900.0, "speed_mps": 9.0},
                 {"at_m": 1200.0, "speed_mps": 13.0}, {"at_m": 1500.0, "speed_mps": 8.0}]

TURNING_SIM = {
    "vehicle": {"speed_mps": 10.0, "speed_changes": SPEED_CHANGES},
    "sensors": {"lidar": {"enabled": False}, "camera": {"lines": {"enabled": False}}},
}

STRAIGHT_LENGTH_M = 1200.0
STRAIGHT_SIM = {
    "map": {"base_elevation_file": "", "projection": "utm",
            "origin": {"latitude": 49.02, "longitude": 8.43, "altitude": 0.0}},
    "route": {"start": "auto", "goal": "auto", "loop": False},
    "vehicle": {"speed_mps": 12.0},
    "sensors": {"lidar": {"enabled": False}, "road_height": {"enabled": False}, "camera": {"enabled": False}},
}
STRAIGHT_POSITION_STDDEV_M = 10.0


def with_latency(sim, gps_s=GPS_LATENCY_S, camera_s=CAMERA_LATENCY_S):
    return deep_merge(sim, {"sensors": {"gps": {"stamp_latency_s": float(gps_s)},
                                        "camera": {"stamp_latency_s": float(camera_s)}}})


def write_straight_map(path, length_m=STRAIGHT_LENGTH_M, lane_width_m=3.5):
    """A flat two-lane road along x with dashed centre and solid edge markings (Lanelet2 OSM, utm at the
    STRAIGHT_SIM origin): the unobservable case needs a road without a single curve."""
    import lanelet2.core as ll
    import lanelet2.io
    import lanelet2.projection
    ids = iter(range(1000, 100000))
    xs = np.arange(0.0, length_m + 1e-9, 10.0)

    def line(y, kind, subtype):
        pts = [ll.Point3d(next(ids), float(x), float(y), 0.0) for x in xs]
        return ll.LineString3d(next(ids), pts, ll.AttributeMap({"type": kind, "subtype": subtype}))

    right, centre, left = line(-lane_width_m, "line_thin", "solid"), line(0.0, "line_thin", "dashed"), \
        line(lane_width_m, "line_thin", "solid")
    lanelet_map = ll.LaneletMap()
    attrs = {"type": "lanelet", "subtype": "road", "location": "urban", "one_way": "yes", "speed_limit": "50"}
    lanelet_map.add(ll.Lanelet(next(ids), centre, right, ll.AttributeMap(attrs)))          # eastbound
    lanelet_map.add(ll.Lanelet(next(ids), centre.invert(), left, ll.AttributeMap(attrs)))  # westbound
    origin = STRAIGHT_SIM["map"]["origin"]
    lanelet2.io.write(str(path), lanelet_map,
                      lanelet2.projection.UtmProjector(lanelet2.io.Origin(origin["latitude"], origin["longitude"])))


def localizer_inputs(model, camera_kind, estimate=False, fixed=False, process_noise=PROCESS_NOISE_S2_PER_S):
    """The runs' inputs: odometry, steering, IMU (road height in 3d), GPS and one camera input (none when
    camera_kind is None), with the offsets of the run."""
    gps = {"name": "gps", "type": "gps", "topic": "gps/fix"}
    camera = [ex.feature_input(camera_kind)] if camera_kind else []
    for entry, truth_s in [(gps, GPS_LATENCY_S)] + [(c, CAMERA_LATENCY_S) for c in camera]:
        if fixed:
            entry["time_offset"] = -truth_s          # measurement time = stamp + offset
        if estimate:
            entry.update({"estimate_time_offset": True, "time_offset_stddev": PRIOR_STDDEV_S,
                          "time_offset_bound": BOUND_S, "time_offset_process_noise": process_noise})
    return ex.base_inputs(model) + [gps] + camera


@dataclass
class LatencyRun:
    name: str
    latency: bool                 # on the bag with stale GPS/camera
    estimate: bool = False
    fixed: bool = False
    process_noise: float = PROCESS_NOISE_S2_PER_S   # [s^2/s] of the online offsets


def process_noise_runs(values=(1e-7, 1e-6, 1e-4)):
    """More online-estimation runs, one per offset process noise."""
    return [LatencyRun("latency_estimated_q%g" % q, True, estimate=True, process_noise=q) for q in values]


TURNING_RUNS = [LatencyRun("no_latency", False), LatencyRun("latency_not_estimated", True),
                LatencyRun("latency_estimated", True, estimate=True), LatencyRun("latency_fixed_offsets", True,
                                                                                   fixed=True)]


@dataclass
class RunResult:
    score: dict
    offsets: Dict[str, dict] = field(default_factory=dict)  # input -> {"t_s", "offset_s", "stddev_s"} arrays


def read_offsets(status_csv, names=("gps", "camera_landmarks", "camera_lane_lines")):
    """Per input of `names` present: the published offset (time_offset + estimate) and its stddev over
    time [s], from dkff_replay --status-csv."""
    out = {}
    with open(status_csv) as f:
        for row in csv.DictReader(f):
            if row["name"] in names:
                d = out.setdefault(row["name"], {"t_s": [], "offset_s": [], "stddev_s": []})
                d["t_s"].append(float(row["stamp_s"]))
                d["offset_s"].append(float(row["time_offset_s"]))
                d["stddev_s"].append(float(row["time_offset_stddev_s"]))
    return {k: {q: np.array(v) for q, v in d.items()} for k, d in out.items()}


def replay_with_status(bag, config, work_dir, name, more_configs=()):
    """dkff_replay with the estimate CSV and the status CSV; more_configs: files merged over config (e.g. a
    saved time_offset_seeds file). Returns (estimate, offsets)."""
    cfg_path, csv_path, status_path = (os.path.join(work_dir, name + s) for s in (".yaml", ".csv", "_status.csv"))
    with open(cfg_path, "w") as f:
        yaml.safe_dump(config, f)
    cmd = [ex.find_replay(), "--config", cfg_path]
    for extra in more_configs:
        cmd += ["--config", extra]
    cmd += ["--csv", csv_path, "--status-csv", status_path, bag]
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if proc.returncode != 0:
        raise ex.ExperimentError("%s failed (%d): %s" % (" ".join(cmd), proc.returncode, proc.stderr[-2000:]))
    unknown = [line for line in proc.stderr.splitlines() if "unknown parameter" in line]
    if unknown:
        raise ex.ExperimentError("%s: %s" % (name, "; ".join(unknown)))
    return recorder.read_csv(csv_path), read_offsets(status_path)


def score(estimate, truth, skip_s):
    s = ex.score(estimate, truth, skip_s)
    s["horizontal_rmse_m"] = float(np.hypot(s["lateral_rmse_m"], s["longitudinal_rmse_m"]))
    return s


def simulate(sim, seed, work_dir, name):
    scenario = ex.make_scenario(sim, seed)
    bag = os.path.join(work_dir, "%s_seed%d.bag" % (name, seed))
    write_bag(scenario, bag)
    return scenario, bag


def run_turning(duration_s, seed, work_dir, model="3d", skip_s=15.0, runs=TURNING_RUNS, log=print,
                camera_kind="camera_points"):
    """The four turning-drive runs on two bags (without / with stale GPS and camera). camera_kind: the camera
    input, camera_points (the landmarks) or camera_lines (the lane lines instead). {run: RunResult}."""
    os.makedirs(work_dir, exist_ok=True)
    sim = deep_merge(TURNING_SIM, {"duration": float(duration_s)})
    if camera_kind == "camera_lines":
        sim = deep_merge(sim, {"sensors": {"camera": {"points": {"enabled": False}, "lines": {"enabled": True}}}})
    bags, results = {}, {}
    for latency in sorted({r.latency for r in runs}):
        scenario, bag = simulate(with_latency(sim) if latency else sim, seed, work_dir,
                                 "turning_latency" if latency else "turning_clean")
        bags[latency] = bag
        log("simulated %s (%.0f s)" % (bag, scenario.duration_s))
    truth = ex.truth_trajectory(scenario)
    for run in runs:
        cfg = ex.localizer_config(model, [], ex.initial_pose(scenario))
        cfg["inputs"] = localizer_inputs(model, camera_kind, run.estimate, run.fixed, run.process_noise)
        estimate, offsets = replay_with_status(bags[run.latency], cfg, work_dir, "turning_" + run.name)
        results[run.name] = RunResult(score(estimate, truth, skip_s), offsets if run.estimate else {})
        log("%s: horizontal RMSE %.3f m" % (run.name, results[run.name].score["horizontal_rmse_m"]))
    for bag in bags.values():
        os.remove(bag)
    return results


def run_straight(duration_s, seed, work_dir, model="3d", skip_s=10.0, log=print):
    """Straight constant speed, stale GPS (the only position reference besides the initial pose), its offset
    estimated. (RunResult, (min, max) speed [m/s])."""
    os.makedirs(work_dir, exist_ok=True)
    map_path = os.path.join(work_dir, "straight_road.osm")
    write_straight_map(map_path)
    sim = with_latency(deep_merge(STRAIGHT_SIM, {"duration": float(duration_s), "map": {"file": map_path}}))
    scenario, bag = simulate(sim, seed, work_dir, "straight")
    speeds = [scenario.trajectory.state(t).speed for t in np.arange(0.0, scenario.duration_s, 0.5)]
    log("straight: speed %.2f .. %.2f m/s" % (min(speeds), max(speeds)))
    # The initial pose is given loosely: a precise one plus the odometry would itself be an along-track
    # reference against which the latency is observable (docs/EVALUATION.md).
    cfg = ex.localizer_config(model, [], ex.initial_pose(scenario),
                              {"initialization": {"position_stddev": STRAIGHT_POSITION_STDDEV_M}})
    cfg["inputs"] = [i for i in localizer_inputs(model, None, estimate=True) if i["type"] != "road_height"]
    estimate, offsets = replay_with_status(bag, cfg, work_dir, "straight_estimated")
    os.remove(bag)
    return RunResult(score(estimate, ex.truth_trajectory(scenario), skip_s), offsets), (min(speeds), max(speeds))


STRAIGHT_LINES_RUNS = (("lines", False, 1.0), ("gps_lines", True, STRAIGHT_POSITION_STDDEV_M))  # name, GPS, start [m]


def run_straight_lines(duration_s, seed, work_dir, model="3d", skip_s=10.0, log=print):
    """The straight road with stale lane lines (and stale GPS in "gps_lines"), every offset estimated: a
    line along the road is the same image line wherever the car is on it, so its offset is unobservable
    (docs/EVALUATION.md, known limitations). {run: RunResult}."""
    os.makedirs(work_dir, exist_ok=True)
    map_path = os.path.join(work_dir, "straight_road.osm")
    write_straight_map(map_path)
    sim = with_latency(deep_merge(STRAIGHT_SIM, {"duration": float(duration_s), "map": {"file": map_path},
                                                 "sensors": {"camera": {"enabled": True,
                                                                        "points": {"enabled": False},
                                                                        "lines": {"enabled": True}}}}))
    scenario, bag = simulate(sim, seed, work_dir, "straight_lines")
    truth = ex.truth_trajectory(scenario)
    results = {}
    for name, with_gps, start_stddev_m in STRAIGHT_LINES_RUNS:
        cfg = ex.localizer_config(model, [], ex.initial_pose(scenario),
                                  {"initialization": {"position_stddev": start_stddev_m}})
        cfg["inputs"] = [i for i in localizer_inputs(model, "camera_lines", estimate=True)
                         if i["type"] != "road_height" and (with_gps or i["type"] != "gps")]
        estimate, offsets = replay_with_status(bag, cfg, work_dir, "straight_" + name)
        results[name] = RunResult(score(estimate, truth, skip_s), offsets)
        log("straight %s: horizontal RMSE %.3f m" % (name, results[name].score["horizontal_rmse_m"]))
    os.remove(bag)
    return results


def convergence_time_s(offsets, truth_s, tolerance_s=0.02):
    """[s] since the first status row after which the estimate stays within tolerance of truth_s; None if
    it never does."""
    err = np.abs(offsets["offset_s"] - truth_s)
    outside = np.nonzero(err > tolerance_s)[0]
    if len(outside) == 0:
        return 0.0
    if outside[-1] == len(err) - 1:
        return None
    return float(offsets["t_s"][outside[-1] + 1] - offsets["t_s"][0])


TRUTH_BY_INPUT = {"gps": -GPS_LATENCY_S, "camera_landmarks": -CAMERA_LATENCY_S, "camera_lane_lines": -CAMERA_LATENCY_S}


def summary_rows(turning, straight=None, straight_lines=None):
    """Markdown tables of the results (docs/EVALUATION.md, latency section); straight_lines: the runs of
    run_straight_lines."""
    rows = ["| run | horizontal RMSE [m] | lateral [m] | longitudinal [m] | vs no latency |", "|---|---|---|---|---|"]
    base = turning["no_latency"].score["horizontal_rmse_m"] if "no_latency" in turning else None
    for name, r in turning.items():
        s = r.score
        ratio = "%+.1f %%" % (100.0 * (s["horizontal_rmse_m"] / base - 1.0)) if base else "-"
        rows.append("| %s | %.3f | %.3f | %.3f | %s |" % (name, s["horizontal_rmse_m"], s["lateral_rmse_m"],
                                                         s["longitudinal_rmse_m"], ratio))
    rows += ["", "| drive | input | true offset [s] | final estimate [s] | final stddev [s] | "
             "within 0.02 s after [s] | max abs estimate [s] |", "|---|---|---|---|---|---|---|"]
    drives = [("turning", turning.get("latency_estimated")), ("straight", straight)]
    drives += [("straight, " + n.replace("_", " + "), r) for n, r in (straight_lines or {}).items()]
    for drive, r in drives:
        if r is None:
            continue
        for name, o in r.offsets.items():
            truth = TRUTH_BY_INPUT[name]
            tc = convergence_time_s(o, truth)
            rows.append("| %s | %s | %.3f | %.4f | %.4f | %s | %.3f |" % (
                drive, name, truth, o["offset_s"][-1], o["stddev_s"][-1], "never" if tc is None else "%.0f" % tc,
                float(np.max(np.abs(o["offset_s"])))))
    return "\n".join(rows)


def plot_offsets(path, turning, straight=None):
    """Each online offset estimate with its 3-sigma band over time, and the truth (one panel per drive and
    input)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    panels = [("turning", n, o) for n, o in turning["latency_estimated"].offsets.items()]
    if straight is not None:
        panels += [("straight, constant speed", n, o) for n, o in straight.offsets.items()]
    fig = Figure(figsize=(9.0, 2.6 * len(panels)))
    for k, (drive, name, o) in enumerate(panels):
        ax = fig.add_subplot(len(panels), 1, k + 1)
        t = o["t_s"] - o["t_s"][0]
        ax.fill_between(t, o["offset_s"] - 3 * o["stddev_s"], o["offset_s"] + 3 * o["stddev_s"], color="tab:blue",
                        alpha=0.2, label="3 sigma")
        ax.plot(t, o["offset_s"], color="tab:blue", label="estimate")
        ax.axhline(TRUTH_BY_INPUT[name], color="black", ls="--", label="truth")
        ax.axhspan(TRUTH_BY_INPUT[name] - 0.02, TRUTH_BY_INPUT[name] + 0.02, color="0.85", label="truth +- 0.02 s")
        if drive == "turning":   # the first seconds' wide band would hide the converged estimate
            ax.set_ylim(TRUTH_BY_INPUT[name] - 0.1, TRUTH_BY_INPUT[name] + 0.1)
        ax.set_ylabel("offset [s]")
        ax.set_title("%s: %s" % (drive, name), fontsize=9)
        ax.grid(True, alpha=0.3)
        if k == 0:
            ax.legend(fontsize=7, loc="lower right", ncol=4)
    fig.axes[-1].set_xlabel("time since initialization [s]")
    fig.tight_layout()
    FigureCanvasAgg(fig)
    fig.savefig(str(path), dpi=100)


def plot_rmse(path, turning):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    fig = Figure(figsize=(7.0, 3.2))
    ax = fig.add_subplot(1, 1, 1)
    names = [n for n in turning if "_q" not in n]     # the four runs, not the process-noise sweep
    lat = [turning[n].score["lateral_rmse_m"] for n in names]
    lon = [turning[n].score["longitudinal_rmse_m"] for n in names]
    x = np.arange(len(names))
    ax.bar(x - 0.2, lat, 0.4, label="lateral")
    ax.bar(x + 0.2, lon, 0.4, label="longitudinal")
    ax.set_xticks(x)
    ax.set_xticklabels([n.replace("_", "\n") for n in names], fontsize=8)
    ax.set_yscale("log")          # the unestimated run is an order of magnitude off
    ax.set_ylabel("RMSE [m]")
    ax.legend(fontsize=8)
    ax.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    FigureCanvasAgg(fig)
    fig.savefig(str(path), dpi=100)

