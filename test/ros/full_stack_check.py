#!/usr/bin/env python3
"""rostest (test/ros/full_stack.test): the whole stack on a seeded simulated drive of the demo town. Collects
ground_truth/odom and the estimates of three localizers on the same messages until the drive ends:
odometry/filtered (every input, config/full_sensor_suite.yaml), lines/odometry/filtered (GPS, odometry, IMU,
steering, lane lines) and no_lines/odometry/filtered (the same without the lane lines). Asserts their lateral
and longitudinal RMSE, that no input of the full localizer is excluded by fault detection for more than 25 %
of the drive, and that without the lane lines the lateral error is worse.

Bounds, from the noise settings of config/simulator.yaml (camera fx = 1000 px, GPS 0.5 m per axis):
- Lateral with lane lines: a lane line at depth d moves by fx * dy / d pixels when the camera moves sideways
  by dy, so one line with sigma_rho = 2 px at d = 10 m measures the lateral position to 2 px * 10 m / 1000 px
  = 0.02 m, and a frame holds several. The lateral error is then limited by the motion model between frames,
  not by the lines: bound 0.10 m = 5 x 0.02 m, for the full and the lines localizer.
- Longitudinal, full: lane lines run along the road and say nothing about it. The lidar measures landmarks
  with 0.1 m per axis, about 4 in range per frame: 0.1 m / sqrt(4) = 0.05 m per frame; the camera points
  (2 px at ~30 m: 0.06 m across the ray) add little along the road: bound 0.15 m = 3 x 0.05 m.
- Longitudinal, lines: GPS (0.5 m at 10 Hz) and the wheel speed (0.05 m/s at 50 Hz) only. Averaging the
  fixes over the ~2.5 s in which the integrated speed noise stays below a fix's noise gives
  0.5 m / sqrt(25) = 0.1 m; measured 0.07-0.2 m over seeds 1-5 with a position NEES of 4.5-23 (the lines
  make the longitudinal estimate overconfident, docs/SIMULATOR.md), so only the GPS noise itself is asserted:
  bound 0.5 m.
- Without lane lines the lateral position rests on GPS and odometry alike: worse than with the lines by more
  than a factor 2 (0.1 m against 0.02 m above), and below the GPS noise of 0.5 m.
The statistics start LEAD_IN_S after each localizer's first estimate (initial convergence from the GPS start,
~0.5 m; the lines wait until the heading stddev is below max_yaw_stddev). The live stack fuses in arrival
order, so runs differ a little; the measured values (docs/SIMULATOR.md) are far below the bounds.
"""
import sys
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from nav_msgs.msg import Odometry

from dkff_localization.evaluation.metrics import evaluate_trajectories
from dkff_localization.evaluation.trajectory import Trajectory, yaw_from_quaternion
from dkff_localization.msg import LocalFilterStatusArray

PKG = "dkff_localization"
LEAD_IN_S = 5.0
LATERAL_MAX_M = 0.10           # full and lines
FULL_LONGITUDINAL_MAX_M = 0.15
LINES_LONGITUDINAL_MAX_M = 0.5
NO_LINES_LATERAL_MAX_M = 0.5
NO_LINES_FACTOR = 2.0          # no_lines lateral RMSE > this x lines lateral RMSE
# A consistent input is excluded only briefly (a false association, exclusion_time 2 s); before the
# consistency fixes road_height was excluded for most of the drive.
MAX_EXCLUDED_FRACTION = 0.25   # seed 5 measured 0.091 (camera_landmarks), seed 3 0.0
START_TIME_S = 1000.0      # config/simulator.yaml start_time_s: the drive's t = 0


class Recorder:
    def __init__(self, topic):
        self.rows, self.covs = [], []
        self.lock = threading.Lock()
        self.sub = rospy.Subscriber(topic, Odometry, self.callback, queue_size=200)

    def callback(self, msg):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        with self.lock:
            self.rows.append((msg.header.stamp.to_sec(), p.x, p.y, p.z, yaw_from_quaternion(q.x, q.y, q.z, q.w)))
            self.covs.append(np.array(msg.pose.covariance, dtype=float).reshape(6, 6))

    def trajectory(self):
        with self.lock:
            if not self.rows:
                return None
            a = np.array(self.rows)
            return Trajectory.from_arrays(a[:, 0], a[:, 1:4], a[:, 4], np.array(self.covs))

    def last_stamp(self):
        with self.lock:
            return self.rows[-1][0] if self.rows else None


