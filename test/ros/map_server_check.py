#!/usr/bin/env python3
"""rostest: launch/map_server.launch on the real Lanelet2 map (a YAML map written here when ../shared is absent);
checks the latched `map`, the `map_markers` and the `get_map_region` service against the map loaded in-process
and a brute-force region search, then the `types` filter through a second launch."""
import os
import pathlib
import signal
import subprocess
import sys
import tempfile
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import Point
from visualization_msgs.msg import Marker, MarkerArray

from dkff_localization.hd_map import HdMapData, Landmark, Polyline, load_map, save_yaml
from dkff_localization.msg import HdMap
from dkff_localization.srv import GetMapRegion

REPO = pathlib.Path(__file__).resolve().parents[2]
REAL_MAP = REPO.parent / "shared" / "data" / "lanelet2" / "mapping_example.osm"
LAUNCH = REPO / "launch" / "map_server.launch"
TIMEOUT_S = 60.0
TMP_DIR = tempfile.TemporaryDirectory()  # removed at exit; holds the YAML map when the real map is absent


def synthetic_map():
    """A small street with markings, borders, a virtual line and signs (used when the real map is absent)."""
    xs = np.linspace(0.0, 200.0, 41)
    line = lambda y, z: np.column_stack((xs, np.full_like(xs, y), np.full_like(xs, z)))  # noqa: E731
    return HdMapData("utm", 49.0, 8.4, 0.0, [
        Polyline(11, "road_border", "", line(-4.0, 0.0)), Polyline(12, "road_border", "", line(4.0, 0.0)),
        Polyline(13, "line_thin", "dashed", line(0.0, 0.0)), Polyline(14, "virtual", "", line(2.0, 0.0)),
        Polyline(15, "stop_line", "", [[150.0, -4.0, 0.0], [150.0, 0.0, 0.0]]),
    ], [Landmark(21, "traffic_sign", "de205", [40.0, 5.0, 2.0]), Landmark(22, "pole", "", [120.0, -5.0, 0.0])])


def brute_force_ids(hd_map, centre, radius):
    def near(points):
        a, b = points[:-1, :2], points[1:, :2]
        if len(points) == 1:
            a = b = points[:, :2]
        ab = b - a
        t = np.clip(np.sum((centre - a) * ab, axis=1) / np.maximum(np.sum(ab * ab, axis=1), 1e-300), 0.0, 1.0)
        return np.min(np.linalg.norm(a + t[:, None] * ab - centre, axis=1)) <= radius
    return ([p.id for p in hd_map.polylines if near(p.points)],
            [m.id for m in hd_map.landmarks if near(m.position[None, :])])


class MapServerLaunch:
    """roslaunch launch/map_server.launch as a child process (its own process group), stopped with SIGINT."""

    def __init__(self, args):
        self.process = subprocess.Popen(["roslaunch", str(LAUNCH)] + args, stdout=subprocess.DEVNULL,
                                        stderr=subprocess.DEVNULL, start_new_session=True)

    def wait_for(self, topic, msg_type):
        """The next message on `topic`; fails fast when the launch (required server) has exited."""
        deadline = rospy.get_time() + TIMEOUT_S
        while True:
            if self.process.poll() is not None:
                raise AssertionError(f"the map server launch exited with code {self.process.returncode}")
            try:
                return rospy.wait_for_message(topic, msg_type, timeout=2.0)
            except rospy.ROSException:
                if rospy.get_time() > deadline:
                    raise

    def stop(self):
        if self.process.poll() is None:
            os.killpg(self.process.pid, signal.SIGINT)
            try:
                self.process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, signal.SIGKILL)
                self.process.wait()


class MapServerTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("map_server_check")
        if REAL_MAP.is_file():
            cls.map_file, cls.origin = str(REAL_MAP), (49.0, 8.4, 0.0)
            cls.launch_args = ["origin_latitude:=49.0", "origin_longitude:=8.4"]
        else:
            rospy.logwarn(f"real Lanelet2 map absent ({REAL_MAP}): using a YAML map written by the test")
            cls.map_file, cls.origin, cls.launch_args = os.path.join(TMP_DIR.name, "street.yaml"), None, []
            save_yaml(synthetic_map(), cls.map_file)
        cls.expected = load_map(cls.map_file, origin=cls.origin)
        cls.launch = MapServerLaunch([f"map_file:={cls.map_file}"] + cls.launch_args)
        try:
            cls.map_msg = cls.launch.wait_for("map", HdMap)
            cls.markers = cls.launch.wait_for("map_markers", MarkerArray)
            rospy.wait_for_service("get_map_region", timeout=TIMEOUT_S)
        except Exception:
            cls.launch.stop()
            raise
        cls.region = rospy.ServiceProxy("get_map_region", GetMapRegion)

    @classmethod
    def tearDownClass(cls):
        cls.launch.stop()

    def test_latched_map_holds_the_loaded_elements(self):
        msg = self.map_msg
        self.assertEqual(msg.header.frame_id, "map")
        self.assertEqual((msg.projection, msg.origin_latitude, msg.origin_longitude),
                         (self.expected.projection, self.expected.origin_latitude, self.expected.origin_longitude))
        self.assertEqual([p.id for p in msg.polylines], [p.id for p in self.expected.polylines])
        self.assertEqual([m.id for m in msg.landmarks], [m.id for m in self.expected.landmarks])
        self.assertNotIn("virtual", {p.type for p in msg.polylines})
        for got, want in zip(msg.polylines, self.expected.polylines):
            self.assertEqual((got.type, got.subtype), (want.type, want.subtype))
            np.testing.assert_allclose([(q.x, q.y, q.z) for q in got.points], want.points, atol=1e-9)
        if REAL_MAP.is_file():  # the figures lanelet2 reports, without virtual lines and with signs as landmarks
            self.assertEqual((len(msg.polylines), len(msg.landmarks)), (932, 21))

    def test_markers_show_every_element(self):
        markers = self.markers.markers
        self.assertEqual(markers[0].action, Marker.DELETEALL)
        strips = [m for m in markers if m.ns.startswith("polyline/")]
        labels = [m for m in markers if m.type == Marker.TEXT_VIEW_FACING]
        self.assertEqual(len(strips), len(self.expected.polylines))
        self.assertEqual(len(labels), len(self.expected.landmarks))
        self.assertTrue(all(m.header.frame_id == "map" for m in markers[1:]))
        self.assertTrue(all(m.type == Marker.LINE_STRIP for m in strips if len(m.points) >= 2))

    def test_region_service_equals_a_brute_force_search(self):
        rng = np.random.default_rng(3)
        all_xy = np.vstack([p.points[:, :2] for p in self.expected.polylines])
        centres = [m.position[:2] for m in self.expected.landmarks[:5]]
        centres += list(rng.uniform(all_xy.min(axis=0), all_xy.max(axis=0), (10, 2)))
        non_empty = 0
        for centre in centres:
            for radius in (0.0, 15.0, 80.0):
                response = self.region(center=Point(centre[0], centre[1], 123.0), radius=radius).map
                polys, lms = brute_force_ids(self.expected, np.asarray(centre), radius)
                self.assertEqual([p.id for p in response.polylines], polys)
                self.assertEqual([m.id for m in response.landmarks], lms)
                self.assertEqual((response.header.frame_id, response.projection), ("map", self.expected.projection))
                non_empty += bool(polys or lms)
        self.assertGreater(non_empty, 10)

    def test_region_service_rejects_a_negative_radius(self):
        with self.assertRaises(rospy.ServiceException):
            self.region(center=Point(0.0, 0.0, 0.0), radius=-1.0)


class MapServerTypesTest(unittest.TestCase):
    """Runs after MapServerTest (see all_tests): the `types` launch argument filters the served map."""

    def test_types_argument_serves_only_those_types(self):
        types = ["stop_line", "traffic_sign"]
        origin = ["origin_latitude:=49.0", "origin_longitude:=8.4"] if MapServerTest.map_file.endswith(".osm") \
            else []
        launch = MapServerLaunch([f"map_file:={MapServerTest.map_file}", f"types:=[{', '.join(types)}]"] + origin)
        try:  # MapServerTest's server has been stopped: this is the only publisher of `map`
            msg = launch.wait_for("map", HdMap)
        finally:
            launch.stop()
        expected = load_map(MapServerTest.map_file, origin=MapServerTest.origin, types=types)
        self.assertEqual([p.id for p in msg.polylines], [p.id for p in expected.polylines])
        self.assertEqual([m.id for m in msg.landmarks], [m.id for m in expected.landmarks])
        self.assertTrue(msg.polylines and msg.landmarks)
        self.assertEqual({p.type for p in msg.polylines} | {m.type for m in msg.landmarks}, set(types))


def all_tests():
    """MapServerTest first (its server must be stopped before the types test launches another)."""
    load = unittest.defaultTestLoader.loadTestsFromTestCase
    return unittest.TestSuite([load(MapServerTest), load(MapServerTypesTest)])


if __name__ == "__main__":
    rostest.rosrun("dkff_localization", "map_server", "__main__.all_tests", sys.argv)
