#!/usr/bin/env python3
"""The input types pose, twist and the imu orientation on the running node (test/ros/input_types.test):
the IMU's absolute yaw corrects a wrong initial heading, an absolute pose moves the position to it, a
differential pose and a twist move the estimate along its heading as they say, and bad messages are counted
in ~local_filters without harming the estimate."""
import math
import os
import sys
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseWithCovarianceStamped, TwistWithCovarianceStamped
from sensor_msgs.msg import Imu

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from dkff_test_helpers import LocalizerWatch, wait_for  # noqa: E402

NODE = "/dkff_localization"
YAW = 0.8  # [rad] the IMU's heading; the node starts at yaw 0


def quaternion(yaw):
    return 0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)


class InputTypes(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.watch = LocalizerWatch(NODE)
        cls.pose_abs = rospy.Publisher("pose/absolute", PoseWithCovarianceStamped, queue_size=10)
        cls.pose_rel = rospy.Publisher("pose/relative", PoseWithCovarianceStamped, queue_size=10)
        cls.twist = rospy.Publisher("twist", TwistWithCovarianceStamped, queue_size=10)
        cls.imu = rospy.Publisher("imu/data", Imu, queue_size=10)
        cls.imu_yaw = YAW
        cls.stop = False
        pubs = (cls.pose_abs, cls.pose_rel, cls.twist, cls.imu)
        wait_for(lambda: all(p.get_num_connections() > 0 for p in pubs), 15.0)
        time.sleep(0.5)
        cls.imu_thread = threading.Thread(target=cls._publish_imu, daemon=True)
        cls.imu_thread.start()

    @classmethod
    def tearDownClass(cls):
        cls.stop = True

    @classmethod
    def _imu_msg(cls, orientation_variance=4e-4):
        m = Imu()
        m.header.stamp = rospy.Time.now()
        m.header.frame_id = "imu"
        m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w = quaternion(cls.imu_yaw)
        m.orientation_covariance = [orientation_variance, 0, 0, 0, orientation_variance, 0, 0, 0,
                                    orientation_variance]
        m.angular_velocity_covariance = [1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4]
        m.linear_acceleration_covariance = [-1.0] + [0.0] * 8
        return m

    @classmethod
    def _publish_imu(cls):
        rate = rospy.Rate(20)
        while not cls.stop and not rospy.is_shutdown():
            cls.imu.publish(cls._imu_msg())
            rate.sleep()

    @staticmethod
    def _pose(frame, x, y, yaw, variance):
        m = PoseWithCovarianceStamped()
        m.header.stamp = rospy.Time.now()
        m.header.frame_id = frame
        m.pose.pose.position.x, m.pose.pose.position.y = x, y
        q = quaternion(yaw)
        m.pose.pose.orientation.x, m.pose.pose.orientation.y = q[0], q[1]
        m.pose.pose.orientation.z, m.pose.pose.orientation.w = q[2], q[3]
        cov = [0.0] * 36
        for i in range(6):
            cov[7 * i] = variance if i < 3 else 1e-3
        m.pose.covariance = cov
        return m

    @staticmethod
    def _twist(speed, frame="base_link"):
        m = TwistWithCovarianceStamped()
        m.header.stamp = rospy.Time.now()
        m.header.frame_id = frame
        m.twist.twist.linear.x = speed
        cov = [0.0] * 36
        cov[0] = cov[7] = cov[14] = 0.01
        cov[21] = cov[28] = cov[35] = 1e-3
        m.twist.covariance = cov
        return m

    def _estimate(self):
        return self.watch.estimate()

    def _counter(self, name, field):
        return self.watch.counter(name, field)

    def test_1_imu_orientation_corrects_the_wrong_initial_yaw(self):
        self.assertTrue(wait_for(lambda: self._estimate() is not None, 15.0), "no odometry/filtered")
        ok = wait_for(lambda: abs(self._estimate()[2] - YAW) < 0.03, 10.0)
        self.assertTrue(ok, "yaw %s, IMU orientation %s" % (self._estimate()[2], YAW))

    def test_2_absolute_pose_moves_the_position(self):
        target = (5.0, 3.0)
        done = time.time() + 10.0
        while time.time() < done:
            self.pose_abs.publish(self._pose("map", target[0], target[1], YAW, 0.01))
            e = self._estimate()
            if math.hypot(e[0] - target[0], e[1] - target[1]) < 0.1:
                break
            time.sleep(0.1)
        e = self._estimate()
        self.assertLess(math.hypot(e[0] - target[0], e[1] - target[1]), 0.1, "estimate %s" % (e,))
        self.assertLess(abs(e[2] - YAW), 0.05)
        # ~local_filters comes at local_filters_frequency (2 Hz): wait for a status after the update.
        self.assertTrue(wait_for(lambda: self._counter("pose_absolute", "used") > 0, 5.0), "pose not counted")

    def _drive(self, publish, duration_s=3.0, speed=1.0):
        """Publishes publish(s, speed) at 10 Hz for duration_s (s: distance so far [m]), then returns the
        estimate's motion (along, across) its heading YAW and its final yaw."""
        start = self._estimate()
        t0 = time.time()
        while time.time() - t0 < duration_s:
            publish(speed * (time.time() - t0), speed)
            time.sleep(0.1)
        publish(speed * duration_s, 0.0)
        time.sleep(0.5)
        end = self._estimate()
        dx, dy = end[0] - start[0], end[1] - start[1]
        return dx * math.cos(YAW) + dy * math.sin(YAW), -dx * math.sin(YAW) + dy * math.cos(YAW), end[2]

    def _assert_moved(self, along, across, yaw, distance):
        # The estimate keeps its velocity for a while after the messages stop (it decays with the process
        # noise), and on a loaded machine the last message comes late: 0.7 m short, 1.2 m long.
        self.assertGreater(along, distance - 0.7, "moved %.2f along, %.2f across" % (along, across))
        self.assertLess(along, distance + 1.2, "moved %.2f along, %.2f across" % (along, across))
        self.assertLess(abs(across), 0.3, "moved %.2f along, %.2f across" % (along, across))
        self.assertLess(abs(yaw - YAW), 0.05)

    def test_3_differential_pose_moves_along_the_heading(self):
        used_before = self._counter("pose_differential", "used")
        # A visual-odometry track: straight along its own x axis turned by 0.3 rad, in a frame 100 m and
        # 1 rad away from map: only the change between messages matters.
        def publish(s, speed):
            self.pose_rel.publish(self._pose("vo", 3.0 + s * math.cos(0.3), -2.0 + s * math.sin(0.3), 0.3, 0.01))
        self._assert_moved(*self._drive(publish), distance=3.0)
        self.assertGreater(self._counter("pose_differential", "used"), used_before + 10)

    def test_3b_twist_moves_along_the_heading(self):
        self._assert_moved(*self._drive(lambda s, speed: self.twist.publish(self._twist(speed))), distance=3.0)
        self.assertGreater(self._counter("twist", "used"), 10)

    def test_4_bad_messages_are_counted_and_harmless(self):
        before = {n: self._counter(n, "rejected_invalid") for n in ("pose_absolute", "twist", "imu")}
        est_before = self._estimate()
        bad_pose = self._pose("map", float("nan"), 0.0, YAW, 0.01)
        self.pose_abs.publish(bad_pose)
        time.sleep(0.05)
        no_cov = self._pose("map", 5.0, 3.0, YAW, 0.01)
        no_cov.pose.covariance = [-1.0] + [0.0] * 35
        self.pose_abs.publish(no_cov)
        time.sleep(0.05)
        self.twist.publish(self._twist(1.0, frame=""))
        no_orientation = self._imu_msg(orientation_variance=-1.0)
        self.imu.publish(no_orientation)
        expected = {"pose_absolute": 2, "twist": 1, "imu": 1}
        ok = wait_for(lambda: all(self._counter(n, "rejected_invalid") >= before[n] + k
                                  for n, k in expected.items()), 5.0)
        self.assertTrue(ok, {n: (before[n], self._counter(n, "rejected_invalid")) for n in expected})
        e = self._estimate()
        self.assertTrue(all(math.isfinite(v) for v in e))
        self.assertLess(math.hypot(e[0] - est_before[0], e[1] - est_before[1]), 0.5)
        self.assertLess(abs(e[2] - YAW), 0.05)


if __name__ == "__main__":
    rospy.init_node("input_types_check")
    rostest.rosrun("dkff_localization", "input_types", InputTypes)
