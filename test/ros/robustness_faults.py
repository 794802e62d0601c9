#!/usr/bin/env python3
"""Sensor faults on the running localizer (issue 7), injected by the relay between the simulator (raw/) and
the localizer (GPS, odometry, IMU, steering, lidar landmarks, camera lane lines): camera dropout, TF of a
sensor appearing late, a 60 s GPS outage, a 50 m GPS jump, and a persistent GPS offset that fault exclusion
must eventually accept."""
import math
import time
import unittest

import rospy
import rostest
import tf2_ros
from diagnostic_msgs.msg import DiagnosticArray

from robustness_common import Monitor, node_alive, wait_for
from robustness_relay import Relay

METRES_PER_DEG_LAT = 111200.0   # close enough at 49 deg for offsets of a few metres


def wait_sim(seconds, wall_timeout_s=None):
    """Waits until `seconds` of ROS (simulated) time have passed."""
    t_end = rospy.get_time() + seconds
    return wait_for(lambda: rospy.get_time() >= t_end, wall_timeout_s or 20.0 * seconds + 30.0, 0.05)


class Faults(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("robustness_faults")
        cls.monitor = Monitor(truth_topic="raw/ground_truth/odom")
        cls.relay = Relay()
        cls.diagnostics = {}
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls._on_diagnostics, queue_size=20)
        cls.tf_buffer = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf_buffer)
        cls.static_tf = tf2_ros.StaticTransformBroadcaster()
        ok = wait_for(lambda: (cls.monitor.error() or (99.0,))[0] < 1.0, 240.0, 0.5)
        assert ok, "the localizer did not converge on the clean simulation: %s" % (cls.monitor.error(),)

    @classmethod
    def _on_diagnostics(cls, msg):
        for s in msg.status:
            cls.diagnostics[s.name] = s

    def check_harmless(self, label, bound_m=1.5):
        self.assertEqual(self.monitor.non_finite, [], "%s: non-finite numbers in odometry/filtered" % label)
        self.assertTrue(node_alive(), "%s: the localizer died" % label)
        n = self.monitor.odometry_count()
        self.assertTrue(wait_for(lambda: self.monitor.odometry_count() > n + 5, 20.0), "%s: no output" % label)
        e = wait_for(self.monitor.error, 10.0)
        self.assertIsNotNone(e, "%s: no estimate with ground truth" % label)
        self.assertLess(e[0], max(bound_m, 4.0 * e[1]), "%s: off by %.2f m (stddev %.2f m)" % (label, *e[:2]))
        return e

    def used(self, name):
        return self.monitor.counters(name)["used"]

    def test_1_camera_dropout(self):
        self.relay.pause("camera/lane_lines")
        wait_sim(12.0)
        diag = [s for n, s in self.diagnostics.items() if n.endswith("input camera_lane_lines")]
        self.assertTrue(diag and diag[0].level == diag[0].WARN and "no messages" in diag[0].message,
                        "diagnostics do not report the camera dropout: %s" % diag)
        self.check_harmless("camera dropout")
        before = self.used("camera_lane_lines")
        self.relay.pause("camera/lane_lines", False)
        self.assertTrue(wait_for(lambda: self.used("camera_lane_lines") > before + 20, 60.0),
                        "lane lines not used again after the dropout")
        self.check_harmless("camera back")

    def test_2_tf_of_a_sensor_appearing_late(self):
        base_T_lidar = self.tf_buffer.lookup_transform("base_link", "lidar", rospy.Time(0), rospy.Duration(10.0))
        self.relay.set_rewrite("lidar/landmarks", lambda m: setattr(m.header, "frame_id", "lidar_late"))
        # Messages relayed before the rewrite are still queued or wait out_of_order_window (0.5 s) before they
        # are fused: let them land before the baseline is taken.
        wait_sim(1.5)
        before = self.monitor.counters("lidar_landmarks")
        wait_sim(5.0)
        after = self.monitor.counters("lidar_landmarks")
        self.assertGreater(after["rejected_invalid"], before["rejected_invalid"] + 10,
                           "lidar messages without TF are not counted")
        self.assertEqual(after["used"], before["used"], "lidar used without its transform")
        self.assertTrue(self.monitor.warnings_since(time.time() - 60.0, "lidar_late"), "no warning about the TF")
        self.check_harmless("lidar without TF")
        base_T_lidar.child_frame_id = "lidar_late"
        self.static_tf.sendTransform(base_T_lidar)
        self.assertTrue(wait_for(lambda: self.used("lidar_landmarks") > after["used"] + 20, 60.0),
                        "lidar not used once its TF appeared")
        self.check_harmless("lidar TF appeared")
        self.relay.set_rewrite("lidar/landmarks", None)

    def pause_map_sensors(self, paused):
        for topic in ("camera/lane_lines", "lidar/landmarks"):
            self.relay.pause(topic, paused)

    def test_3_gps_outage_of_60_s(self):
        self.pause_map_sensors(True)
        wait_sim(2.0)
        e0 = self.check_harmless("before the outage")
        self.relay.pause("gps/fix")
        wait_sim(60.0)
        e1 = self.check_harmless("end of the outage", bound_m=3.0)
        self.assertGreater(e1[1], 2.0 * e0[1], "covariance did not grow in the outage: %.2f -> %.2f m" % (
            e0[1], e1[1]))
        odom_before, truth_before = self.monitor.last_pair()
        self.relay.pause("gps/fix", False)
        wait_sim(1.0)
        odom_after, truth_after = self.monitor.last_pair()
        p0, p1 = odom_before.pose.pose.position, odom_after.pose.pose.position
        jump = math.hypot((p1.x - p0.x) - (truth_after[0] - truth_before[0]),
                          (p1.y - p0.y) - (truth_after[1] - truth_before[1]))
        self.assertLess(jump, 4.0 * e1[1] + 0.3, "jump of %.2f m at the GPS return (stddev %.2f m)" % (jump, e1[1]))
        wait_sim(10.0)
        e2 = self.check_harmless("10 s after the GPS returned", bound_m=1.5)
        self.assertLess(e2[1], e1[1], "covariance did not shrink after the outage")
        print("GPS outage 60 s: error/stddev before %.2f/%.2f m, at the end %.2f/%.2f m, jump at the return %.2f m, "
              "10 s later %.2f/%.2f m" % (e0[0], e0[1], e1[0], e1[1], jump, e2[0], e2[1]))
        self.pause_map_sensors(False)

    def test_4_gps_jump_of_50_m_rejected(self):
        before = self.monitor.counters("gps")

        def jump(msg):
            msg.latitude += 50.0 / METRES_PER_DEG_LAT
            return [msg]
        self.relay.inject("gps/fix", [jump] * 5)
        self.assertTrue(wait_for(lambda: self.relay.pending("gps/fix") == 0, 30.0))
        ok = wait_for(lambda: self.monitor.counters("gps")["rejected_gate"] >= before["rejected_gate"] + 5, 10.0)
        self.assertTrue(ok, "50 m jumps not rejected by the gate")
        self.check_harmless("GPS jump")

    def test_5_persistent_gps_offset_eventually_accepted(self):
        self.pause_map_sensors(True)   # nothing map-based contradicts the GPS: the offset must win eventually
        offset_m = 6.0
        before = self.monitor.counters("gps")
        self.relay.set_rewrite("gps/fix", lambda m: setattr(m, "latitude", m.latitude + offset_m / METRES_PER_DEG_LAT))

        def follows_offset():
            odom, truth = self.monitor.last_pair()
            if odom is None:
                return False
            p = odom.pose.pose.position
            return math.hypot(p.x - truth[0], p.y - (truth[1] + offset_m)) < 2.0
        wait_sim(3.0)
        c = self.monitor.counters("gps")
        self.assertGreater(c["rejected_gate"], before["rejected_gate"] + 10, "the offset was not rejected at first")
        t_offset = rospy.get_time() - 3.0
        # About 60 s of sim time (30 s of wall time at the launch file's rate 2) in the runs so far; 180 s of
        # wall time stays inside the rostest's time-limit, so that a failure is this assertion, not a kill.
        self.assertTrue(wait_for(follows_offset, 180.0, 0.2), "the persistent offset was never accepted")
        c2 = self.monitor.counters("gps")
        print("persistent GPS offset of %.0f m: followed after %.1f s, %d fixes gated out, excluded %s" % (
            offset_m, rospy.get_time() - t_offset, c2["rejected_gate"] - before["rejected_gate"], c2["excluded"]))
        self.assertGreater(self.used("gps"), c["used"], "GPS not used after re-admission")
        self.assertEqual(self.monitor.non_finite, [])
        self.assertTrue(node_alive())
        self.relay.set_rewrite("gps/fix", None)
        self.pause_map_sensors(False)


if __name__ == "__main__":
    rostest.rosrun("dkff_localization", "robustness_faults", Faults)
