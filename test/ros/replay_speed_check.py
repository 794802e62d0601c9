#!/usr/bin/env python3
"""The node at `rosbag play -r ~play_rate` against dkff_replay on the same bag (jackal_bag_speed.test).

dkff_replay runs the node's LocalizerCore on the bag's messages in record order, so its estimate is the one
the node computes when every message arrives in time. The node's last odometry/filtered must be within
~tolerance [m] of the replay's estimate interpolated at the same stamp, with no message dropped on the way
(~local_filters dropped_queue: header.seq gaps) or by the filter (dropped_late).
~bag: relative to the package's real directory; absent -> skipped. ~configs: the replay's --config files.
~play_queue: rosbag play --queue (a publisher drops its oldest message for a subscriber that reads too slowly).
"""
import bisect
import csv
import math
import os
import subprocess
import sys
import tempfile
import time
import unittest

import rosbag
import rospkg
import rospy
import rostest
from dkff_localization.msg import LocalFilterStatusArray
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock

NODE = "dkff_localization"


def interpolate(rows, t_s):
    """(x, y, z) of the replay's CSV rows [(stamp, x, y, z)] at t_s."""
    stamps = [r[0] for r in rows]
    i = min(max(bisect.bisect_left(stamps, t_s), 1), len(rows) - 1)
    (t0, *a), (t1, *b) = rows[i - 1], rows[i]
    w = min(max((t_s - t0) / (t1 - t0), 0.0), 1.0) if t1 > t0 else 0.0
    return [u + w * (v - u) for u, v in zip(a, b)]


class ReplaySpeedCheck(unittest.TestCase):
    def test_same_estimate_as_the_replay(self):
        package = os.path.realpath(rospkg.RosPack().get_path("dkff_localization"))
        bag = os.path.normpath(os.path.join(package, rospy.get_param("~bag")))
        if not os.path.exists(bag):
            message = "SKIPPED: %s is absent (the real data lives in ../shared next to the repository)" % bag
            print(message)
            self.skipTest(message)
        outputs, status = [], []
        sub = rospy.Subscriber("odometry/filtered", Odometry, outputs.append, queue_size=100000)
        rospy.Subscriber(NODE + "/local_filters", LocalFilterStatusArray, status.append, queue_size=100)

        with tempfile.TemporaryDirectory() as tmp:
            estimate_csv = os.path.join(tmp, "replay.csv")
            cmd = ["rosrun", "dkff_localization", "dkff_replay"]
            for c in rospy.get_param("~configs"):
                cmd += ["--config", c]
            subprocess.run(cmd + ["--csv", estimate_csv, bag], check=True, timeout=120)
            with open(estimate_csv) as f:
                replay = [tuple(float(r[k]) for k in ("stamp_s", "x_m", "y_m", "z_m")) for r in csv.DictReader(f)]
        self.assertGreater(len(replay), 10, "dkff_replay wrote no estimate")

        deadline = time.time() + 30.0
        while sub.get_num_connections() == 0 and time.time() < deadline:
            time.sleep(0.1)
        self.assertGreater(sub.get_num_connections(), 0, "the localizer did not come up")
        rate = str(rospy.get_param("~play_rate"))
        queue = str(rospy.get_param("~play_queue", 100))  # rosbag play's publisher queue (its default: 100)
        subprocess.run(["rosbag", "play", "--clock", "-q", "-d", "1", "-r", rate, "--queue", queue, bag], check=True,
                       timeout=600)
        time.sleep(2.0)  # the node works off its queues
        with rosbag.Bag(bag) as b:
            t_end = b.get_end_time()
        final = [m for m in outputs if m.header.stamp.to_sec() <= t_end + 1e-6]
        self.assertTrue(final, "no odometry/filtered output")
        # A tick past the status period: ~local_filters with the counts of the whole bag.
        clock = rospy.Publisher("/clock", Clock, queue_size=10)
        n = len(status)
        for k in range(50):
            clock.publish(Clock(rospy.Time.from_sec(t_end + 1.0 + 0.1 * k)))
            time.sleep(0.1)
            if len(status) > n and status[-1].header.stamp.to_sec() > t_end:
                break
        self.assertTrue(status and status[-1].header.stamp.to_sec() > t_end, "no final ~local_filters")

        last = final[-1]
        p = last.pose.pose.position
        ref = interpolate(replay, last.header.stamp.to_sec())
        diff = math.sqrt((p.x - ref[0]) ** 2 + (p.y - ref[1]) ** 2 + (p.z - ref[2]) ** 2)
        counts = {f.name: (f.used, f.dropped_queue, f.dropped_late, f.rejected_invalid) for f in status[-1].filters}
        report = ("-r %s: final (%.3f, %.3f, %.3f) at %.3f s, replay (%.3f, %.3f, %.3f): %.4f m; per input (used, "
                  "dropped_queue, dropped_late, rejected_invalid): %s"
                  % (rate, p.x, p.y, p.z, last.header.stamp.to_sec(), ref[0], ref[1], ref[2], diff, counts))
        print(report)
        rospy.loginfo(report)
        for name, (_, queue, late, _) in counts.items():
            self.assertEqual(queue, 0, "%s: messages lost before the node: %s" % (name, report))
            self.assertEqual(late, 0, "%s: measurements dropped as late: %s" % (name, report))
        self.assertLess(diff, rospy.get_param("~tolerance"), report)


if __name__ == "__main__":
    rospy.init_node("replay_speed_check")
    rostest.rosrun("dkff_localization", "replay_speed_check", ReplaySpeedCheck, sys.argv)
