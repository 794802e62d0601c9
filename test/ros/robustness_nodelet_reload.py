#!/usr/bin/env python3
"""The localizer nodelet unloaded and loaded again in the same manager (issue 7), twice, with
`rosrun nodelet nodelet load/unload`: it must come back, re-initialize, converge, and the manager must survive
(same process, still serving). Its parameters stay on the parameter server between the loads."""
import subprocess
import unittest

import rospy
import rostest

from robustness_common import Monitor, node_alive, node_pid, rosrun, stop, wait_for

MANAGER = "dkff_localization_manager"
NODELET = "dkff_localization"


class NodeletReload(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("robustness_nodelet_reload")
        cls.monitor = Monitor()
        cls.loader = None
        assert wait_for(lambda: node_alive("/" + MANAGER), 60.0), "no nodelet manager"
        cls.manager_pid = node_pid("/" + MANAGER)

    @classmethod
    def tearDownClass(cls):
        if cls.loader is not None:
            stop(cls.loader)

    def load(self):
        self.__class__.loader = rosrun("rosrun", "nodelet", "nodelet", "load", "dkff_localization/LocalizationNodelet",
                                       MANAGER, "__name:=" + NODELET)

    def converged(self, timeout_s):
        return wait_for(lambda: (self.monitor.error() or (99.0,))[0] < 1.0, timeout_s, 0.5)

    def test_unload_and_reload(self):
        self.load()
        self.assertTrue(self.converged(240.0), "first load did not converge: %s" % (self.monitor.error(),))
        for cycle in range(2):
            unload = rosrun("rosrun", "nodelet", "nodelet", "unload", "/" + NODELET, MANAGER)
            out, _ = unload.communicate(timeout=60)
            self.assertEqual(unload.returncode, 0, "unload failed: %s" % out)
            try:  # the loader of the unloaded nodelet has nothing left to do
                self.loader.wait(30)
            except subprocess.TimeoutExpired:
                stop(self.loader)
            n = self.monitor.odometry_count()
            rospy.sleep(2.0)
            self.assertLessEqual(self.monitor.odometry_count(), n + 1, "still publishing after the unload")
            self.assertEqual(node_pid("/" + MANAGER), self.manager_pid, "the manager restarted")

            self.load()
            n = self.monitor.odometry_count()
            self.assertTrue(wait_for(lambda: self.monitor.odometry_count() > n + 10, 120.0),
                            "cycle %d: no output after the reload" % cycle)
            self.assertTrue(self.converged(180.0), "cycle %d: no convergence after the reload: %s" % (
                cycle, self.monitor.error()))
            self.assertEqual(self.monitor.non_finite, [])
            self.assertEqual(node_pid("/" + MANAGER), self.manager_pid, "the manager restarted")


if __name__ == "__main__":
    rostest.rosrun("dkff_localization", "robustness_nodelet_reload", NodeletReload)
