#!/usr/bin/env python3
"""~save_time_offsets of the running localizer (test/ros/time_offsets_save.test)."""
import os
import unittest

import rospy
import rostest
import yaml
from std_srvs.srv import Trigger

NODE = "/dkff_localization"


class SaveTimeOffsets(unittest.TestCase):
    def setUp(self):
        rospy.wait_for_service(NODE + "/save_time_offsets", 20.0)
        self.save = rospy.ServiceProxy(NODE + "/save_time_offsets", Trigger)
        self.path = rospy.get_param(NODE + "/time_offsets_file")

    def tearDown(self):
        if os.path.exists(self.path):
            os.remove(self.path)

    def test_writes_the_seeds_file_and_returns_it(self):
        if os.path.exists(self.path):
            os.remove(self.path)
        res = self.save()
        self.assertTrue(res.success, res.message)
        self.assertTrue(res.message.startswith("saved to " + self.path + "\n"), res.message)
        with open(self.path) as f:
            text = f.read()
        self.assertEqual(res.message.split("\n", 1)[1], text)
        seeds = yaml.safe_load(text)["time_offset_seeds"]
        # Not initialized (no messages): the fixed offset, and time_offset + the prior mean 0 for gps.
        self.assertEqual(seeds, {"wheel_odometry": 0.03, "gps": -0.1})
        self.assertIn("estimated, stddev 0.05 s", text)
        # A second call writes the file again (it replaces it).
        os.remove(self.path)
        self.assertTrue(self.save().success)
        self.assertTrue(os.path.exists(self.path))


if __name__ == "__main__":
    rospy.init_node("time_offsets_save_check")
    rostest.rosrun("dkff_localization", "time_offsets_save", SaveTimeOffsets)
