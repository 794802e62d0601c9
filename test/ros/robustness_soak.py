#!/usr/bin/env python3
"""Short soak (issue 7, the bounded version of scripts/soak_test): a few simulated minutes, accelerated, with
the node's RSS and CPU per measurement sampled from /proc; memory must stay within a bound and neither the CPU
per measurement nor the fusion lag may creep, and the estimate must stay within 1.5 m and its own 3-sigma bound."""
import time
import unittest

import rospy
import rostest
from dkff_localization.robustness import soak


class Soak(unittest.TestCase):
    def test_memory_and_latency_do_not_creep(self):
        rospy.init_node("robustness_soak")
        recorder = soak.SoakRecorder()
        last = {"t": None, "wall": time.monotonic()}

        def clock_stopped():   # the simulator has finished its drive
            t = rospy.get_time()
            if t != last["t"]:
                last["t"], last["wall"] = t, time.monotonic()
            return t > 0.0 and time.monotonic() - last["wall"] > 5.0
        samples = recorder.run(clock_stopped, period_s=rospy.get_param("~period", 1.0))
        # A quarter of a short run is about one loop of the route, so the first quarter after start-up (GPS
        # initialization, lane lines waiting for the heading to converge) is cheaper per measurement than
        # steady driving: skip a quarter, not the long run's 15 %.
        summary = soak.analyze(samples, warmup_fraction=rospy.get_param("~warmup_fraction", 0.25))
        rospy.loginfo("soak summary: %s", summary)
        self.assertGreater(summary["simulated_s"], 0.8 * rospy.get_param("~duration"), summary)
        # Never confidently wrong: no sample beyond 1.5 m, at most 1 % outside its own 3-sigma bound; RSS flat
        # within 5 %. (The CPU per measurement is a timing figure of the loaded machine: scripts/soak_test
        # reports it against 10 %, this test keeps the 1.5x creep bound.)
        failures = soak.check(summary, max_growth_mb=rospy.get_param("~max_growth_mb", 15.0), max_error_m=1.5,
                              max_outside_3_sigma=0.01, max_rss_growth_fraction=0.05)
        self.assertEqual(failures, [], "%s\n%s" % (failures, summary))
        self.assertLess(summary["error_m_median"], 1.0, summary)


if __name__ == "__main__":
    rostest.rosrun("dkff_localization", "robustness_soak", Soak)
