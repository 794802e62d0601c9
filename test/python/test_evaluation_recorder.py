"""Bag and CSV input of the evaluation, and the `evaluate` tool end to end on a bag written here."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest
import rosbag
import rospy
from geometry_msgs.msg import Point
from nav_msgs.msg import Odometry
from sensor_msgs.msg import NavSatFix, NavSatStatus

from dkff_localization.evaluation import recorder
from dkff_localization.evaluation.trajectory import EvaluationError, Trajectory
from dkff_localization.msg import HdMap, MapPolyline

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def odometry(t, x, y, yaw, var=None):
    m = Odometry()
    m.header.stamp = rospy.Time.from_sec(t)
    m.header.frame_id = "map"
    m.child_frame_id = "base_link"
    m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z = x, y, 0.5
    m.pose.pose.orientation.z, m.pose.pose.orientation.w = np.sin(yaw / 2), np.cos(yaw / 2)
    if var is not None:
        m.pose.covariance = list(np.diag([var, var, var, 0.01, 0.01, 0.001]).reshape(-1))
    return m


def write_demo_bag(path, lateral_offset_m=0.25, n=200):
    """A 20 s drive north-east at 5 m/s; the estimate is shifted to the left of the truth and stamped
    10 ms late."""
    heading = np.radians(30.0)
    with rosbag.Bag(str(path), "w") as bag:
        m = HdMap(projection="utm", origin_latitude=49.0, origin_longitude=8.4, origin_altitude=0.0)
        m.header.frame_id = "map"
        m.polylines = [MapPolyline(id=1, type="line_thin", subtype="solid",
                                   points=[Point(0.0, 3.0, 0.0), Point(90.0, 55.0, 0.0)])]
        bag.write("/map", m, rospy.Time.from_sec(0.0))
        for k in range(n):
            t = 0.1 * k
            x, y = 5.0 * t * np.cos(heading), 5.0 * t * np.sin(heading)
            bag.write("/ground_truth/odom", odometry(t, x, y, heading), rospy.Time.from_sec(t))
            if k % 2:
                ex, ey = x - lateral_offset_m * np.sin(heading), y + lateral_offset_m * np.cos(heading)
                bag.write("/odometry/filtered", odometry(t + 0.01, ex, ey, heading, var=0.04),
                          rospy.Time.from_sec(t + 0.01))
            if k % 10 == 0:
                fix = NavSatFix(latitude=49.0 + 1e-6 * k, longitude=8.4, altitude=0.0)
                fix.header.stamp = rospy.Time.from_sec(t)
                fix.status.status = NavSatStatus.STATUS_NO_FIX if k == 50 else NavSatStatus.STATUS_FIX
                bag.write("/gps/fix", fix, rospy.Time.from_sec(t))


def test_csv_round_trip_keeps_poses_and_covariance(tmp_path):
    cov = np.tile(np.diag([0.1, 0.2, 0.3, 0.4, 0.5, 0.6]), (3, 1, 1))
    traj = Trajectory.from_arrays([1.0, 2.0, 3.0], [[1, 2, 3], [4, 5, 6], [7, 8, 9]], [0.1, -3.0, 3.1], cov)
    recorder.write_csv(tmp_path / "t.csv", traj)
    back = recorder.read_csv(tmp_path / "t.csv")
    np.testing.assert_allclose(back.stamps_s, traj.stamps_s)
    np.testing.assert_allclose(back.position_m, traj.position_m)
    np.testing.assert_allclose(back.yaw_rad, traj.yaw_rad)
    np.testing.assert_allclose(back.covariance, cov)


def test_csv_with_quaternions_and_a_bad_row(tmp_path):
    (tmp_path / "q.csv").write_text("stamp_s,x_m,y_m,qx,qy,qz,qw\n0,1,2,0,0,0.7071068,0.7071068\n"
                                    "1,oops,2,0,0,0,1\n2,3,4,0,0,0,1\n")
    t = recorder.read_csv(tmp_path / "q.csv")
    np.testing.assert_allclose(t.stamps_s, [0.0, 2.0])
    np.testing.assert_allclose(t.yaw_rad, [np.pi / 2, 0.0], atol=1e-6)
    assert t.covariance is None and np.all(t.position_m[:, 2] == 0.0)
    (tmp_path / "bad.csv").write_text("time,x\n1,2\n")
    with pytest.raises(EvaluationError, match="missing column"):
        recorder.read_csv(tmp_path / "bad.csv")


def test_bag_is_read_with_optional_topics(tmp_path):
    write_demo_bag(tmp_path / "d.bag")
    data = recorder.read_bag(tmp_path / "d.bag")
    assert len(data.truth) == 200 and len(data.estimate) == 100
    np.testing.assert_allclose(data.estimate.covariance[0, 0, 0], 0.04)
    assert len(data.gps.stamps_s) == 19                      # the NO_FIX fix is left out
    assert data.map_outline.projection == "utm" and len(data.map_outline.polylines) == 1
    with pytest.raises(EvaluationError, match="no topic 'odom/missing'"):
        recorder.read_bag(tmp_path / "d.bag", estimate_topic="odom/missing")
    with pytest.raises(EvaluationError, match="is sensor_msgs/NavSatFix, expected nav_msgs/Odometry"):
        recorder.read_bag(tmp_path / "d.bag", estimate_topic="gps/fix")
    with pytest.raises(EvaluationError, match="cannot open bag"):
        recorder.read_bag(tmp_path / "missing.bag")


def test_topic_names_resolve_with_or_without_namespace_and_slash():
    available = {"/ground_truth/odom": 0, "odometry/filtered": 0, "/car1/gps/fix": 0, "/car2/gps/fix": 0}
    assert recorder.resolve_topic(available, "ground_truth/odom") == "/ground_truth/odom"
    assert recorder.resolve_topic(available, "/odometry/filtered") == "odometry/filtered"
    assert recorder.resolve_topic(available, "car1/gps/fix") == "/car1/gps/fix"
    with pytest.raises(EvaluationError, match="ambiguous"):
        recorder.resolve_topic(available, "gps/fix")


def test_gps_fix_is_projected_like_the_map():
    pytest.importorskip("lanelet2")
    # 0.001 deg of latitude north of the origin is about 111.2 m north in UTM (grid convergence is small).
    fixes = recorder.GpsFixes(np.zeros(1), np.array([49.001]), np.array([8.4]), np.array([2.0]))
    xyz = recorder.project_to_map(fixes, "utm", (49.0, 8.4, 0.0))[0]
    assert xyz[1] == pytest.approx(111.2, abs=0.3) and abs(xyz[0]) < 2.0 and xyz[2] == pytest.approx(2.0)
    enu = recorder.project_to_map(fixes, "local_cartesian", (49.0, 8.4, 0.0))[0]
    assert enu[1] == pytest.approx(111.2, abs=0.3) and abs(enu[0]) < 1e-6
    # z is the altitude above the origin's in both projections.
    for projection in ("utm", "local_cartesian"):
        assert recorder.project_to_map(fixes, projection, (49.0, 8.4, 1.5))[0][2] == pytest.approx(0.5, abs=1e-3)


def test_evaluate_tool_prints_the_table_and_writes_the_plots(tmp_path):
    write_demo_bag(tmp_path / "d.bag", lateral_offset_m=0.25)
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, os.path.join(REPO, "scripts", "evaluate"), "--bag", str(tmp_path / "d.bag"),
                        "--out", str(out), "--csv", str(tmp_path / "csv")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    lateral = next(line for line in r.stdout.splitlines() if line.startswith("lateral"))
    assert float(lateral.split()[2]) == pytest.approx(0.25, abs=1e-3)      # RMSE column
    summary = json.loads((out / "summary.json").read_text())
    assert summary["errors"]["lateral"]["rmse"] == pytest.approx(0.25, abs=1e-6)
    # Stamped 10 ms after the truth pose it copies: at 5 m/s the estimate is 5 cm behind, which the
    # interpolation of the truth at the estimate's stamps must reveal.
    assert summary["errors"]["longitudinal"]["mean"] == pytest.approx(-0.05, abs=1e-6)
    for name in ("trajectory.png", "errors.png", "nees.png", "errors.csv"):
        assert (out / name).stat().st_size > 1000
    assert len(recorder.read_csv(tmp_path / "csv" / "estimate.csv")) == 100
    bad = subprocess.run([sys.executable, os.path.join(REPO, "scripts", "evaluate"), "--bag",
                          str(tmp_path / "d.bag"), "--truth-topic", "nope", "--out", str(out)],
                         capture_output=True, text=True)
    assert bad.returncode == 1 and "no topic 'nope'" in bad.stderr and "Traceback" not in bad.stderr
