"""The rviz helper's conversions: what rviz is given for GPS, detections and trails."""
import math

import rospy
from geometry_msgs.msg import Point
from nav_msgs.msg import Odometry
from visualization_msgs.msg import Marker

from dkff_localization.evaluation import visualization as viz
from dkff_localization.msg import HdMap, MapLandmark, MapPolyline, PointDetection, PointDetectionArray


def odom(t, x, y):
    m = Odometry()
    m.header.stamp = rospy.Time.from_sec(t)
    m.header.frame_id = "map"
    m.pose.pose.position.x, m.pose.pose.position.y = x, y
    m.pose.pose.orientation.w = 1.0
    return m


def test_trail_thins_poses_and_restarts_when_time_jumps_back():
    trail = viz.Trail(max_poses=3, min_step_m=0.5)
    for k, x in enumerate([0.0, 0.2, 0.6, float("nan"), 1.2, 1.8]):
        trail.add(odom(k, x, 0.0))
    xs = [p.pose.position.x for p in trail.path(rospy.Time(10)).poses]
    assert xs == [0.6, 1.2, 1.8]          # 0.2 too close to 0.0, NaN ignored, only the last 3 kept
    trail.add(odom(1.0, 5.0, 0.0))
    assert [p.pose.position.x for p in trail.poses] == [5.0]


def test_gps_and_detection_markers_drop_non_finite_points():
    m = viz.gps_fixes_marker([(1.0, 2.0, 3.0), (math.nan, 0.0, 0.0)], rospy.Time(1))
    assert m.header.frame_id == "map" and m.type == Marker.SPHERE_LIST and len(m.points) == 1
    msg = PointDetectionArray()
    msg.header.frame_id = "lidar"
    msg.detections = [PointDetection(position=Point(10.0, 1.0, 0.5)), PointDetection(position=Point(math.inf, 0, 0))]
    d = viz.point_detections_marker(msg)
    assert d.header.frame_id == "lidar" and [(p.x, p.y) for p in d.points] == [(10.0, 1.0)]


def test_seen_map_elements_are_the_ones_named_by_the_detections():
    hd = HdMap()
    hd.header.frame_id = "map"
    hd.polylines = [MapPolyline(id=7, points=[Point(0, 0, 0), Point(1, 0, 0), Point(2, 0, 0)]),
                    MapPolyline(id=8, points=[Point(0, 5, 0), Point(9, 5, 0)])]
    hd.landmarks = [MapLandmark(id=9, position=Point(3, 3, 2))]
    m = viz.seen_map_elements_marker(hd, {7}, {9}, rospy.Time(2))
    assert m.type == Marker.LINE_LIST
    assert len(m.points) == 2 * 2 + 2      # two segments of polyline 7, one bar through landmark 9
    assert {p.y for p in m.points} == {0.0, 3.0}
