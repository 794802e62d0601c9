"""scripts/rl_config_to_dkff on robot_localization-style configs: the YAML it writes and the warnings it prints."""
import os
import subprocess
import sys

import yaml

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
SCRIPT = os.path.join(REPO, "scripts", "rl_config_to_dkff")
F, T = False, True


def config(*axes):
    """A robot_localization _config vector with the named axes true."""
    names = ("x y z roll pitch yaw vx vy vz vroll vpitch vyaw ax ay az").split()
    assert set(axes) <= set(names)
    return [n in axes for n in names]


def run(tmp_path, params):
    src = tmp_path / "ekf.yaml"
    src.write_text(yaml.safe_dump(params))
    env = dict(os.environ, PYTHONPATH=os.path.join(REPO, "src") + os.pathsep + os.environ.get("PYTHONPATH", ""))
    p = subprocess.run([sys.executable, SCRIPT, str(src)], env=env, capture_output=True, text=True, timeout=60,
                       stdin=subprocess.DEVNULL)
    assert p.returncode == 0, p.stderr
    warnings = [line[len("warning: "):] for line in p.stderr.splitlines() if line.startswith("warning: ")]
    return yaml.safe_load(p.stdout), warnings


def test_two_d_mode_odometry_and_imu_under_a_node_namespace(tmp_path):
    out, warnings = run(tmp_path, {"ekf_se": {
        "frequency": 50, "two_d_mode": True, "map_frame": "map", "odom_frame": "odom", "base_link_frame": "base",
        "world_frame": "map", "publish_tf": False,
        "odom0": "wheel/odom", "odom0_config": config("vx", "vy", "vyaw"), "odom0_queue_size": 7,
        "imu0": "imu/data", "imu0_config": config("vyaw", "vpitch", "ax"),
    }})
    assert out == {
        "model": "2d", "vehicle_profile": "skid", "frequency": 50, "map_frame": "map", "odom_frame": "odom",
        "base_frame": "base", "publish_tf": False, "initialization": {"mode": "pose"},
        "inputs": [
            {"name": "odom0", "type": "odometry", "topic": "wheel/odom", "use_speed": T, "use_yaw_rate": T,
             "use_lateral_velocity": T, "queue_size": 7},
            {"name": "imu0", "type": "imu", "topic": "imu/data", "use_yaw_rate": T, "use_pitch_rate": F,
             "use_longitudinal_accel": F, "use_orientation_yaw": F, "use_orientation_pitch": F},
        ]}
    assert any("imu0: two_d_mode" in w for w in warnings), warnings


def test_differential_pose_and_twist_in_3d(tmp_path):
    out, warnings = run(tmp_path, {
        "two_d_mode": False,
        "pose0": "lidar/pose", "pose0_config": config("x", "y", "z", "roll", "pitch", "yaw"),
        "pose0_differential": True, "pose0_pose_rejection_threshold": 3.0,
        "twist0": "radar/twist", "twist0_config": config("vx", "vz", "vyaw"),
    })
    pose, twist = out["inputs"]
    assert pose == {"name": "pose0", "type": "pose", "topic": "lidar/pose", "use_x": T, "use_y": T, "use_z": T,
                    "use_yaw": T, "use_pitch": T, "differential": T,
                    # chi-square cdf of 3^2 with 5 dof (x y z yaw pitch)
                    "gate_probability": 0.890936}
    assert twist == {"name": "twist0", "type": "twist", "topic": "radar/twist", "use_speed": T,
                     "use_yaw_rate": T, "use_lateral_velocity": F}
    assert out["model"] == "3d"
    assert "pose0: roll not fused: the vehicle model has no roll" in warnings
    assert any(w.startswith("twist0: vz not fused") for w in warnings), warnings