def rmse(values):
    return float(np.sqrt(np.mean(np.square(values))))


class FullStackTest(unittest.TestCase):
    def test_rmse_with_and_without_lane_lines(self):
        duration_s = float(rospy.get_param("~duration_s", 36.0))
        truth = Recorder("ground_truth/odom")
        recorders = {"full": Recorder("odometry/filtered"), "lines": Recorder("lines/odometry/filtered"),
                     "no_lines": Recorder("no_lines/odometry/filtered")}
        excluded_samples = {}  # input name -> [samples excluded, samples]

        def on_status(msg):
            for f in msg.filters:
                n = excluded_samples.setdefault(f.name, [0, 0])
                n[0] += int(f.excluded)
                n[1] += 1
        rospy.Subscriber("dkff_localization/local_filters", LocalFilterStatusArray, on_status, queue_size=50)
        # The drive ends at START_TIME_S + duration_s of simulated time; wall-clock guard for a stalled stack.
        end_s = START_TIME_S + duration_s - 0.5
        wall_end = time.monotonic() + 120.0
        while not rospy.is_shutdown() and time.monotonic() < wall_end:
            last = truth.last_stamp()
            if last is not None and last >= end_s:
                break
            time.sleep(0.2)
        self.assertIsNotNone(truth.last_stamp(), "no ground_truth/odom: the simulator did not run")
        self.assertGreaterEqual(truth.last_stamp(), end_s, "the drive did not finish within 120 s wall time")
        time.sleep(0.5)  # the last estimates

        rmse_m = {}
        for name, rec in recorders.items():
            est = rec.trajectory()
            self.assertIsNotNone(est, f"{name}: no estimate was published")
            errors = evaluate_trajectories(est, truth.trajectory()).since(LEAD_IN_S)
            self.assertGreater(len(errors.stamps_s), 100, f"{name}: too few estimates after the lead-in")
            rmse_m[name] = (rmse(errors.lateral_m), rmse(errors.longitudinal_m))
            print(f"full_stack {name}: lateral RMSE {rmse_m[name][0]:.3f} m, longitudinal RMSE "
                  f"{rmse_m[name][1]:.3f} m ({len(errors.stamps_s)} estimates over "
                  f"{errors.stamps_s[-1] - errors.stamps_s[0]:.1f} s)")
        self.assertTrue(excluded_samples, "no dkff_localization/local_filters status")
        fractions = {name: n[0] / n[1] for name, n in excluded_samples.items()}
        print("full_stack full: fraction of the drive excluded by fault detection: "
              + ", ".join(f"{name} {x:.3f}" for name, x in fractions.items()))
        often = {name: x for name, x in fractions.items() if x > MAX_EXCLUDED_FRACTION}
        self.assertEqual(often, {}, f"inputs excluded by fault detection for more than "
                                    f"{MAX_EXCLUDED_FRACTION:.0%} of the drive: {often}")
        for name in ("full", "lines"):
            self.assertLess(rmse_m[name][0], LATERAL_MAX_M, f"{name}: lateral RMSE {rmse_m[name][0]:.3f} m")
        self.assertLess(rmse_m["full"][1], FULL_LONGITUDINAL_MAX_M,
                        f"full: longitudinal RMSE {rmse_m['full'][1]:.3f} m")
        self.assertLess(rmse_m["lines"][1], LINES_LONGITUDINAL_MAX_M,
                        f"lines: longitudinal RMSE {rmse_m['lines'][1]:.3f} m")
        lat_lines, lat_no_lines = rmse_m["lines"][0], rmse_m["no_lines"][0]
        self.assertLess(lat_no_lines, NO_LINES_LATERAL_MAX_M, f"no_lines: lateral RMSE {lat_no_lines:.3f} m")
        self.assertGreater(lat_no_lines, NO_LINES_FACTOR * lat_lines,
                           f"without lane lines the lateral RMSE ({lat_no_lines:.3f} m) should be worse than "
                           f"{NO_LINES_FACTOR} x the one with them ({lat_lines:.3f} m)")


if __name__ == "__main__":
    rospy.init_node("full_stack_check")
    rostest.rosrun(PKG, "full_stack", FullStackTest, sys.argv)
