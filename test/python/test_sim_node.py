"""The simulator node on a real roscore: every topic at its rate, sane values, TF, /clock, clean errors."""
import json
import os
import subprocess
import sys
import time

import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
HERE = os.path.dirname(os.path.abspath(__file__))
DURATION_S = 6.0
RATES_HZ = {"gps/fix": 10, "wheel/odom": 50, "imu/data": 100, "vehicle/steering_angle": 50, "road_height": 10,
            "lidar/landmarks": 10, "camera/camera_info": 10, "camera/landmarks": 10, "camera/lane_lines": 10,
            "ground_truth/odom": 50}

pytestmark = pytest.mark.skipif(subprocess.run(["which", "roscore"], capture_output=True).returncode != 0,
                                reason="roscore is not installed")


def simulator(env, *args, timeout=120):
    return subprocess.run([sys.executable, os.path.join(REPO, "nodes", "simulator"), *args], env=env,
                          capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def recorded(ros_env, tmp_path_factory):
    out = tmp_path_factory.mktemp("probe") / "probe.json"
    probe = subprocess.Popen([sys.executable, os.path.join(HERE, "sim_topic_probe.py"), str(out), "90"], env=ros_env)
    time.sleep(2.0)
    run = simulator(ros_env, f"_duration:={DURATION_S}", "_rate_factor:=3.0", "_start_delay_s:=1.5")
    probe.wait(timeout=120)
    with open(out) as f:
        return run, json.load(f)


def test_node_exits_cleanly_and_reports(recorded):
    run, _ = recorded
    assert run.returncode == 0, run.stderr
    assert "simulated in" in run.stdout + run.stderr


def test_every_topic_at_its_rate(recorded):
    _, rec = recorded
    for topic, rate in RATES_HZ.items():
        stamps = np.array(rec[topic]["stamps"])
        assert rec[topic]["count"] == int(DURATION_S * rate) + 1, topic      # samples at 0, 1/rate, ..., duration
        assert np.allclose(np.diff(stamps), 1.0 / rate, atol=1e-6), topic
        assert stamps[0] == pytest.approx(1000.0)                            # start_time_s
        assert all(ns % 1000000 == 0 for ns in rec[topic]["nsecs"]), topic   # exact: k / rate, no float residue
    assert rec["clock"]["count"] >= DURATION_S * 100 and rec["clock"]["last"] == pytest.approx(1000.0 + DURATION_S)
    assert rec["tf"]["odom_base_link"] == rec["wheel/odom"]["count"]


def test_frames_and_static_tf(recorded):
    _, rec = recorded
    expected = {"gps/fix": "gps", "wheel/odom": "odom", "imu/data": "imu", "lidar/landmarks": "lidar",
                "camera/camera_info": "camera_optical", "camera/landmarks": "camera_optical",
                "camera/lane_lines": "camera_optical", "ground_truth/odom": "map", "road_height": "base_link"}
    for topic, frame in expected.items():
        assert rec[topic]["frame_id"] == frame, topic
    assert {tuple(x) for x in rec["tf_static"]} >= {("base_link", "gps"), ("base_link", "imu"), ("base_link", "lidar"),
                                                    ("base_link", "camera"), ("camera", "camera_optical")}


def test_values_are_sane(recorded):
    _, rec = recorded
    gps = np.array(rec["gps/fix"]["samples"])
    assert np.all(np.abs(gps[:, 0] - 49.02) < 0.01) and np.all(np.abs(gps[:, 1] - 8.43) < 0.01)
    assert gps[0, 3] == pytest.approx(0.25)
    imu = np.array(rec["imu/data"]["samples"])
    assert np.mean(imu[:, 2]) == pytest.approx(9.8, abs=0.3) and np.all(imu[:, 4] == -1.0)
    odom = np.array([s[:5] for s in rec["wheel/odom"]["samples"]], dtype=float)
    assert 5.0 < np.mean(odom[:, 3]) < 11.0
    truth = np.array([s[:5] for s in rec["ground_truth/odom"]["samples"]], dtype=float)
    travelled = np.sum(np.linalg.norm(np.diff(truth[:, :3], axis=0), axis=1))
    assert travelled == pytest.approx(np.mean(truth[:, 3]) * DURATION_S, rel=0.05)
    assert rec["camera/camera_info"]["samples"][0][:5] == [1280, 720, 1000.0, 0.0, 640.0]
    lines = [ln for frame in rec["camera/lane_lines"]["samples"] for ln in frame]
    assert len(lines) > 5 * len(rec["camera/lane_lines"]["samples"]) * 0.5
    assert all(ln[1] >= 0.0 and -np.pi < ln[2] <= np.pi for ln in lines)
    dets = [d for frame in rec["lidar/landmarks"]["samples"] for d in frame]
    assert dets and all(np.linalg.norm(d[1:]) <= 55.0 for d in dets)
    heights = np.array(rec["road_height"]["samples"])
    assert np.all(heights[:, 0] == 10.0) and np.all(np.abs(heights[:, 1]) < 2.0)


def test_bad_parameter_is_one_line_without_traceback(ros_env):
    run = simulator(ros_env, "_sensors:={gps: {rate_hz: -5}}", timeout=60)
    assert run.returncode != 0
    assert "sensors.gps.rate_hz" in run.stderr and "Traceback" not in run.stderr + run.stdout
    run = simulator(ros_env, "_map:={file: /nonexistent/town.osm}", timeout=60)
    assert run.returncode != 0 and "no such map file" in run.stderr and "Traceback" not in run.stderr
