#!/usr/bin/env python3
"""Parameters of the wrong type (issue 7): the standalone node must stop at start with exit code 1 and a
message naming the key; the nodelet (which cannot exit its manager) must say so at FATAL level naming the key
and leave the manager running."""
import subprocess
import time
import unittest

import rosgraph
import rosparam
import rospkg
import rospy
import rostest
from rosgraph_msgs.msg import Log

from robustness_common import node_alive, rosrun, stop, wait_for

CONFIG = rospkg.RosPack().get_path("dkff_localization") + "/config/"

# (key path under the node's namespace, wrong value, text the error must contain)
CASES = [
    ("frequency", "fast", "~frequency"),
    ("model", 3, "~model"),
    ("publish_tf", "yes", "~publish_tf"),
    ("out_of_order_window", [0.5], "~out_of_order_window"),
    ("motion/wheelbase", "long", "~motion.wheelbase"),
    ("initialization/pose", "origin", "~initialization.pose"),
    ("initialization/mode", 1.5, "~initialization.mode"),
    ("map/region_radius", {"r": 1}, "~map.region_radius"),
    ("inputs", "gps", "~inputs"),
    ("inputs/0/gate_probability", "high", "~inputs[0].gate_probability"),
    ("inputs/1/use_speed", "true", "~inputs[1].use_speed"),
    ("inputs/0/queue_size", 2.5, "~inputs[0].queue_size"),
]


def load_params(ns, key, value):
    for f in ("default.yaml", "gps_odom_imu.yaml"):
        for params, sub_ns in rosparam.load_file(CONFIG + f, default_namespace=ns):
            rosparam.upload_params(sub_ns, params)
    if key.startswith("inputs/") and key.count("/") == 2:   # inside a list: edit the list itself
        _, index, field = key.split("/")
        inputs = rospy.get_param(ns + "/inputs")
        inputs[int(index)][field] = value
        rospy.set_param(ns + "/inputs", inputs)
    else:
        rospy.set_param(ns + "/" + key, value)


class Parameters(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("robustness_parameters")
        cls.fatal = []
        rospy.Subscriber("/rosout", Log, lambda m: cls.fatal.append(m.msg) if m.level >= Log.ERROR else None,
                         queue_size=100)

    def test_node_stops_naming_the_key(self):
        for i, (key, value, expected) in enumerate(CASES):
            ns = "/bad_node_%d" % i
            load_params(ns, key, value)
            p = rosrun("dkff_localization_node", "__name:=" + ns[1:])
            try:
                out, _ = p.communicate(timeout=60)
            except subprocess.TimeoutExpired:
                p.kill()
                self.fail("node with a wrong %s did not stop" % key)
            self.assertEqual(p.returncode, 1, "%s = %r: exit code %s\n%s" % (key, value, p.returncode, out))
            self.assertIn(expected, out, "%s = %r: the message does not name the key:\n%s" % (key, value, out))
            rosparam.delete_param(ns)

    def test_nodelet_says_why_and_the_manager_survives(self):
        manager = rosrun("rosrun", "nodelet", "nodelet", "manager", "__name:=param_manager")
        try:
            self.assertTrue(wait_for(lambda: node_alive("/param_manager"), 30.0))
            load_params("/bad_nodelet", "inputs/0/gate_probability", "high")
            loader = rosrun("rosrun", "nodelet", "nodelet", "load", "dkff_localization/LocalizationNodelet",
                            "param_manager", "__name:=bad_nodelet")
            ok = wait_for(lambda: any("~inputs[0].gate_probability" in m for m in self.fatal), 60.0)
            self.assertTrue(ok, "no FATAL naming the key: %s" % self.fatal)
            time.sleep(1.0)
            self.assertIsNone(manager.poll(), "the manager died")
            self.assertTrue(node_alive("/param_manager"))
            self.assertTrue(rosgraph.Master("/x").lookupNode("/param_manager"))
            stop(loader, 20.0)
        finally:
            stop(manager, 20.0)


if __name__ == "__main__":
    rostest.rosrun("dkff_localization", "robustness_parameters", Parameters)
