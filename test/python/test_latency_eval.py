"""Short version of the sensor latency evaluation (issue 8, docs/EVALUATION.md "Sensor latency"): simulated
stale GPS (0.15 s) and camera (0.05 s) through dkff_replay. Asserts: on a drive with turns and speed changes
both online offsets converge to within 0.02 s of the truth and the position RMSE comes back to within 10 %
of the latency-free run, while without estimation it is measurably worse and fixed offsets restore it; on a
straight constant-speed road the estimates keep their priors (no wandering, no collapsed covariance); the
offsets saved at the end of a replay seed the next one; on the straight road with lane lines the GPS offset
and the lines' own offset stay unobservable and the lines hold the lane, while on the turning drive the lines'
offset converges. Needs the built workspace (dkff_replay)."""
import os

import numpy as np
import pytest
import yaml

from dkff_localization.evaluation import experiments as ex
from dkff_localization.evaluation import latency as lat

TURNING_S = 100.0
STRAIGHT_S = 60.0
STRAIGHT_LINES_S = 40.0


def _replay_or_skip():
    try:
        return ex.find_replay()
    except ex.ExperimentError as e:
        pytest.skip(str(e))


@pytest.fixture(scope="module")
def turning(tmp_path_factory):
    _replay_or_skip()
    return lat.run_turning(TURNING_S, 1, str(tmp_path_factory.mktemp("turning")), log=lambda *_: None)


@pytest.fixture(scope="module")
def straight(tmp_path_factory):
    _replay_or_skip()
    result, speeds = lat.run_straight(STRAIGHT_S, 1, str(tmp_path_factory.mktemp("straight")), log=lambda *_: None)
    return result, speeds


@pytest.fixture(scope="module")
def straight_lines(tmp_path_factory):
    _replay_or_skip()
    return lat.run_straight_lines(STRAIGHT_LINES_S, 1, str(tmp_path_factory.mktemp("straight_lines")),
                                  log=lambda *_: None)


@pytest.fixture(scope="module")
def turning_lines(tmp_path_factory):
    _replay_or_skip()
    return lat.run_turning(TURNING_S, 1, str(tmp_path_factory.mktemp("turning_lines")), log=lambda *_: None,
                           runs=[lat.LatencyRun("latency_estimated", True, estimate=True)],
                           camera_kind="camera_lines")


def _keeps_prior(o):
    """The estimate stays inside its prior (0 +- 1 sigma) and its stddev does not collapse."""
    return (bool(np.all(np.isfinite(o["offset_s"]))) and np.max(np.abs(o["offset_s"])) <= lat.PRIOR_STDDEV_S
            and np.min(o["stddev_s"]) >= 0.5 * lat.PRIOR_STDDEV_S)


def _rmse(turning, name):
    return turning[name].score["horizontal_rmse_m"]


def test_online_offsets_converge_to_the_true_latencies(turning):
    offsets = turning["latency_estimated"].offsets
    assert set(offsets) == {"gps", "camera_landmarks"}
    for name, o in offsets.items():
        truth = lat.TRUTH_BY_INPUT[name]
        last = o["t_s"] >= o["t_s"][-1] - 20.0       # the last 20 s
        assert np.all(np.abs(o["offset_s"][last] - truth) < 0.02), (name, o["offset_s"][last])
        assert lat.convergence_time_s(o, truth) is not None
        assert np.all(np.isfinite(o["stddev_s"])) and o["stddev_s"][-1] < 0.02   # the covariance says so


def test_estimation_restores_the_latency_free_accuracy(turning):
    clean = _rmse(turning, "no_latency")
    assert _rmse(turning, "latency_estimated") <= 1.10 * clean
    assert _rmse(turning, "latency_fixed_offsets") <= 1.10 * clean
    # Unestimated, the stale GPS and camera leave a visible along-track error.
    assert _rmse(turning, "latency_not_estimated") >= 1.3 * clean


def test_unobservable_straight_drive_keeps_the_priors(straight):
    result, speeds = straight
    assert speeds[1] - speeds[0] < 1e-6                 # really constant speed
    for name, o in result.offsets.items():
        assert np.all(np.isfinite(o["offset_s"]))
        assert _keeps_prior(o), (name, o["offset_s"], o["stddev_s"])


def test_lane_lines_hold_the_lane_and_leave_the_gps_offset_unobservable(straight_lines):
    for name, r in straight_lines.items():
        assert r.score["lateral_rmse_m"] < 0.02, (name, r.score)
    # Lines along the road say nothing about the along-track position: the GPS offset keeps its prior.
    gps = straight_lines["gps_lines"].offsets["gps"]
    assert _keeps_prior(gps), (gps["offset_s"], gps["stddev_s"])


def test_lane_line_offset_keeps_its_prior_on_a_straight_road(straight_lines):
    # A line along the road is the same image line wherever the car is on it: H f(x) is only the estimate's
    # rate noise, which must not be read as motion (docs/MODEL.md, "Time offsets"; without the test it goes to +0.3 s).
    for name, r in straight_lines.items():
        o = r.offsets["camera_lane_lines"]
        assert _keeps_prior(o), (name, o["offset_s"][-1], o["stddev_s"][-1])


def test_lane_line_offset_converges_on_the_turning_drive(turning_lines):
    # ... while where the lines do move in the image (curves, lines across the road) their offset is learnt.
    o = turning_lines["latency_estimated"].offsets["camera_lane_lines"]
    assert abs(o["offset_s"][-1] + lat.CAMERA_LATENCY_S) < 0.02, o["offset_s"][-1]
    assert o["stddev_s"][-1] < 0.02


def test_offsets_saved_by_one_replay_seed_the_next(tmp_path):
    _replay_or_skip()
    sim = lat.with_latency({"duration": 30.0, "sensors": {"lidar": {"enabled": False},
                                                          "camera": {"lines": {"enabled": False}}}})
    scenario, bag = lat.simulate(sim, 2, str(tmp_path), "seed")
    cfg = ex.localizer_config("3d", [], ex.initial_pose(scenario))
    cfg["inputs"] = lat.localizer_inputs("3d", "camera_points", estimate=True)
    saved = str(tmp_path / "offsets.yaml")
    cfg["time_offsets_file"] = saved
    _, first = lat.replay_with_status(bag, cfg, str(tmp_path), "first")
    with open(saved) as f:
        seeds = yaml.safe_load(f)["time_offset_seeds"]
    assert set(seeds) == {i["name"] for i in cfg["inputs"]}
    assert seeds["gps"] == pytest.approx(first["gps"]["offset_s"][-1], abs=2e-3)
    assert seeds["wheel_odometry"] == 0.0
    # The next run takes the saved file as one more configuration file: it starts at the saved offsets.
    del cfg["time_offsets_file"]
    _, second = lat.replay_with_status(bag, cfg, str(tmp_path), "second", more_configs=[saved])
    assert second["gps"]["offset_s"][0] == pytest.approx(seeds["gps"], abs=1e-5)
    assert second["camera_landmarks"]["offset_s"][0] == pytest.approx(seeds["camera_landmarks"], abs=1e-5)
    os.remove(bag)
