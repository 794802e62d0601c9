#!/usr/bin/env python3
"""The input types gnss_heading and the gps velocity_topic on the running node (test/ros/input_types_gnss.test):
a dual-antenna heading corrects a wrong initial yaw, the receiver's ENU velocity moves the estimate as it says,
and bad messages are counted in ~local_filters without harming the estimate."""
import math
import os
import sys
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import TwistWithCovarianceStamped
from sensor_msgs.msg import Imu

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from dkff_test_helpers import LocalizerWatch, wait_for  # noqa: E402

NODE = "/dkff_localization"
YAW = 0.8  # [rad] the antennas' heading; the node starts at yaw 0


class InputTypesGnss(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.lock = threading.Lock()
        cls.watch = LocalizerWatch(NODE)
        cls.velocity = (0.0, 0.0)
        cls.stop = False
        cls.heading = rospy.Publisher("gnss/heading", Imu, queue_size=10)
        cls.vel = rospy.Publisher("gps/velocity", TwistWithCovarianceStamped, queue_size=10)
        wait_for(lambda: cls.heading.get_num_connections() > 0 and cls.vel.get_num_connections() > 0, 15.0)
        time.sleep(0.5)
        cls.thread = threading.Thread(target=cls._publish, daemon=True)
        cls.thread.start()

    @classmethod
    def tearDownClass(cls):
        cls.stop = True

    @staticmethod
    def heading_msg(yaw, variance=1e-4):
        m = Imu()
        m.header.stamp = rospy.Time.now()
        m.header.frame_id = "gnss"
        m.orientation.z, m.orientation.w = math.sin(yaw / 2.0), math.cos(yaw / 2.0)
        m.orientation_covariance = [variance, 0, 0, 0, variance, 0, 0, 0, variance]
        m.angular_velocity_covariance = [-1.0] + [0.0] * 8
        m.linear_acceleration_covariance = [-1.0] + [0.0] * 8
        return m

    @staticmethod
    def velocity_msg(east, north):
        m = TwistWithCovarianceStamped()
        m.header.stamp = rospy.Time.now()
        m.header.frame_id = "gps"
        m.twist.twist.linear.x, m.twist.twist.linear.y = east, north
        cov = [0.0] * 36
        cov[0] = cov[7] = cov[14] = 0.0025
        m.twist.covariance = cov
        return m

    @classmethod
    def _publish(cls):
        rate = rospy.Rate(10)
        while not cls.stop and not rospy.is_shutdown():
            cls.heading.publish(cls.heading_msg(YAW))
            with cls.lock:
                east, north = cls.velocity
            cls.vel.publish(cls.velocity_msg(east, north))
            rate.sleep()

    def _estimate(self):
        return self.watch.estimate()

    def _counter(self, name, field):
        return self.watch.counter(name, field)

    def test_1_heading_corrects_the_wrong_initial_yaw(self):
        self.assertTrue(wait_for(lambda: self._estimate() is not None, 15.0), "no odometry/filtered")
        ok = wait_for(lambda: abs(self._estimate()[2] - YAW) < 0.03, 10.0)
        self.assertTrue(ok, "yaw %s, antennas %s" % (self._estimate()[2], YAW))
        self.assertTrue(wait_for(lambda: self._counter("heading", "used") > 0, 5.0), "heading not counted as used")

    def test_2_velocity_moves_the_estimate(self):
        self.assertTrue(wait_for(lambda: self._counter("gps_velocity", "used") > 0, 10.0), "velocity not fused")
        start = self._estimate()
        with self.lock:
            InputTypesGnss.velocity = (math.cos(YAW), math.sin(YAW))  # 1 m/s along the heading
        time.sleep(3.0)
        with self.lock:
            InputTypesGnss.velocity = (0.0, 0.0)
        time.sleep(1.0)
        end = self._estimate()
        dx, dy = end[0] - start[0], end[1] - start[1]
        along = dx * math.cos(YAW) + dy * math.sin(YAW)
        across = -dx * math.sin(YAW) + dy * math.cos(YAW)
        self.assertGreater(along, 2.3, "moved %.2f along, %.2f across" % (along, across))
        self.assertLess(along, 3.7, "moved %.2f along, %.2f across" % (along, across))
        self.assertLess(abs(across), 0.3, "moved %.2f along, %.2f across" % (along, across))

    def test_3_bad_messages_are_counted_and_harmless(self):
        before = {n: self._counter(n, "rejected_invalid") for n in ("heading", "gps_velocity")}
        est_before = self._estimate()
        self.heading.publish(self.heading_msg(YAW, variance=-1.0))  # no orientation
        self.heading.publish(self.heading_msg(float("nan")))
        self.vel.publish(self.velocity_msg(float("nan"), 0.0))
        ok = wait_for(lambda: self._counter("heading", "rejected_invalid") >= before["heading"] + 2 and
                      self._counter("gps_velocity", "rejected_invalid") >= before["gps_velocity"] + 1, 5.0)
        self.assertTrue(ok, {n: (before[n], self._counter(n, "rejected_invalid")) for n in before})
        e = self._estimate()
        self.assertTrue(all(math.isfinite(v) for v in e))
        self.assertLess(math.hypot(e[0] - est_before[0], e[1] - est_before[1]), 0.5)
        self.assertLess(abs(e[2] - YAW), 0.05)


if __name__ == "__main__":
    rospy.init_node("input_types_gnss_check")
    rostest.rosrun("dkff_localization", "input_types_gnss", InputTypesGnss)
