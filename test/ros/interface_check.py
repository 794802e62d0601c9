#!/usr/bin/env python3
"""Interface checks of the localizer node on live topics (test/ros/interface.test, wall clock)."""
import math
import os
import sys
import threading
import time
import unittest

import rospy
import rostest
import tf2_ros
from dkff_localization.msg import HdMap, ImageLine, ImageLineArray, LocalFilterStatusArray, MapPolyline
from dkff_localization.srv import SetPose, SetPoseRequest
from geometry_msgs.msg import Point, PoseWithCovarianceStamped, TransformStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, Imu, NavSatFix, NavSatStatus
from std_srvs.srv import Empty
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from tf2_msgs.msg import TFMessage

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from dkff_test_helpers import enu_to_geodetic, hesse_line, wait_for, yaw_of  # noqa: E402

ORIGIN = (49.0, 8.4, 100.0)  # gps_origin of test/ros/interface.yaml
GPS_LEVER = (1.0, 0.0, 1.5)  # static TF of the test launch
CAMERA_IN_BASE = (1.5, 0.0, 1.4)
FX = FY = 1000.0
CX, CY = 640.0, 360.0
NODE = "/dkff_localization"


class Interface(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.last = None
        cls.status = None
        cls.tf_messages = []
        cls.lock = threading.Lock()
        rospy.Subscriber("odometry/filtered", Odometry, cls._on_odom, queue_size=100)
        cls.poses = {}  # stamp -> pose output
        rospy.Subscriber("pose", PoseWithCovarianceStamped, cls._on_pose, queue_size=100)
        rospy.Subscriber(NODE + "/local_filters", LocalFilterStatusArray, cls._on_status, queue_size=10)
        rospy.Subscriber("/tf", TFMessage, cls._on_tf, queue_size=100)
        cls.diagnostics = {}
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls._on_diagnostics, queue_size=10)
        cls.gps = rospy.Publisher("gps/fix", NavSatFix, queue_size=10)
        cls.odom = rospy.Publisher("wheel/odom", Odometry, queue_size=10)
        cls.imu = rospy.Publisher("imu/data", Imu, queue_size=10)
        cls.lines = rospy.Publisher("camera/lane_lines", ImageLineArray, queue_size=10)
        cls.initialpose = rospy.Publisher("initialpose", PoseWithCovarianceStamped, queue_size=1, latch=True)
        cls.set_pose_topic = rospy.Publisher("set_pose", PoseWithCovarianceStamped, queue_size=1)
        cls.camera_info = rospy.Publisher("camera/camera_info", CameraInfo, queue_size=1, latch=True)
        cls.map = rospy.Publisher("map", HdMap, queue_size=1, latch=True)
        cls.camera_info.publish(cls._camera_info())
        cls.map.publish(cls._lane_map())
        rospy.wait_for_service(NODE + "/set_pose", 20.0)
        cls.set_pose_srv = rospy.ServiceProxy(NODE + "/set_pose", SetPose)
        cls.reset_srv = rospy.ServiceProxy(NODE + "/reset", Empty)
        # odom -> base_link exists (identity, like a vehicle at its odometry origin): TF must be map -> odom.
        cls.tf_broadcaster = tf2_ros.TransformBroadcaster()
        cls.stop = False
        cls.tf_thread = threading.Thread(target=cls._publish_odom_tf, daemon=True)
        cls.tf_thread.start()
        wait_for(lambda: all(p.get_num_connections() > 0 for p in (cls.gps, cls.odom, cls.imu, cls.lines,
                                                                   cls.set_pose_topic)), 10.0)
        time.sleep(0.5)

    @classmethod
    def tearDownClass(cls):
        cls.stop = True

    # -- callbacks and message builders --
    @classmethod
    def _on_odom(cls, msg):
        with cls.lock:
            cls.last = msg

    @classmethod
    def _on_pose(cls, msg):
        with cls.lock:
            cls.poses[msg.header.stamp] = msg

    @classmethod
    def _on_status(cls, msg):
        cls.status = msg

    @classmethod
    def _on_diagnostics(cls, msg):
        for status in msg.status:
            cls.diagnostics[status.name] = (rospy.Time.now(), status)

    @classmethod
    def _on_tf(cls, msg):
        with cls.lock:
            cls.tf_messages.extend(msg.transforms)

    @classmethod
    def _publish_odom_tf(cls):
        while not cls.stop and not rospy.is_shutdown():
            t = TransformStamped()
            t.header.stamp = rospy.Time.now()
            t.header.frame_id = "odom"
            t.child_frame_id = "base_link"
            t.transform.rotation.w = 1.0
            cls.tf_broadcaster.sendTransform(t)
            time.sleep(0.02)

    @staticmethod
    def _camera_info():
        info = CameraInfo()
        info.header.frame_id = "camera_optical"
        info.width, info.height = 1280, 720
        info.K = [FX, 0, CX, 0, FY, CY, 0, 0, 1]
        info.R = [1, 0, 0, 0, 1, 0, 0, 0, 1]
        info.P = [FX, 0, CX, 0, 0, FY, CY, 0, 0, 0, 1, 0]
        return info

    @staticmethod
    def _lane_map():
        m = HdMap()
        m.header.frame_id = "map"
        for i, y in enumerate((1.75, -1.75)):
            pl = MapPolyline(id=1001 + i, type="line_thin", subtype="solid")
            pl.points = [Point(x, y, 0.0) for x in range(-50, 301, 10)]
            m.polylines.append(pl)
        return m

    def _odom_msg(self, speed, yaw_rate=0.0, stamp=None):
        o = Odometry()
        o.header.stamp = stamp or rospy.Time.now()
        o.header.frame_id = "odom"
        o.child_frame_id = "base_link"
        o.twist.twist.linear.x = speed
        o.twist.twist.angular.z = yaw_rate
        o.twist.covariance[0] = o.twist.covariance[7] = 1e-3
        o.twist.covariance[35] = 1e-2
        return o

    def _imu_msg(self, yaw_rate, stamp=None):
        m = Imu()
        m.header.stamp = stamp or rospy.Time.now()
        m.header.frame_id = "imu"
        m.orientation_covariance[0] = -1.0
        m.angular_velocity.z = yaw_rate
        m.angular_velocity_covariance = [1e-5, 0, 0, 0, 1e-5, 0, 0, 0, 1e-5]
        m.linear_acceleration.z = 9.80665
        return m

    def _fix_msg(self, base_x, base_y, yaw=0.0):
        c, s = math.cos(yaw), math.sin(yaw)
        f = NavSatFix()
        f.header.stamp = rospy.Time.now()
        f.header.frame_id = "gps"
        f.status.status = NavSatStatus.STATUS_FIX
        f.latitude, f.longitude, f.altitude = enu_to_geodetic(base_x + c * GPS_LEVER[0], base_y + s * GPS_LEVER[0],
                                                              GPS_LEVER[2], *ORIGIN)
        f.position_covariance = [0.01, 0, 0, 0, 0.01, 0, 0, 0, 0.04]
        f.position_covariance_type = NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN
        return f

    def _set_pose(self, x, y, yaw, stddev_m=0.1, frame="map", stamp=None):
        req = SetPoseRequest()
        req.pose.header.frame_id = frame
        req.pose.header.stamp = stamp or rospy.Time.now()
        req.pose.pose.pose.position.x, req.pose.pose.pose.position.y = x, y
        req.pose.pose.pose.orientation.z, req.pose.pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        cov = [0.0] * 36
        cov[0] = cov[7] = stddev_m ** 2
        cov[14] = 0.01
        cov[21] = cov[28] = cov[35] = 1e-4
        req.pose.pose.covariance = cov
        return self.set_pose_srv(req)

    def _estimate_after(self, stamp, timeout_s=3.0):
        """The first odometry/filtered with a stamp after `stamp`."""
        def newer():
            with self.lock:
                return self.last if self.last is not None and self.last.header.stamp > stamp else None
        msg = wait_for(newer, timeout_s)
        self.assertIsNotNone(msg, "no odometry/filtered after %.3f" % stamp.to_sec())
        return msg

    def _filter(self, name):
        wait_for(lambda: self.status is not None, 3.0)
        return next(f for f in self.status.filters if f.name == name)

    # -- checks --
    def test_gps_fix_pulls_the_position(self):
        self.assertTrue(self._set_pose(0.0, 0.0, 0.0, stddev_m=2.0).success)
        rate = rospy.Rate(50)
        for k in range(100):  # 2 s: odometry at 50 Hz (standing), GPS at 10 Hz at (4, -3)
            self.odom.publish(self._odom_msg(0.0))
            if k % 5 == 0:
                self.gps.publish(self._fix_msg(4.0, -3.0))
            rate.sleep()
        p = self._estimate_after(rospy.Time.now()).pose.pose.position
        self.assertLess(math.hypot(p.x - 4.0, p.y + 3.0), 0.3, "estimate (%.2f, %.2f)" % (p.x, p.y))

    def test_yaw_rate_turns_the_heading(self):
        self.assertTrue(self._set_pose(0.0, 0.0, 0.0).success)
        rate = rospy.Rate(100)
        start = rospy.Time.now()
        while rospy.Time.now() - start < rospy.Duration(1.0):  # 0.5 rad/s for 1 s
            self.imu.publish(self._imu_msg(0.5))
            rate.sleep()
        turned = 0.5 * (rospy.Time.now() - start).to_sec()
        for _ in range(30):  # then standing still
            self.imu.publish(self._imu_msg(0.0))
            rate.sleep()
        yaw = yaw_of(self._estimate_after(rospy.Time.now()).pose.pose.orientation)
        self.assertLess(abs(yaw - turned), 0.08, "yaw %.3f rad, turned %.3f rad" % (yaw, turned))

    def test_lane_line_corrects_the_lateral_offset(self):
        # The vehicle drives along y = 0 at 5 m/s; the estimate starts 0.6 m to the left.
        start = rospy.Time.now()
        self.assertTrue(self._set_pose(0.0, 0.6, 0.0, stddev_m=1.0).success)
        rate = rospy.Rate(20)
        for k in range(60):  # 3 s: odometry every tick, camera lines at 10 Hz
            stamp = rospy.Time.now()
            x_true = 5.0 * (stamp - start).to_sec()
            self.odom.publish(self._odom_msg(5.0, stamp=stamp))
            if k % 2 == 0:
                msg = ImageLineArray()
                msg.header.stamp = stamp
                msg.header.frame_id = "camera_optical"
                for map_id, y in ((1001, 1.75), (0, -1.75)):  # one by id, one associated by the localizer
                    rho, gamma, ends = hesse_line((x_true + 6.0, y, 0.0), (x_true + 20.0, y, 0.0), (x_true, 0.0, 0.0),
                                                  CAMERA_IN_BASE, FX, FY, CX, CY)
                    msg.lines.append(ImageLine(map_id=map_id, rho=rho, gamma=gamma, covariance=[4.0, 0, 0, 1e-5],
                                               endpoints=ends))
                self.lines.publish(msg)
            rate.sleep()
        p = self._estimate_after(rospy.Time.now()).pose.pose.position
        f = self._filter("lane_lines")
        self.assertLess(abs(p.y), 0.15, "lateral offset still %.3f m (lane_lines used %d, gated %d, invalid %d, "
                        "excluded %s)" % (p.y, f.used, f.rejected_gate, f.rejected_invalid, f.excluded))
        self.assertGreater(self._filter("lane_lines").used, 20)

    def test_tf_is_map_to_odom(self):
        self.assertTrue(self._set_pose(2.0, 1.0, 0.3).success)
        time.sleep(0.5)
        with self.lock:
            ours = [t for t in self.tf_messages if t.header.frame_id == "map"]
        self.assertTrue(ours, "no transform from map published")
        self.assertTrue(all(t.child_frame_id == "odom" for t in ours),
                        "published %s" % sorted({t.child_frame_id for t in ours}))
        last = ours[-1].transform  # odom -> base_link is the identity here, so map -> odom = the estimate
        self.assertAlmostEqual(last.translation.x, 2.0, delta=0.05)
        self.assertAlmostEqual(last.translation.y, 1.0, delta=0.05)
        self.assertAlmostEqual(yaw_of(last.rotation), 0.3, delta=0.02)

    def test_set_pose_reset_and_initialpose(self):
        # Stamped ahead of the clock: until then the output is the requested pose and covariance unpredicted.
        stamp = rospy.Time.now() + rospy.Duration(0.5)
        self.assertTrue(self._set_pose(10.0, 20.0, 1.0, stamp=stamp).success)
        est = self._estimate_after(rospy.Time.now())
        self.assertAlmostEqual(est.header.stamp.to_sec(), stamp.to_sec(), delta=1e-6)
        self.assertAlmostEqual(est.pose.pose.position.x, 10.0, delta=1e-6)
        self.assertAlmostEqual(yaw_of(est.pose.pose.orientation), 1.0, delta=1e-6)
        self.assertAlmostEqual(est.pose.covariance[0], 0.01, delta=1e-9)   # the request's covariance
        self.assertAlmostEqual(est.pose.covariance[35], 1e-4, delta=1e-12)
        time.sleep(0.6)

        wrong = self._set_pose(0.0, 0.0, 0.0, frame="odom")
        self.assertFalse(wrong.success)
        self.assertIn("odom", wrong.message)

        self.reset_srv()
        reset_at = rospy.Time.now()
        time.sleep(0.3)
        with self.lock:
            self.assertTrue(self.last.header.stamp <= reset_at + rospy.Duration(0.05), "output after reset")
        self.odom.publish(self._odom_msg(0.0))  # pose mode: starts again at initialization.pose = origin
        est = self._estimate_after(reset_at)
        self.assertLess(math.hypot(est.pose.pose.position.x, est.pose.pose.position.y), 0.05)

        p = PoseWithCovarianceStamped()
        p.header.frame_id = "map"
        p.header.stamp = rospy.Time.now()
        p.pose.pose.position.x, p.pose.pose.position.y = -5.0, 7.0
        p.pose.pose.orientation.z, p.pose.pose.orientation.w = math.sin(-1.0), math.cos(-1.0)  # yaw -2
        p.pose.covariance[0] = p.pose.covariance[7] = 0.25
        p.pose.covariance[35] = 0.01
        self.initialpose.publish(p)
        est = self._estimate_after(p.header.stamp + rospy.Duration(0.1))
        self.assertAlmostEqual(est.pose.pose.position.x, -5.0, delta=0.05)
        self.assertAlmostEqual(est.pose.pose.position.y, 7.0, delta=0.05)
        self.assertAlmostEqual(yaw_of(est.pose.pose.orientation), -2.0, delta=0.02)

    def test_set_pose_topic_and_pose_output(self):
        p = PoseWithCovarianceStamped()
        p.header.frame_id = "map"
        p.header.stamp = rospy.Time.now()
        p.pose.pose.position.x, p.pose.pose.position.y = 3.0, -4.0
        p.pose.pose.orientation.z, p.pose.pose.orientation.w = math.sin(0.25), math.cos(0.25)  # yaw 0.5
        p.pose.covariance[0] = p.pose.covariance[7] = 0.04
        p.pose.covariance[35] = 0.001
        self.set_pose_topic.publish(p)
        est = self._estimate_after(p.header.stamp + rospy.Duration(0.1))
        self.assertAlmostEqual(est.pose.pose.position.x, 3.0, delta=0.05)
        self.assertAlmostEqual(est.pose.pose.position.y, -4.0, delta=0.05)
        self.assertAlmostEqual(yaw_of(est.pose.pose.orientation), 0.5, delta=0.02)

        # `pose` is odometry/filtered's pose: the same stamp, frame and covariance.
        def matching():
            with self.lock:
                pose = self.poses.get(self.last.header.stamp)
                return (pose, self.last) if pose is not None else None
        pair = wait_for(matching, 3.0)
        self.assertIsNotNone(pair, "no pose message with an odometry/filtered stamp")
        pose, odom = pair
        self.assertEqual(pose.header.frame_id, odom.header.frame_id)
        self.assertEqual(pose.pose.pose, odom.pose.pose)
        self.assertEqual(list(pose.pose.covariance), list(odom.pose.covariance))

        # The topic goes through the same checks as the service: a pose in another frame is ignored.
        p.header.frame_id = "odom"
        p.header.stamp = rospy.Time.now()
        p.pose.pose.position.x = 50.0
        self.set_pose_topic.publish(p)
        time.sleep(0.5)
        est = self._estimate_after(rospy.Time.now())
        self.assertLess(abs(est.pose.pose.position.x - 3.0), 1.0, "a set_pose in the odom frame was applied")

    def test_diagnostics_report_every_input(self):
        self.assertTrue(self._set_pose(0.0, 0.0, 0.0).success)
        start = rospy.Time.now()
        rate = rospy.Rate(50)
        for _ in range(75):
            self.odom.publish(self._odom_msg(0.0))
            rate.sleep()

        def fresh(name):
            entry = next((v for k, v in self.diagnostics.items() if k.endswith(name)), None)
            return entry[1] if entry and entry[0] > start + rospy.Duration(1.0) else None
        odom = wait_for(lambda: fresh("input wheel_odometry"), 5.0)
        self.assertIsNotNone(odom, "no /diagnostics status for wheel_odometry: %s" % list(self.diagnostics))
        self.assertEqual(odom.level, DiagnosticStatus.OK, odom.message)
        values = {kv.key: kv.value for kv in odom.values}
        self.assertGreater(float(values["rate [Hz]"]), 5.0)
        for key in ("stamp lag of the last message [s]", "rejected as invalid", "rejected by the gate", "excluded"):
            self.assertIn(key, values)
        for name in ("input gps", "input imu", "input lane_lines", "filter"):
            self.assertIsNotNone(fresh(name), name)

    def test_bad_input_is_counted_and_harmless(self):
        self.assertTrue(self._set_pose(0.0, 0.0, 0.0).success)
        before = {n: self._filter(n).rejected_invalid for n in ("gps", "wheel_odometry", "imu")}
        rate = rospy.Rate(50)
        for _ in range(20):
            self.imu.publish(self._imu_msg(float("nan")))
            bad_fix = self._fix_msg(0.0, 0.0)
            bad_fix.status.status = NavSatStatus.STATUS_NO_FIX
            self.gps.publish(bad_fix)
            self.odom.publish(self._odom_msg(float("inf")))
            rate.sleep()
        # ~local_filters is published at local_filters_frequency (2 Hz by default): wait for a status that
        # counts the bad messages rather than reading the one that was current when the last was sent.
        for n, count in before.items():
            wait_for(lambda: self._filter(n).rejected_invalid - count >= 15, 5.0)
            self.assertGreaterEqual(self._filter(n).rejected_invalid - count, 15, n)
        est = self._estimate_after(rospy.Time.now())
        values = [est.pose.pose.position.x, est.pose.pose.position.y] + list(est.pose.covariance)
        self.assertTrue(all(math.isfinite(v) for v in values))
        self.assertLess(math.hypot(est.pose.pose.position.x, est.pose.pose.position.y), 0.1)


if __name__ == "__main__":
    rospy.init_node("interface_check")
    rostest.rosrun("dkff_localization", "interface", Interface, sys.argv)
