"""The realistic scenario's models (docs/SIMULATOR.md "Realistic scenario"): the driven bicycle with its
steering-rate limit, understeer, side slip and stops; the GPS Gauss-Markov error and a fix stamped before
the instant it describes; the per-drive odometry scale; the drifting gyro bias; the route catalogue."""
import os

import numpy as np
import pytest

from dkff_localization.sim.params import ConfigError
from dkff_localization.sim.route import load_lanelet_map
from dkff_localization.sim.route_catalog import min_radius_m, select_routes
from dkff_localization.sim.scenario import Scenario
from dkff_localization.sim.trajectory import RoutePath
from dkff_localization.sim.vehicle import DrivenTrajectory

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
L_M, K_US = 2.8, 0.003


def turn_path(radius_m=6.0):
    """60 m straight, a left quarter turn of radius_m, 60 m straight."""
    a = np.linspace(0.0, np.pi / 2, 60)
    straight = np.column_stack([np.linspace(-60.0, 0.0, 121), np.zeros(121)])
    arc = np.column_stack([radius_m * np.sin(a), radius_m * (1.0 - np.cos(a))])
    out = np.column_stack([np.full(121, radius_m), radius_m + np.linspace(0.0, 60.0, 121)])
    return RoutePath(np.vstack([straight, arc[1:], out[1:]]), smoothing_m=1.0)


@pytest.fixture(scope="module")
def drive():
    return DrivenTrajectory(turn_path(), 40.0, wheelbase_m=L_M, speed_mps=8.0, initial_speed_mps=0.0,
                            max_lateral_accel_mps2=2.5, understeer_k_s2pm2=K_US, slip_rad_per_mps2=0.006,
                            stops=[{"at_m": 30.0, "duration_s": 3.0}])


def test_bicycle_turns_with_understeer_and_a_limited_steering_rate(drive):
    t = np.arange(0.0, 40.0, 0.05)
    s = [drive.state(x) for x in t]
    delta = np.array([x.steering for x in s])
    v = np.array([x.speed for x in s])
    r = np.array([x.yaw_rate for x in s])
    assert np.max(np.abs(np.diff(delta))) / 0.05 <= 0.6 + 1e-6
    assert 0.4 < np.max(r) < 1.0                        # a tight urban turn
    turning = np.abs(delta) > 0.2
    # Understeer: the yaw rate is below the filter's bicycle relation v tan(delta) / L.
    assert np.allclose(r[turning], v[turning] * np.tan(delta[turning]) / (L_M * (1 + K_US * v[turning] ** 2)),
                       rtol=1e-3, atol=1e-3)
    assert np.all(r[turning] < v[turning] * np.tan(delta[turning]) / L_M)
    # Side slip outwards (to the right in a left turn).
    lateral = np.array([x.lateral_speed for x in s])
    assert np.all(lateral[turning & (r > 0.3)] < 0.0)
    assert 0.05 < drive.max_cross_track_m() < 1.5      # it cuts the turn but stays in its lane


def test_bicycle_stops_and_waits(drive):
    t = np.arange(0.0, 40.0, 0.05)
    stopped = np.array([drive.state(x).speed < 1e-3 for x in t])
    dist = np.array([drive.state(x).distance for x in t])
    at_stop = stopped & (t > 1.0) & (t < 25.0)          # (later it stops at the end of the route)
    assert at_stop.sum() * 0.05 >= 2.5                  # the 3 s wait (and not before the start)
    assert np.all(np.abs(dist[at_stop] - 30.0) < 1.0)


def scenario(overrides, seed=3, duration=12.0):
    cfg = {"map": {"file": "maps/demo_town.osm", "base_elevation_file": "maps/demo_town_elevation.yaml"},
           "duration": duration, "seed": seed}
    cfg.update(overrides)
    return Scenario(cfg, REPO)


@pytest.fixture(scope="module")
def realistic():
    return scenario({"vehicle": {"model": "bicycle", "initial_speed_mps": 5.0},
                     "sensors": {"gps": {"stamp_lead_s": 0.12, "markov_sigma_horizontal_m": 0.5,
                                         "markov_time_constant_s": 30.0},
                                 "wheel_odometry": {"speed_scale_error_range": [-0.01, -0.005]},
                                 "imu": {"gyro_bias_radps": [0.0, 0.0, 0.003],
                                         "gyro_bias_random_walk_radps_per_sqrt_s": 1e-4},
                                 "lidar": {"enabled": False}, "camera": {"enabled": False}}})


