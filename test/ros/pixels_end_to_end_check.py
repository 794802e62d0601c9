#!/usr/bin/env python3
"""rostest (test/ros/pixels_end_to_end.test): rendered images -> lane-marking detector -> localizer. Waits for
the drive to end, then asserts for the localizer on detected lines: lateral RMSE <= 0.15 m and a mean
position NEES per degree of freedom <= 3 after the lead-in, and that its camera filter fused at least
MIN_USED_FRACTION of the detected lines (GPS alone stays within the RMSE bound on this drive, so the bound
says little unless the lines are in the estimate). Prints the same figures for the localizer on the
simulator's ideal lines. The detector must have taken the camera's height and pitch from TF (the simulator's
mount), not from its parameters, which the test launch file sets wrong."""
import os
import sys
import time
import unittest

import numpy as np
import rospy
import rostest
import yaml
from diagnostic_msgs.msg import DiagnosticArray

from dkff_localization.evaluation.metrics import evaluate_trajectories
from dkff_localization.msg import ImageLineArray, LocalFilterStatusArray

from full_stack_check import Recorder, rmse

PKG = "dkff_localization"
LEAD_IN_S = 8.0
LATERAL_MAX_M = 0.15
NEES_PER_DOF_MAX = 3.0
START_TIME_S = 1000.0
MIN_USED_FRACTION = 0.4


class PixelsEndToEndTest(unittest.TestCase):
    def test_detected_lines_localize(self):
        duration_s = float(rospy.get_param("~duration_s", 25.0))
        truth = Recorder("ground_truth/odom")
        recs = {"detected": Recorder("odometry/filtered"), "perfect": Recorder("perfect/odometry/filtered")}
        lines = [0, 0]   # messages, lines
        used = {}

        def on_lines(msg):
            lines[0] += 1
            lines[1] += len(msg.lines)

        def on_status(msg):
            for f in msg.filters:
                if f.type == "camera_lines":
                    used[f.name] = max(used.get(f.name, 0), f.used)
        mount = {}

        def on_diagnostics(msg):
            for st in msg.status:
                if "lane marking detector" in st.name:
                    mount.update({kv.key: kv.value for kv in st.values})
        rospy.Subscriber("/diagnostics", DiagnosticArray, on_diagnostics, queue_size=20)
        rospy.Subscriber("camera/detected_lines", ImageLineArray, on_lines, queue_size=20)
        rospy.Subscriber("dkff_localization/local_filters", LocalFilterStatusArray, on_status, queue_size=20)
        end_s = START_TIME_S + duration_s - 0.5
        wall_end = time.monotonic() + 170.0
        while not rospy.is_shutdown() and time.monotonic() < wall_end:
            last = truth.last_stamp()
            if last is not None and last >= end_s:
                break
            time.sleep(0.2)
        self.assertIsNotNone(truth.last_stamp(), "no ground_truth/odom: the simulator did not run")
        self.assertGreaterEqual(truth.last_stamp(), end_s, "the drive did not finish within 170 s wall time")
        time.sleep(1.0)
        print(f"pixels_end_to_end: {lines[0]} detection messages, {lines[1]} lines; camera filter updates {used}")
        self.assertGreater(lines[0], 10, "the detector published (almost) nothing")
        config = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config", "simulator.yaml")
        with open(config) as f:
            cam_mount = yaml.safe_load(f)["sensors"]["camera"]["mount"]
        print(f"pixels_end_to_end: detector camera mount {mount.get('camera mount from')}: height "
              f"{mount.get('camera height [m]')} m, pitch {mount.get('camera pitch [rad]')} rad")
        self.assertTrue(mount.get("camera mount from", "").startswith("TF"), f"detector diagnostics {mount}")
        self.assertAlmostEqual(float(mount["camera height [m]"]), cam_mount["xyz"][2], delta=1e-3)
        self.assertAlmostEqual(float(mount["camera pitch [rad]"]), cam_mount["rpy"][1], delta=1e-3)
        fused = used.get("detected_lane_lines", 0)
        self.assertGreaterEqual(fused, MIN_USED_FRACTION * lines[1],
                                f"the localizer fused {fused} of {lines[1]} detected lines")
        figures = {}
        for name, rec in recs.items():
            est = rec.trajectory()
            self.assertIsNotNone(est, f"{name}: no estimate")
            e = evaluate_trajectories(est, truth.trajectory()).since(LEAD_IN_S)
            self.assertGreater(len(e.stamps_s), 50, f"{name}: too few estimates after the lead-in")
            nees = float(np.nanmean(e.position_nees)) / e.position_nees_dof
            figures[name] = (rmse(e.lateral_m), rmse(e.longitudinal_m), nees)
            print(f"pixels_end_to_end {name} lines: lateral RMSE {figures[name][0]:.3f} m, longitudinal RMSE "
                  f"{figures[name][1]:.3f} m, position NEES / dof {nees:.2f}")
        self.assertLess(figures["detected"][0], LATERAL_MAX_M)
        self.assertLess(figures["detected"][2], NEES_PER_DOF_MAX)


if __name__ == "__main__":
    rospy.init_node("pixels_end_to_end_check")
    rostest.rosrun(PKG, "pixels_end_to_end", PixelsEndToEndTest, sys.argv)
