"""The realistic evaluation (docs/EVALUATION.md "Real roads"): drives of the realistic scenario
(config/simulator_realistic.yaml) on routes of the real Lanelet2 map and the demo town, written to bags through
the simulator's message contract (sim_bag.py), replayed with dkff_replay under the car and skid profiles and
two sensor sets, scored against the truth (real_roads_score.py).

Sensor sets: (a) GPS + odometry + IMU (+ steering for the car), (b) (a) + lane lines + lidar landmarks.
The localizer configurations are config/real_roads_{car,skid}.yaml; --calibration merges
config/real_roads_calibration.yaml (the online calibration states) into their inputs by name.
"""
import os
import time
from dataclasses import dataclass

from dkff_localization.evaluation import experiments as ex
from dkff_localization.evaluation import real_roads_score as rs
from dkff_localization.evaluation.sim_bag import write_bag
from dkff_localization.sim.params import deep_merge

SIM_CONFIG = os.path.join(ex.PACKAGE_DIR, "config", "simulator_realistic.yaml")
CALIBRATION_CONFIG = os.path.join(ex.PACKAGE_DIR, "config", "real_roads_calibration.yaml")
REAL_ORIGIN = {"latitude": 49.0, "longitude": 8.4, "altitude": 0.0}
FEATURE_INPUTS = ("camera_lane_lines", "lidar_landmarks")   # what set (b) adds to set (a)
SETS = ("a", "b")
PROFILES = ("car", "skid")
END_MARGIN_S = 3.0       # a drive ends this long after the vehicle stopped at the end of its route


@dataclass
class Drive:
    name: str
    sim: dict            # overrides over config/simulator.yaml + config/simulator_realistic.yaml


def real_map_available():
    return os.path.isfile(ex.REAL_MAP)


def real_map_drives(count):
    """`count` routes of the real map with intersection turns (route_catalog.select_routes)."""
    from dkff_localization.sim.route import load_lanelet_map
    from dkff_localization.sim.route_catalog import select_routes
    lanelet_map, _ = load_lanelet_map(ex.REAL_MAP, "utm", tuple(REAL_ORIGIN.values()))
    out = []
    for k, r in enumerate(select_routes(lanelet_map, count)):
        # Named by catalogue rank; the lanelet ids are in the route (results.json: drive_route).
        out.append(Drive("real%02d" % (k + 1), {
            "map": {"file": ex.REAL_MAP, "base_elevation_file": "", "origin": dict(REAL_ORIGIN)},
            "route": r.route_config()}))
    return out


def demo_town_drive():
    """The demo town's loop (hills, junction corners), the simulator's default map."""
    return Drive("demo_town", {})


def drives(routes, with_demo=True, log=print):
    """The real-map routes (skipped with a message when ../shared/data is absent) and the demo town."""
    out = []
    if routes > 0:
        if real_map_available():
            out += real_map_drives(routes)
        else:
            log("evaluate_real_roads: %s not found: the real-map routes are skipped (demo town only)" % ex.REAL_MAP)
    if with_demo:
        out.append(demo_town_drive())
    return out


def make_scenario(drive, seed, duration_s=None):
    """The drive's Scenario; its duration ends END_MARGIN_S after the vehicle stops at the end of an open route."""
    sim = deep_merge(ex.read_yaml(SIM_CONFIG), drive.sim)
    if duration_s is not None:
        sim = deep_merge(sim, {"duration": float(duration_s)})
    scenario = ex.make_scenario(sim, seed)
    if not scenario.route_closed:
        scenario.duration_s = min(scenario.duration_s, scenario.trajectory.end_time_s + END_MARGIN_S)
    return scenario


def merge_inputs_by_name(config, overlay):
    """config with overlay merged; overlay `inputs` entries are merged into the config's input of the same name
    (an unknown name is an error) instead of replacing the list."""
    overlay = dict(overlay or {})
    extra_inputs = overlay.pop("inputs", []) or []
    out = deep_merge(config, overlay)
    out["inputs"] = [dict(i) for i in out.get("inputs", [])]    # the caller's list stays as it was
    names = [i["name"] for i in out["inputs"]]
    for extra in extra_inputs:
        if extra["name"] not in names:
            continue      # e.g. the steering calibration of a skid run
        k = names.index(extra["name"])
        out["inputs"][k] = deep_merge(out["inputs"][k], extra)
    return out