def test_gps_fix_describes_the_car_after_its_stamp(realistic):
    fixes = [(t, m) for t, m in realistic.events() if m is not None and m.sensor == "gps"]
    assert len(fixes) > 100
    for t, m in fixes:
        assert m.describes_s == pytest.approx(m.stamp + 0.12, abs=1e-12)
        assert t >= m.describes_s - 1e-12                 # never delivered before the instant it describes
    assert np.diag(fixes[0][1].data["covariance"])[0] == pytest.approx(0.5**2 + 0.5**2)


def test_gps_markov_error_has_its_stddev_and_correlation_time(realistic):
    gps = realistic.sensor("gps")
    gps.last_t = None
    t = np.arange(0.0, 6000.0, 1.0)
    series = []
    for x in t:
        gps._step_markov(x)
        series.append(gps.markov_m[0])
    series = np.array(series)
    assert np.std(series) == pytest.approx(0.5, rel=0.15)
    assert np.corrcoef(series[:-1], series[1:])[0, 1] == pytest.approx(np.exp(-1.0 / 30.0), abs=0.02)
    lag = int(30.0)
    assert np.corrcoef(series[:-lag], series[lag:])[0, 1] == pytest.approx(np.exp(-1.0), abs=0.12)


def test_odometry_scale_is_drawn_per_drive_and_the_gyro_bias_drifts(realistic):
    odom = realistic.sensor("wheel_odometry")
    assert -0.01 <= odom.scale_error <= -0.005
    again = scenario({"vehicle": {"model": "bicycle"}, "sensors": {
        "wheel_odometry": {"speed_scale_error_range": [-0.01, -0.005]}}}, duration=1.0)
    assert again.sensor("wheel_odometry").scale_error == odom.scale_error     # same seed, same draw
    other = scenario({"sensors": {"wheel_odometry": {"speed_scale_error_range": [-0.01, -0.005]}}}, seed=4,
                     duration=1.0)
    assert other.sensor("wheel_odometry").scale_error != odom.scale_error
    bias = [m.data["true_gyro_bias"][2] for _, m in realistic.events() if m is not None and m.sensor == "imu"]
    assert bias[0] != bias[-1] and abs(bias[-1] - 0.003) < 0.003


def test_bad_realistic_keys_are_named():
    with pytest.raises(ConfigError, match="sensors.gps.stamp_lead_s"):
        scenario({"sensors": {"gps": {"stamp_lead_s": 0.1, "stamp_latency_s": 0.1}}}, duration=1.0)
    with pytest.raises(ConfigError, match="vehicle.stops"):
        scenario({"vehicle": {"stops": [{"at_m": 10.0, "duration_s": 2.0}]}}, duration=1.0)
    with pytest.raises(ConfigError, match="vehicle.model"):
        scenario({"vehicle": {"model": "tank"}}, duration=1.0)


def test_route_catalogue_is_deterministic_and_has_turns():
    lanelet_map, _ = load_lanelet_map(os.path.join(REPO, "maps", "demo_town.osm"), "utm", (49.02, 8.43, 0.0))
    first = select_routes(lanelet_map, 4, min_length_m=100.0, max_length_m=900.0, tight_radius_m=30.0)
    again = select_routes(lanelet_map, 4, min_length_m=100.0, max_length_m=900.0, tight_radius_m=30.0)
    assert [(r.start, r.goal) for r in first] == [(r.start, r.goal) for r in again]
    assert len(first) >= 2 and all(r.turns >= 1 and r.min_radius_m < 30.0 for r in first)
    assert min_radius_m(np.column_stack([np.linspace(0, 10, 11), np.zeros(11)])) == np.inf
    a = np.linspace(0.0, np.pi, 200)
    assert min_radius_m(np.column_stack([5.0 * np.cos(a), 5.0 * np.sin(a)])) == pytest.approx(5.0, rel=0.02)
