#!/usr/bin/env python3
"""The localizer with map.source: service (test/ros/map_region.test)."""
import math
import os
import sys
import threading
import time
import unittest

import rospy
import rostest
from dkff_localization.msg import HdMap, ImageLine, ImageLineArray, LocalFilterStatusArray, MapPolyline
from dkff_localization.srv import GetMapRegion, GetMapRegionResponse, SetPose, SetPoseRequest
from geometry_msgs.msg import Point
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from dkff_test_helpers import hesse_line, wait_for  # noqa: E402

NODE = "/dkff_localization"
FX = FY = 1000.0
CX, CY = 640.0, 360.0


class MapRegion(unittest.TestCase):
    def setUp(self):
        self.requests = []
        self.status = None
        self.odometry = None
        rospy.Subscriber("odometry/filtered", Odometry, self._on_odom, queue_size=10)
        rospy.Subscriber(NODE + "/local_filters", LocalFilterStatusArray, self._on_status, queue_size=10)
        self.odom_pub = rospy.Publisher("wheel/odom", Odometry, queue_size=10)
        self.lines_pub = rospy.Publisher("camera/lane_lines", ImageLineArray, queue_size=10)
        self.info_pub = rospy.Publisher("camera/camera_info", CameraInfo, queue_size=1, latch=True)
        info = CameraInfo(width=1280, height=720)
        info.header.frame_id = "camera_optical"
        info.K = [FX, 0, CX, 0, FY, CY, 0, 0, 1]
        info.R = [1, 0, 0, 0, 1, 0, 0, 0, 1]
        info.P = [FX, 0, CX, 0, 0, FY, CY, 0, 0, 0, 1, 0]
        self.info_pub.publish(info)
        rospy.wait_for_service(NODE + "/set_pose", 20.0)
        self.set_pose = rospy.ServiceProxy(NODE + "/set_pose", SetPose)
        self.stop = False
        self.thread = threading.Thread(target=self._publish_odometry, daemon=True)
        self.thread.start()

    def tearDown(self):
        self.stop = True

    def _on_odom(self, msg):
        self.odometry = msg

    def _on_status(self, msg):
        self.status = msg

    def _publish_odometry(self):  # standing still, 20 Hz
        while not self.stop and not rospy.is_shutdown():
            o = Odometry()
            o.header.stamp = rospy.Time.now()
            o.child_frame_id = "base_link"
            o.twist.covariance[0] = o.twist.covariance[7] = o.twist.covariance[35] = 1e-3
            self.odom_pub.publish(o)
            time.sleep(0.05)

    def _region(self, req):
        self.requests.append((req.center.x, req.center.y, req.radius))
        m = HdMap()
        m.header.frame_id = "map"
        x0 = int(req.center.x - req.radius)
        for i, y in enumerate((1.75, -1.75)):
            pl = MapPolyline(id=1001 + i, type="line_thin")
            pl.points = [Point(x, y, 0.0) for x in range(x0, int(req.center.x + req.radius) + 1, 10)]
            m.polylines.append(pl)
        return GetMapRegionResponse(map=m)

    def _pose(self, x):
        req = SetPoseRequest()
        req.pose.header.frame_id = "map"
        req.pose.header.stamp = rospy.Time.now()
        req.pose.pose.pose.position.x = x
        req.pose.pose.pose.orientation.w = 1.0
        req.pose.pose.covariance[0] = req.pose.pose.covariance[7] = 0.04
        req.pose.pose.covariance[14] = 0.01
        req.pose.pose.covariance[21] = req.pose.pose.covariance[28] = req.pose.pose.covariance[35] = 1e-4
        self.assertTrue(self.set_pose(req).success)

    def _lines(self, x):
        msg = ImageLineArray()
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = "camera_optical"
        for map_id, y in ((1001, 1.75), (1002, -1.75)):
            rho, gamma, ends = hesse_line((x + 6.0, y, 0.0), (x + 20.0, y, 0.0), (x, 0.0, 0.0), (1.5, 0.0, 1.4),
                                          FX, FY, CX, CY)
            msg.lines.append(ImageLine(map_id=map_id, rho=rho, gamma=gamma, covariance=[4.0, 0, 0, 2.5e-5],
                                       endpoints=ends))
        self.lines_pub.publish(msg)

    def _lane_filter(self):
        return next(f for f in self.status.filters if f.name == "lane_lines")

    def test_regions_follow_the_estimate(self):
        self._pose(0.0)
        # No map server yet: the localizer runs on odometry alone and lines wait for the map.
        self.assertTrue(wait_for(lambda: self.odometry is not None and self.status is not None, 10.0))
        for _ in range(5):
            self._lines(0.0)
            time.sleep(0.1)
        self.assertEqual(self._lane_filter().used, 0)

        rospy.Service("get_map_region", GetMapRegion, self._region)
        self.assertTrue(wait_for(lambda: len(self.requests) >= 1, 10.0), "no region requested")
        cx, cy, radius = self.requests[0]
        self.assertLess(math.hypot(cx, cy), 0.5)
        self.assertEqual(radius, 100.0)
        time.sleep(0.5)
        for _ in range(5):
            self._lines(0.0)
            time.sleep(0.1)
        self.assertTrue(wait_for(lambda: self._lane_filter().used >= 8, 3.0), "the region's lines were not used")
        self.assertEqual(len(self.requests), 1, "asked again without moving: %s" % self.requests)

        self._pose(50.0)  # moved more than refresh_distance (30 m)
        self.assertTrue(wait_for(lambda: len(self.requests) >= 2, 5.0), "no new region after moving")
        self.assertAlmostEqual(self.requests[1][0], 50.0, delta=0.5)


if __name__ == "__main__":
    rospy.init_node("map_region_check")
    rostest.rosrun("dkff_localization", "map_region", MapRegion, sys.argv)
