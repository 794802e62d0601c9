#!/usr/bin/env python3
"""Bad parameter values stop the localizer at startup with a message naming the key: the standalone node exits
non-zero, the nodelet logs it at FATAL level (it cannot exit its manager)."""
import subprocess
import sys
import time
import unittest

import rospy
import rostest
from catkin.find_in_workspaces import find_in_workspaces

GOOD_INPUTS = [{"name": "gps", "type": "gps", "topic": "gps/fix"},
               {"name": "odom", "type": "odometry", "topic": "wheel/odom"}]

# (parameters of the node's namespace, text the error must contain)
CASES = [
    ({"frequency": -5.0, "inputs": GOOD_INPUTS}, "~frequency: must be in [0.1, 1000]"),
    ({"frequency": 30.0}, "~inputs: required list of inputs is missing"),
    ({"inputs": [dict(GOOD_INPUTS[0], gate_probability=1.5), GOOD_INPUTS[1]]}, "~inputs[0].gate_probability"),
    ({"inputs": [GOOD_INPUTS[0], dict(GOOD_INPUTS[1], name="gps")]}, "~inputs[1].name: duplicate input name"),
    ({"inputs": [GOOD_INPUTS[0], {"name": "c", "type": "camera_lines", "topic": "l"}]},
     "~inputs[1].camera_info_topic"),
    ({"inputs": [GOOD_INPUTS[0], {"name": "s", "type": "sonar", "topic": "s"}]}, "~inputs[1].type: must be one of"),
    ({"motion": {"wheelbase": 0.0}, "inputs": GOOD_INPUTS}, "~motion.wheelbase: must be > 0"),
    ({"map": {"source": "service", "region_radius": 50.0, "refresh_distance": 80.0}, "inputs": GOOD_INPUTS},
     "~map.refresh_distance"),
]


def executable(package, name):
    """Path of a package's executable in the workspace's libexec dir (where rosrun finds it)."""
    found = find_in_workspaces(["libexec"], project=package, path=name, first_match_only=True)
    if not found:
        raise RuntimeError("%s/%s not found in the workspaces" % (package, name))
    return found[0]


def run(args, timeout_s):
    """Runs a command; returns (exit code or None when it was still running, combined output)."""
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        out, _ = proc.communicate(timeout=timeout_s)
        return proc.returncode, out
    except subprocess.TimeoutExpired:
        proc.terminate()  # a process this test started
        out, _ = proc.communicate(timeout=10)
        return None, out


class BadParameters(unittest.TestCase):
    def test_node_exits_naming_the_key(self):
        for i, (params, text) in enumerate(CASES):
            name = "bad_node_%d" % i
            rospy.set_param("/" + name, params)
            code, out = run([executable("dkff_localization", "dkff_localization_node"), "__name:=" + name], 30.0)
            self.assertIsNotNone(code, "%s: the node kept running with bad parameters:\n%s" % (text, out))
            self.assertNotEqual(code, 0, "%s: exit code 0" % text)
            self.assertIn(text, out, "the message does not name the key:\n" + out)

    def test_nodelet_logs_fatal_naming_the_key(self):
        params, text = CASES[0]
        rospy.set_param("/bad_nodelet", params)
        start = time.time()
        code, out = run([executable("nodelet", "nodelet"), "standalone", "dkff_localization/LocalizationNodelet",
                         "__name:=bad_nodelet"], 8.0)
        self.assertIn("FATAL", out, out)
        self.assertIn(text, out, out)
        self.assertIsNone(code, "the nodelet process should stay up (it cannot exit a manager); ran %.1f s"
                          % (time.time() - start))


if __name__ == "__main__":
    rospy.init_node("bad_parameters_check")
    rostest.rosrun("dkff_localization", "bad_parameters", BadParameters, sys.argv)
