"""The realistic evaluation's scoring and configuration (evaluation/real_roads*.py), without a replay: errors
in the true heading frame, the 2D NEES, the calibration overlay merged by input name, dkff_replay's
unknown-parameter warnings and the targets' verdicts."""
import os

import numpy as np
import pytest

from dkff_localization.evaluation import real_roads as rr
from dkff_localization.evaluation import real_roads_report as report
from dkff_localization.evaluation import real_roads_score as rs
from dkff_localization.evaluation.experiments import PACKAGE_DIR, read_yaml
from dkff_localization.evaluation.trajectory import Trajectory

T0 = 1000.0


def test_errors_are_in_the_heading_frame_and_the_nees_uses_the_xy_covariance():
    t = T0 + np.arange(0.0, 20.0, 0.1)
    yaw = np.full(len(t), np.pi / 2)                      # heading north: lateral is -x, longitudinal +y
    truth = Trajectory.from_arrays(t, np.column_stack([np.zeros(len(t)), 5.0 * (t - T0), np.zeros(len(t))]), yaw)
    offset = np.array([0.3, -0.4, 0.0])
    cov = np.zeros((len(t), 6, 6))
    cov[:, 0, 0], cov[:, 1, 1], cov[:, 0, 1], cov[:, 1, 0] = 0.09, 0.04, 0.01, 0.01
    cov[:, 2, 2] = cov[:, 5, 5] = 1.0
    estimate = Trajectory.from_arrays(t, truth.position_m + offset, yaw, cov)
    when, h, lat, lon, nees = rs.errors(estimate, truth, T0)
    assert when[0] >= rs.SKIP_S - 1e-9
    assert np.allclose(h, 0.5) and np.allclose(lat, -0.3) and np.allclose(lon, -0.4)
    p = np.array([[0.09, 0.01], [0.01, 0.04]])
    assert np.allclose(nees, offset[:2] @ np.linalg.solve(p, offset[:2]))


def test_calibration_overlay_merges_into_the_inputs_by_name():
    cfg = {"model": "3d", "inputs": [{"name": "gps", "type": "gps"}, {"name": "wheel_odometry", "type": "odometry",
                                                                      "use_speed": True}]}
    merged = rr.merge_inputs_by_name(cfg, {"inputs": [{"name": "wheel_odometry", "estimate_scale": True},
                                                      {"name": "steering", "bias": 1.0}], "frequency": 20.0})
    assert merged["inputs"][1] == {"name": "wheel_odometry", "type": "odometry", "use_speed": True,
                                   "estimate_scale": True}
    assert merged["inputs"][0] == {"name": "gps", "type": "gps"} and len(merged["inputs"]) == 2
    assert merged["frequency"] == 20.0 and cfg["inputs"][1] == {"name": "wheel_odometry", "type": "odometry",
                                                                "use_speed": True}
    overlay = read_yaml(rr.CALIBRATION_CONFIG)
    assert {i["name"] for i in overlay["inputs"]} <= {"wheel_odometry", "imu", "gps"}


@pytest.mark.parametrize("profile", ["car", "skid"])
def test_sensor_sets_of_the_shipped_configurations(profile):
    full = read_yaml(os.path.join(PACKAGE_DIR, "config", "real_roads_%s.yaml" % profile))
    names = [i["name"] for i in full["inputs"]]
    assert full["vehicle_profile"] == profile
    assert ("steering" in names) == (profile == "car")
    assert set(rr.FEATURE_INPUTS) <= set(names)


def test_unknown_parameters_are_read_from_the_replay_warnings():
    stderr = ("dkff_replay: unknown parameter ~inputs[1].estimate_scale ignored (misspelled?)\n"
              "dkff_replay: 77.0 s of bag in 9 s wall\n")
    assert rs.unknown_parameters(stderr) == ["~inputs[1].estimate_scale"]


def test_verdicts_pass_fail_and_not_available():
    run = {"set": "a", "max_horizontal_m": 2.5, "horizontal_rmse_m": 0.3, "lateral_rmse_m": 0.2,
           "longitudinal_rmse_m": 0.2, "nees_mean": 2.0, "nees_in95": 0.95, "scale_error_after_60s": None,
           "gyro_bias_error_radps": 0.0005, "gps_alone_rmse_m": 0.6}
    v = report.verdicts(run)
    assert v["no_divergence"] == "FAIL" and v["rmse_a"] == "pass" and v["lateral_b"] == "n/a"
    assert v["scale"] == "n/a" and v["gyro_bias"] == "pass" and v["beats_gps"] == "pass"
    rows = report.aggregate([dict(run, profile="car", drive="d1", seed=1),
                             dict(run, profile="car", drive="d2", seed=1, max_horizontal_m=1.0)])
    assert rows[0]["verdicts"]["no_divergence"] == "FAIL" and rows[0]["failed_drives"]["no_divergence"] == 1
    assert "| FAIL |" in report.table(rows)
