#!/usr/bin/env python3
"""Bag checker run against both the standalone node and the nodelet: plays a bag with `rosbag play --clock`,
checks that odometry/filtered comes at the configured rate in sim time and that the final position is within
a tolerance of a reference.

~bag: the bag (relative = to the package's real directory), or "synthetic" to write a bag of a known drive
(test/ros/synthetic_bag.py) whose truth is the reference. ~expected: [x, y, z] reference for a real bag;
~tolerance_xy, ~tolerance_z [m]; ~rate [Hz] expected output rate; ~play_rate: rosbag play -r.
A real bag that is absent (no ../shared next to the repository) skips the test with a message.
"""
import math
import os
import subprocess
import sys
import tempfile
import time
import unittest

from dkff_localization import paths
import rospy
import rostest
from nav_msgs.msg import Odometry

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import synthetic_bag  # noqa: E402


class BagChecker(unittest.TestCase):
    def setUp(self):
        self.odometry = []
        self.sub = rospy.Subscriber("odometry/filtered", Odometry, self.odometry.append, queue_size=1000)

    def test_bag(self):
        bag = rospy.get_param("~bag")
        tmp = None
        if bag == "synthetic":
            tmp = tempfile.TemporaryDirectory()
            bag = os.path.join(tmp.name, "synthetic.bag")
            expected = synthetic_bag.write(bag)
        else:
            package = paths.source_root()  # the repository, also through a folder of links
            bag = os.path.normpath(os.path.join(package, bag))
            if not os.path.exists(bag):
                message = ("SKIPPED: %s is absent (the real data lives in ../shared next to the repository); "
                           "the real-bag check did not run" % bag)
                print(message)
                rospy.logwarn(message)
                self.skipTest(message)
            expected = rospy.get_param("~expected")
        play_rate = str(rospy.get_param("~play_rate", 2.0))
        # The localizer must be up before the first message: wait for its subscription.
        self.assertTrue(self._wait_for_localizer(20.0), "the localizer did not come up")
        subprocess.run(["rosbag", "play", "--clock", "-q", "-d", "1", "-r", play_rate, bag], check=True, timeout=600)
        time.sleep(1.5)  # let the last outputs arrive
        self.sub.unregister()
        if tmp:
            tmp.cleanup()

        self.assertGreater(len(self.odometry), 10, "no odometry/filtered output")
        stamps = [m.header.stamp.to_sec() for m in self.odometry]
        span = stamps[-1] - stamps[0]
        rate = (len(stamps) - 1) / span
        expected_rate = rospy.get_param("~rate")
        last = self.odometry[-1].pose.pose.position
        dxy = math.hypot(last.x - expected[0], last.y - expected[1])
        dz = last.z - expected[2]
        report = ("final position (%.3f, %.3f, %.3f) vs reference (%.3f, %.3f, %.3f): horizontal difference "
                  "%.3f m, vertical %.3f m; output rate %.2f Hz (sim time) over %.1f s"
                  % (last.x, last.y, last.z, expected[0], expected[1], expected[2], dxy, dz, rate, span))
        print(report)
        rospy.loginfo(report)
        for m in self.odometry:
            p = m.pose.pose.position
            self.assertTrue(all(math.isfinite(v) for v in (p.x, p.y, p.z)), "non-finite output")
        self.assertLess(abs(rate - expected_rate), 0.1 * expected_rate, report)
        self.assertLess(dxy, rospy.get_param("~tolerance_xy"), report)
        self.assertLess(abs(dz), rospy.get_param("~tolerance_z"), report)

    def _wait_for_localizer(self, timeout_s):
        deadline = time.time() + timeout_s
        while time.time() < deadline:
            if self.sub.get_num_connections() > 0:
                return True
            time.sleep(0.1)
        return False


if __name__ == "__main__":
    rospy.init_node("bag_checker")
    rostest.rosrun("dkff_localization", "bag_checker", BagChecker, sys.argv)
