"""Regression version of docs/EVALUATION.md (make evaluate): short simulated drives written straight to bags,
replayed with dkff_replay, scored against the truth. Asserts what the full batch shows: combining features
beats each alone, Filter 3D beats Filter 2D on hills, the NEES is not overconfident. Also the replay tool's
command line on bad input. Needs the built workspace (dkff_replay) and the package's config/default.yaml."""
import subprocess

import numpy as np
import pytest

from dkff_localization.evaluation import experiments as ex
from dkff_localization.evaluation import paper_runs as pr

DURATION_S = 30.0
SKIP_S = 10.0


def _replay_or_skip():
    try:
        return ex.find_replay()
    except ex.ExperimentError as e:
        pytest.skip(str(e))


def _horizontal(a):
    return float(np.hypot(a["lateral_rmse_m"], a["longitudinal_rmse_m"]))


@pytest.fixture(scope="module")
def tables(tmp_path_factory):
    _replay_or_skip()
    spec = ex.copy_spec(pr.tables_spec(DURATION_S), skip_s=SKIP_S)
    results = ex.run_spec(spec, [1], str(tmp_path_factory.mktemp("tables")), with_bound=False, log=lambda *_: None)
    return {name: ex.aggregate(r) for name, r in results.items()}


@pytest.fixture(scope="module")
def hills(tmp_path_factory):
    _replay_or_skip()
    spec = ex.copy_spec(pr.hills_spec(DURATION_S), skip_s=SKIP_S)
    results = ex.run_spec(spec, [1], str(tmp_path_factory.mktemp("hills")), with_bound=False, log=lambda *_: None)
    return {name: ex.aggregate(r) for name, r in results.items()}


@pytest.fixture(scope="module")
def centralized(tmp_path_factory):
    _replay_or_skip()
    spec = ex.copy_spec(pr.centralized_spec(DURATION_S), skip_s=SKIP_S)
    results = ex.run_spec(spec, [1], str(tmp_path_factory.mktemp("ekf")), with_bound=False, log=lambda *_: None)
    return {name: ex.aggregate(r) for name, r in results.items()}


def test_camera_point_and_line_beat_each_alone(tables):
    both = _horizontal(tables["point_camera_and_line"])
    assert both < _horizontal(tables["point_camera"])
    assert both < _horizontal(tables["line_camera"])


def test_3d_point_and_line_beat_the_3d_point_alone(tables):
    # sigma 10 m per axis: the point alone leaves metres of error, the line brings it to centimetres.
    assert _horizontal(tables["point3d_and_line"]) < 0.2 * _horizontal(tables["point3d_sensor"])


def test_every_feature_keeps_the_vehicle_localized(tables):
    for name, a in tables.items():
        limit = 3.0 if name == "point3d_sensor" else 0.3
        assert _horizontal(a) < limit, name


def test_filter3d_beats_filter2d_on_hills(hills):
    assert _horizontal(hills["filter3d"]) < 0.1
    assert _horizontal(hills["filter3d"]) < 0.5 * _horizontal(hills["filter2d"])
    assert hills["filter3d"]["vertical_rmse_m"] < 0.1


def test_dkff_matches_the_centralized_ekf(centralized):
    """The DKFF fuses to the centralized EKF's accuracy (equal in the linear case, eq 21)."""
    dkff, ekf = _horizontal(centralized["dkff"]), _horizontal(centralized["centralized_ekf"])
    assert dkff < 0.1 and ekf < 0.1
    assert 0.5 < dkff / ekf < 2.0


def test_nees_not_overconfident_and_mostly_inside_its_interval(tables, hills):
    """The mean NEES stays below the upper end of its chi-square band (an overconfident filter exceeds it),
    and at least 80 % of the samples lie in the per-sample 95 % interval. The filter is conservative here:
    the simulated vehicle moves more smoothly than the model's process noise allows for."""
    for name, a in list(tables.items()) + [("filter3d", hills["filter3d"])]:
        assert a["nees_mean"] <= a["nees_band"][1], name
        assert a["nees_fraction_in_interval"] >= 0.8, name


