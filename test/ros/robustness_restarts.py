#!/usr/bin/env python3
"""Restarts around the running localizer (issue 7): the map server starting after the localizer and then
restarting, and the clock jumping back when the drive starts over (a bag loop: a second simulator run from the
same start time). The simulator publishes at the root namespace; this test starts the map server and the
second simulator itself."""
import time
import unittest

import rospkg
import rospy
import rostest

from robustness_common import Monitor, node_alive, rosrun, stop, wait_for

MAP_FILE = rospkg.RosPack().get_path("dkff_localization") + "/maps/demo_town.osm"
MAP_ARGS = ["_map_file:=" + MAP_FILE, "_origin_latitude:=49.02", "_origin_longitude:=8.43"]
MAP_INPUTS = ("camera_lane_lines", "camera_landmarks", "lidar_landmarks")


class Restarts(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("robustness_restarts")
        cls.monitor = Monitor()
        cls.processes = []
        ok = wait_for(lambda: (cls.monitor.error() or (99.0,))[0] < 2.0, 240.0, 0.5)
        assert ok, "the localizer did not converge without a map: %s" % (cls.monitor.error(),)

    @classmethod
    def tearDownClass(cls):
        for p in cls.processes:
            stop(p)

    def start(self, *args):
        p = rosrun(*args)
        self.processes.append(p)
        return p

    def check_harmless(self, label, bound_m=1.5):
        self.assertEqual(self.monitor.non_finite, [], "%s: non-finite numbers in odometry/filtered" % label)
        self.assertTrue(node_alive(), "%s: the localizer died" % label)
        n = self.monitor.odometry_count()
        self.assertTrue(wait_for(lambda: self.monitor.odometry_count() > n + 5, 20.0), "%s: no output" % label)
        e = wait_for(self.monitor.error, 10.0)
        self.assertIsNotNone(e, label)
        self.assertLess(e[0], max(bound_m, 4.0 * e[1]), "%s: off by %.2f m (stddev %.2f m)" % (label, *e[:2]))

    def used(self):
        return {n: self.monitor.counters(n)["used"] for n in MAP_INPUTS}

    def test_1_map_server_after_the_localizer_then_restarting(self):
        self.assertEqual(set(self.used().values()), {0}, "map-based inputs used without a map")
        self.check_harmless("no map yet", bound_m=3.0)
        server = self.start("map_server", *MAP_ARGS)
        before = self.used()
        ok = wait_for(lambda: all(self.used()[n] > before[n] + 10 for n in MAP_INPUTS), 90.0, 0.2)
        self.assertTrue(ok, "map-based inputs not used after the map server started: %s" % self.used())
        self.check_harmless("map server started late")

        stop(server, 20.0)
        t0 = time.time()
        before = self.used()
        self.assertTrue(wait_for(lambda: all(self.used()[n] > before[n] + 10 for n in MAP_INPUTS), 60.0, 0.2),
                        "the map was lost with its server")
        self.check_harmless("map server stopped")
        self.start("map_server", *MAP_ARGS)
        time.sleep(5.0)
        before = self.used()
        self.assertTrue(wait_for(lambda: all(self.used()[n] > before[n] + 10 for n in MAP_INPUTS), 60.0, 0.2))
        self.assertEqual(self.monitor.warnings_since(t0, "reset"), [], "the same map again reset the filter")
        self.check_harmless("map server restarted")

    def test_2_time_jump_backwards_resets(self):
        # Wait for the first drive to end (its simulator leaves the graph), then drive again from the same start
        # time.
        self.assertTrue(wait_for(lambda: not node_alive("/simulator"), 300.0, 0.5), "the first simulation did not end")
        end_s = rospy.get_time()
        t0 = time.time()
        self.monitor.clear_truth()
        self.start("simulator", "__name:=simulator_loop", "_duration:=60", "_rate_factor:=2.0")
        self.assertTrue(wait_for(lambda: 0.0 < rospy.get_time() < end_s - 1.0, 60.0), "no second drive")
        self.monitor.clear_truth()
        self.assertTrue(wait_for(lambda: self.monitor.warnings_since(t0, "time jumped back"), 30.0),
                        "no reset on the clock jump")
        self.assertEqual(self.monitor.non_finite, [])

        def converged_again():
            _, odom = self.monitor.last_odometry()
            e = self.monitor.error()
            return odom is not None and odom.header.stamp.to_sec() < end_s and e is not None and e[0] < 1.0
        self.assertTrue(wait_for(converged_again, 180.0, 0.5),
                        "not re-initialized after the jump: %s" % (self.monitor.error(),))
        self.check_harmless("after the bag loop")


if __name__ == "__main__":
    rostest.rosrun("dkff_localization", "robustness_restarts", Restarts)
