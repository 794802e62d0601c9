"""The experiments of docs/EVALUATION.md: the paper's Table 2, Table 3 and Fig. 13, and beyond it Filter 2D
against Filter 3D on hills and the DKFF against a centralized EKF (one local filter for every input).

Noise settings (paper Sec. VI) read the quoted figures as standard deviations, as docs/SIMULATOR.md does:
3D point by a 3D sensor "10 m Gaussian variance" -> sigma 10 m per axis; lines "5 pixel variance" -> sigma_rho
5 px (sigma_gamma keeps the simulator's 0.005 rad, the paper gives none); camera points "10 pixel distance
dependent variance" -> sigma 10 px at 20 m, growing in proportion to the distance. The paper's detections
are "idealistic": no misses, no false detections, map ids known. The vehicle starts from standstill at its
true pose (the localizer's pose initialization); no GPS, so the map features alone hold the position.
"""
from dkff_localization.evaluation.experiments import LocalizerRun, RunSpec, REAL_MAP
from dkff_localization.evaluation.sim_bag import FeatureSelection
from dkff_localization.sim.params import deep_merge

IDEAL = {"miss_probability": 0.0, "false_rate": 0.0}

# The simulator's demo town (hills up to 8 %, vertical curvature up to 1/400 1/m, a pole every 30 m, lane
# markings on every street). Rates: 20 Hz odometry/IMU/steering (one fusion epoch every 50 ms), 10 Hz
# camera, lidar and road height.
PAPER_SIM = {
    "duration": 60.0,
    "vehicle": {"initial_speed_mps": 0.0},
    "sensors": {
        "gps": {"enabled": False},
        "wheel_odometry": {"rate_hz": 20.0},
        "imu": {"rate_hz": 20.0},
        "steering": {"rate_hz": 20.0},
        "lidar": dict(IDEAL, sigma_m=[10.0, 10.0, 10.0]),
        "camera": {"points": dict(IDEAL, noise_model="distance", sigma_px=10.0, reference_distance_m=20.0),
                   "lines": dict(IDEAL, noise_model="hesse", sigma_rho_px=5.0)},
    },
}

ONE_OF_EACH = FeatureSelection(lidar_points=1, camera_points=1, camera_lines=1)


def with_duration(sim, duration_s):
    return deep_merge(sim, {"duration": float(duration_s)})


def tables_spec(duration_s=60.0, model="3d"):
    """Tables 2 and 3 from one bag per seed: one nearest 3D point, one nearest camera point and the longest
    camera line per frame."""
    runs = [LocalizerRun("point3d_sensor", model, ["points3d"]),
            LocalizerRun("line_camera", model, ["camera_lines"]),
            LocalizerRun("point3d_and_line", model, ["points3d", "camera_lines"]),
            LocalizerRun("point_camera", model, ["camera_points"]),
            LocalizerRun("point_camera_and_line", model, ["camera_points", "camera_lines"])]
    return RunSpec("tables", with_duration(PAPER_SIM, duration_s), ONE_OF_EACH, runs)


def fig13_spec(sigma_px, counts=(1, 2, 3, 4, 6), duration_s=60.0):
    """Fig. 13: camera points only, the N nearest per frame, at one pixel-noise level. The paper gives the
    noise of Fig. 13 "in pixels" (distance-dependent noise is named only for Fig. 15): constant sigma_px."""
    sim = deep_merge(with_duration(PAPER_SIM, duration_s), {"sensors": {
        "lidar": {"enabled": False},
        "camera": {"lines": {"enabled": False}, "points": {"noise_model": "constant", "sigma_px": float(sigma_px)}}}})
    variants = {"/camera/landmarks_n%d" % n: FeatureSelection(camera_points=n) for n in counts}
    runs = [LocalizerRun("n%d" % n, "3d", [("camera_points", "camera/landmarks_n%d" % n)],
                         selection=FeatureSelection(camera_points=n)) for n in counts]
    return RunSpec("fig13_sigma%g" % sigma_px, sim, None, runs, variants)


# Beyond the paper: the simulator's default sensor noise (lidar 0.1 m, camera 2 px, lines 2 px / 0.005 rad)
# with its misses (5 %) and false detections (0.1 per frame), all features in view, no GPS.
HILLS_SIM = {
    "duration": 60.0,
    "vehicle": {"initial_speed_mps": 0.0},
    "sensors": {"gps": {"enabled": False}, "wheel_odometry": {"rate_hz": 20.0}, "imu": {"rate_hz": 20.0},
                "steering": {"rate_hz": 20.0}, "camera": {"points": {"enabled": False}}},
}


def hills_spec(duration_s=60.0):
    """Filter 2D against Filter 3D on the demo town's hills, with the same 3D points and camera lines (the
    2D filter cannot use road height or the IMU pitch rate: its state has no climb angle)."""
    features = ["points3d", "camera_lines"]
    runs = [LocalizerRun("filter2d", "2d", features, bound=False), LocalizerRun("filter3d", "3d", features)]
    return RunSpec("hills", with_duration(HILLS_SIM, duration_s), None, runs)


def centralized_spec(duration_s=60.0):
    """DKFF (one local filter per input) against a centralized EKF: the same Dkff with every input in one
    local filter (`centralized: true`), which is exactly an EKF processing all measurements of an epoch."""
    features = ["points3d", "camera_lines"]
    runs = [LocalizerRun("dkff", "3d", features), LocalizerRun("centralized_ekf", "3d", features,
                                                                extra={"centralized": True})]
    return RunSpec("centralized", with_duration(HILLS_SIM, duration_s), None, runs)


def real_map_sim(sim):
    """The same drive on the real Karlsruhe Lanelet2 map (../shared/data), when it is present."""
    return deep_merge(sim, {"map": {"file": REAL_MAP, "base_elevation_file": "",
                                    "origin": {"latitude": 49.0, "longitude": 8.4, "altitude": 0.0}}})


# Paper figures for the tables [m]: (lateral, longitudinal).
PAPER_TABLE2 = {"point3d_sensor": (0.3, 0.6), "line_camera": (0.3, 0.5), "point3d_and_line": (0.1, 0.1)}
PAPER_TABLE3 = {"point_camera": (0.1, 0.08), "line_camera": (0.3, 0.5), "point_camera_and_line": (0.04, 0.04)}