def test_replay_rejects_bad_parameters_and_missing_bags(tmp_path):
    replay = _replay_or_skip()
    cfg = tmp_path / "bad.yaml"
    cfg.write_text("model: 4d\ninputs: [{name: odo, type: odometry, topic: wheel/odom}]\n")
    p = subprocess.run([replay, "--config", str(cfg), str(tmp_path / "none.bag")], capture_output=True, text=True)
    assert p.returncode == 2 and "model" in p.stderr
    good = tmp_path / "good.yaml"
    good.write_text("initialization: {mode: pose}\ninputs: [{name: odo, type: odometry, topic: wheel/odom}]\n")
    p = subprocess.run([replay, "--config", str(good), str(tmp_path / "none.bag")], capture_output=True, text=True)
    assert p.returncode == 2 and "none.bag" in p.stderr
    p = subprocess.run([replay, "--config", str(good), "--set", "frequency", "x.bag"], capture_output=True, text=True)
    assert p.returncode == 2 and "KEY=VALUE" in p.stderr
    broken = tmp_path / "broken.yaml"
    broken.write_text("model: [unclosed\n")
    p = subprocess.run([replay, "--config", str(broken), "x.bag"], capture_output=True, text=True)
    assert p.returncode == 2 and "broken.yaml" in p.stderr


def test_replay_configs_merge_in_order_and_set_overrides(tmp_path):
    """Like the node's rosparam files: a later --config overrides an earlier one key by key, --set last."""
    replay = _replay_or_skip()
    bad = tmp_path / "bad.yaml"
    bad.write_text("frequency: 0\ninitialization: {mode: pose}\ninputs: [{name: odo, type: odometry, topic: o}]\n")
    fix = tmp_path / "fix.yaml"
    fix.write_text("frequency: 10\n")
    missing = str(tmp_path / "none.bag")
    p = subprocess.run([replay, "--config", str(bad), missing], capture_output=True, text=True)
    assert p.returncode == 2 and "frequency" in p.stderr
    p = subprocess.run([replay, "--config", str(bad), "--config", str(fix), missing], capture_output=True, text=True)
    assert p.returncode == 2 and "none.bag" in p.stderr and "frequency" not in p.stderr
    p = subprocess.run([replay, "--config", str(bad), "--config", str(fix), "--set", "frequency=0", missing],
                       capture_output=True, text=True)
    assert p.returncode == 2 and "frequency" in p.stderr


def test_replay_is_faster_than_real_time_and_writes_the_estimate(tmp_path):
    """A 20 s drive with every sensor: the replay writes a CSV the evaluation reads and runs far faster than
    real time (the figure of docs/PERFORMANCE.md is measured on the 60 s demo drive)."""
    _replay_or_skip()
    from dkff_localization.evaluation import recorder
    from dkff_localization.evaluation.sim_bag import write_bag
    scenario = ex.make_scenario({"duration": 20.0}, 3)
    bag = str(tmp_path / "drive.bag")
    counts = write_bag(scenario, bag)
    assert counts["/ground_truth/odom"] == 1001 and counts["/map"] == 1
    cfg = ex.localizer_config("3d", ["points3d", "camera_points", "camera_lines"], ex.initial_pose(scenario))
    estimate, summary = ex.replay(bag, cfg, str(tmp_path), "full")
    assert summary["had_map"] and summary["estimates"] >= 20.0 * cfg["frequency"] - 1
    assert summary["bag_duration_s"] / summary["core_cpu_s"] > 20.0
    assert len(recorder.read_csv(str(tmp_path / "full.csv"))) == len(estimate)
    score = ex.score(estimate, ex.truth_trajectory(scenario), 5.0)
    assert np.hypot(score["lateral_rmse_m"], score["longitudinal_rmse_m"]) < 0.2