def localizer_config(profile, sensor_set, scenario, calibration=None, override=None):
    """config/default.yaml + config/real_roads_<profile>.yaml (+ calibration, + override), inputs of the set,
    started at the drive's true pose."""
    cfg = deep_merge(ex.read_yaml(os.path.join(ex.PACKAGE_DIR, "config", "default.yaml")),
                     ex.read_yaml(os.path.join(ex.PACKAGE_DIR, "config", "real_roads_%s.yaml" % profile)))
    cfg["inputs"] = [i for i in cfg["inputs"] if sensor_set == "b" or i["name"] not in FEATURE_INPUTS]
    cfg = merge_inputs_by_name(cfg, calibration)
    cfg = merge_inputs_by_name(cfg, override)
    cfg["initialization"]["pose"] = [float(v) for v in ex.initial_pose(scenario)]
    return cfg


class Records:
    """What the scoring needs of the simulated records: GPS fixes with their truth, the true gyro bias."""

    def __init__(self):
        self.gps, self.gyro_bias = [], []

    def __call__(self, m):
        if m.sensor == "gps":
            self.gps.append((m.describes_s, m.data["position"], m.data["true_position"]))
        elif m.sensor == "imu":
            self.gyro_bias.append((m.describes_s, float(m.data["true_gyro_bias"][2])))


def run(drive_list, seeds, profiles, sets, work_dir, calibration=None, override=None, duration_s=None,
        keep_bags=False, log=print):
    """Every drive x seed: one bag, replayed for every profile and set. Returns a list of per-run score dicts."""
    os.makedirs(work_dir, exist_ok=True)
    results = []
    for drive in drive_list:
        for seed in seeds:
            t0 = time.monotonic()
            scenario = make_scenario(drive, seed, duration_s)
            bag = os.path.join(work_dir, "%s_seed%d.bag" % (drive.name, seed))
            records = Records()
            write_bag(scenario, bag, on_measurement=records)
            truth = ex.truth_trajectory(scenario)
            odom = scenario.sensor("wheel_odometry")
            tr = scenario.trajectory
            facts = {"drive": drive.name, "drive_route": drive.sim.get("route", "auto"), "seed": seed,
                     "duration_s": scenario.duration_s, "route_length_m": scenario.route_length_m,
                     "true_scale_error": odom.scale_error, "gps_stamp_lead_s": scenario.sensor("gps").stamp_lead_s,
                     "peak_yaw_rate_radps": tr.peak("r") if hasattr(tr, "peak") else None,
                     "max_cross_track_m": tr.max_cross_track_m() if hasattr(tr, "max_cross_track_m") else None}
            log("%s seed %d: %.0f s drive simulated in %.1f s" % (drive.name, seed, scenario.duration_s,
                                                               time.monotonic() - t0))
            gps_rmse = rs.gps_alone_rmse(records.gps, rs.SKIP_S)
            for profile in profiles:
                for sensor_set in sets:
                    name = "%s_seed%d_%s_%s" % (drive.name, seed, profile, sensor_set)
                    cfg = localizer_config(profile, sensor_set, scenario, calibration, override)
                    out_bag = os.path.join(work_dir, name + "_out.bag")
                    estimate, summary, stderr = rs.replay(bag, cfg, work_dir, name, out_bag)
                    score = rs.score_run(estimate, truth, records, out_bag, scenario.start_time_s,
                                         odom.scale_error)
                    score.update(facts, profile=profile, set=sensor_set, gps_alone_rmse_m=gps_rmse,
                                 unknown_parameters=rs.unknown_parameters(stderr))
                    results.append(score)
                    log("  %-5s %s: max %.2f m, rmse %.3f m (lat %.3f, lon %.3f), NEES %.1f, in95 %.0f %%"
                        % (profile, sensor_set, score["max_horizontal_m"], score["horizontal_rmse_m"],
                           score["lateral_rmse_m"], score["longitudinal_rmse_m"], score["nees_mean"],
                           100.0 * score["nees_in95"]))
                    if not keep_bags:
                        os.remove(out_bag)
            if not keep_bags:
                os.remove(bag)
    return results