def test_imu_with_orientation_and_differential_odometry(tmp_path):
    out, warnings = run(tmp_path, {
        "odom0": "odom", "odom0_config": config("x", "y", "yaw"), "odom0_differential": True,
        "imu0": "imu", "imu0_config": config("roll", "pitch", "yaw", "vroll", "vpitch", "vyaw", "ax", "ay"),
        "imu0_relative": True, "imu0_remove_gravitational_acceleration": True,
        "initial_state": [1.0, 2.0, 0.5, 0, 0, 0.3, 0, 0, 0, 0, 0, 0, 0, 0, 0],
        "initial_estimate_covariance": [4.0 if i % 16 == 0 else 0.0 for i in range(225)],
    })
    odom, imu = out["inputs"]
    assert odom == {"name": "odom0", "type": "odometry", "topic": "odom", "use_speed": T, "use_yaw_rate": T,
                    "use_lateral_velocity": T}
    assert imu == {"name": "imu0", "type": "imu", "topic": "imu", "use_yaw_rate": T, "use_pitch_rate": T,
                   "use_longitudinal_accel": T, "use_orientation_yaw": T, "use_orientation_pitch": T}
    assert out["initialization"] == {"mode": "pose", "pose": [1.0, 2.0, 0.5, 0.3], "position_stddev": 2.0,
                                     "yaw_stddev": 2.0, "velocity_stddev": 2.0, "vertical_velocity_stddev": 2.0,
                                     "yaw_rate_stddev": 2.0, "alpha_stddev": 2.0, "alpha_rate_stddev": 2.0}
    joined = "\n".join(warnings)
    assert "odom0_differential: x differences fused as the message's vx" in joined
    assert "imu0: roll vroll not fused" in joined
    assert "imu0: ay not fused" in joined
    assert "imu0_relative: no equivalent" in joined
    assert "imu0_remove_gravitational_acceleration" in joined


def test_unknown_keys_unmappable_inputs_and_odom_world_frame(tmp_path):
    out, warnings = run(tmp_path, {
        "world_frame": "odom", "odom_frame": "odom", "frequency": 5000.0, "sensor_timeout": 0.1,
        "process_noise_covariance": [0.05] * 225, "no_such_key": 3, "odom0_no_such_suffix": 1,
        "odom0": "gps/odom", "odom0_config": config("x", "y"),  # pose-only Odometry: nothing to fuse here
        "odom1": "wheel", "odom1_config": [True] * 14,            # malformed vector
        "twist0": "t", "twist0_config": config("vx"), "twist0_twist_rejection_threshold": 1.0e300,
    })
    assert out == {"model": "3d", "vehicle_profile": "skid", "odom_frame": "", "map_frame": "odom",
                   "initialization": {"mode": "pose"},
                   "inputs": [{"name": "twist0", "type": "twist", "topic": "t", "use_speed": T, "use_yaw_rate": F,
                               "use_lateral_velocity": F, "gate_probability": 0.0}]}
    joined = "\n".join(warnings)
    for expected in ("no_such_key: unknown key", "odom0_no_such_suffix: unknown key",
                     "odom0: nothing this package can fuse", "odom1_config: expected 15 booleans",
                     "sensor_timeout: no equivalent", "process_noise_covariance: no equivalent",
                     "frequency 5000.0 outside", "world_frame = odom_frame"):
        assert expected in joined, (expected, warnings)


def test_an_output_rate_below_2_hz_brings_the_status_rate_down_with_it(tmp_path):
    # ~local_filters goes out with an output tick: the node refuses local_filters_frequency > frequency.
    out, _ = run(tmp_path, {"frequency": 1.0, "odom0": "wheel", "odom0_config": config("vx")})
    assert out["frequency"] == 1.0 and out["local_filters_frequency"] == 1.0


def test_help_and_bad_file(tmp_path):
    p = subprocess.run([sys.executable, SCRIPT, "--help"], capture_output=True, text=True, timeout=60,
                       env=dict(os.environ, PYTHONPATH=os.path.join(REPO, "src")), stdin=subprocess.DEVNULL)
    assert p.returncode == 0 and "usage: rl_config_to_dkff" in p.stdout
    bad = tmp_path / "bad.yaml"
    bad.write_text("- just\n- a list\n")
    p = subprocess.run([sys.executable, SCRIPT, str(bad)], capture_output=True, text=True, timeout=60,
                       env=dict(os.environ, PYTHONPATH=os.path.join(REPO, "src")), stdin=subprocess.DEVNULL)
    assert p.returncode == 1 and "must be a mapping" in p.stderr
