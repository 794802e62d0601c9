#!/usr/bin/env python3
"""Bad input to the running localizer (issue 7): the simulator drives the demo town under raw/, the relay
(robustness_relay.py) forwards its messages and replaces some of them by broken ones. For every case: the
node stays alive and keeps publishing, no NaN/Inf appears in odometry/filtered, the broken messages are
counted in ~local_filters (rejected_invalid / dropped_late / dropped_duplicate), warnings are throttled, and the estimate stays
within max(1.5 m, 4 sigma) of the ground truth."""
import copy
import math
import time
import unittest

import rospy
import rostest
from dkff_localization.msg import HdMap, MapPolyline
from geometry_msgs.msg import Point
from sensor_msgs.msg import NavSatFix, NavSatStatus

from robustness_common import NODE, Monitor, node_alive, wait_for
from robustness_relay import (TOPICS, Relay, duplicated, float_fields, has_items, mutated, poisoned,
                              set_field)

NAN, INF = float("nan"), float("inf")
HOSTILE = (NAN, INF, -INF)

# Float fields whose non-finite value must reject the message (or the detection); the others are fields the
# input does not use (odometry pose, IMU orientation, the GPS off-diagonal with DIAGONAL_KNOWN, ...).
MUST_REJECT = {
    "gps/fix": lambda p: p in ("latitude", "longitude", "altitude") or p in (
        "position_covariance[0]", "position_covariance[4]", "position_covariance[8]"),
    "wheel/odom": lambda p: p.startswith("twist."),
    "imu/data": None,   # the gyro and accelerometer fields the IMU input is configured to use: imu_fields()
    "vehicle/steering_angle": lambda p: True,
    "road_height": lambda p: True,
    "lidar/landmarks": lambda p: True,
    "camera/landmarks": lambda p: True,
    "camera/lane_lines": lambda p: not p.startswith("lines[0].endpoints"),
    "camera/camera_info": lambda p: p in ("P[0]", "P[5]", "P[2]", "P[6]"),
}
ARRAY_FIELD = {"lidar/landmarks": "detections", "camera/landmarks": "points", "camera/lane_lines": "lines"}
COUNTED = ("rejected_invalid", "dropped_late", "dropped_duplicate")
THROTTLE_WALL_S = 6.0   # the node's warning period (5 s of ROS time) in wall time at rate_factor 1, with margin


def imu_fields(params, model_3d):
    """MUST_REJECT of imu/data from the IMU input's parameters (defaults of config/default.yaml)."""
    gyro = params.get("use_yaw_rate", True) or params.get("use_pitch_rate", model_3d)
    accel = params.get("use_longitudinal_accel", False)
    used = (("angular_velocity",) if gyro else ()) + (("linear_acceleration",) if accel else ())
    return lambda p: p.startswith(used) if used else False


def accept_for(topic):
    return has_items(ARRAY_FIELD[topic]) if topic in ARRAY_FIELD else None


class BadInput(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("robustness_bad_input")
        cls.monitor = Monitor(truth_topic="raw/ground_truth/odom")
        cls.relay = Relay()
        cls.map = None
        rospy.Subscriber("map", HdMap, cls._on_map, queue_size=1)
        cls.map_pub = rospy.Publisher("map", HdMap, queue_size=1, latch=True)
        inputs = {i["name"]: i for i in rospy.get_param(NODE + "/inputs")}
        cls.imu_params = inputs["imu"]
        cls.must_reject = dict(MUST_REJECT, **{"imu/data": imu_fields(cls.imu_params,
                                                                      rospy.get_param(NODE + "/model") == "3d")})
        converged = wait_for(lambda: (cls.monitor.error() or (99.0,))[0] < 1.0, 240.0, 0.5)
        assert converged, "the localizer did not converge on the clean simulation: %s" % (cls.monitor.error(),)
        assert wait_for(lambda: cls.map is not None, 30.0), "no map from the map server"

    @classmethod
    def _on_map(cls, msg):
        if cls.map is None:
            cls.map = msg

    # --- the checks of every case ---------------------------------------------------------------------------
    def check_harmless(self, label):
        self.assertEqual(self.monitor.non_finite, [], "%s: non-finite numbers in odometry/filtered" % label)
        self.assertTrue(node_alive(), "%s: the localizer died" % label)
        n = self.monitor.odometry_count()
        self.assertTrue(wait_for(lambda: self.monitor.odometry_count() > n + 5, 20.0),
                        "%s: odometry/filtered stopped" % label)
        e = wait_for(self.monitor.error, 10.0)
        self.assertIsNotNone(e, label)
        self.assertLess(e[0], max(1.5, 4.0 * e[1]), "%s: estimate off by %.2f m (stddev %.2f m)" % (label, *e[:2]))

    def run_case(self, label, topic, faults, counted=0, keys=COUNTED, inputs=None, accept=None):
        """Injects `faults` on `topic`; at least `counted` of them must show up in `keys` of every input."""
        inputs = inputs or TOPICS[topic][1]
        before = {n: self.monitor.counters(n) for n in inputs}
        t0 = time.time()
        self.relay.inject(topic, faults, accept)
        self.assertTrue(wait_for(lambda: self.relay.pending(topic) == 0, 90.0), "%s: faults not sent" % label)

        def delta(name):
            c = self.monitor.counters(name)
            return sum(c[k] - before[name][k] for k in keys)
        if counted:
            ok = wait_for(lambda: all(delta(n) >= counted for n in inputs), 15.0, 0.1)
            self.assertTrue(ok, "%s: %d broken messages, counted %s in %s" % (
                label, counted, [delta(n) for n in inputs], keys))
            for n in inputs:
                # One warning per input and problem per 5 s of ROS time: an earlier case may have given it.
                recent = self.monitor.warnings_since(t0 - THROTTLE_WALL_S, "'%s'" % n)
                self.assertGreater(len(recent), 0, "%s: no warning for input %s" % (label, n))
                warnings = self.monitor.warnings_since(t0, "'%s'" % n)
                if counted >= 20:   # throttled: a few lines per problem, not one per message
                    self.assertLess(len(warnings), counted / 4, "%s: %d warnings for %d messages" % (
                        label, len(warnings), counted))
        self.check_harmless(label)

    # --- cases ---------------------------------------------------------------------------------------------
    def test_1_nan_and_inf_in_every_numeric_field(self):
        for topic in TOPICS:
            sample = self.relay.latest.get(topic)
            self.assertIsNotNone(sample, "nothing received on raw/%s" % topic)
            accept = accept_for(topic)
            if accept and not wait_for(lambda: accept(self.relay.latest[topic]), 30.0):
                self.fail("no %s message with an element to break" % topic)
            fields = float_fields(self.relay.latest[topic])
            self.assertGreater(len(fields), 0, topic)
            used = [f for f in fields if self.must_reject[topic](f)]
            unused = [f for f in fields if not self.must_reject[topic](f)]
            self.run_case("non-finite %s (%d fields)" % (topic, len(used)), topic,
                          [poisoned(f, v) for f in used for v in HOSTILE], counted=len(used) * len(HOSTILE),
                          accept=accept)
            if unused:  # fields the input ignores: harmless, whether used or rejected
                self.run_case("non-finite unused fields of %s" % topic, topic,
                              [poisoned(f, v) for f in unused for v in HOSTILE], accept=accept)

    def test_2_covariances(self):
        zero = lambda n: [0.0] * (n * n)  # noqa: E731
        neg = lambda n: [(-2.0 if i % (n + 1) == 0 else 0.0) for i in range(n * n)]  # noqa: E731 (-1: unknown)
        asym = lambda n: [(1.0 if i % (n + 1) == 0 else (0.5 if i == 1 else 0.0)) for i in range(n * n)]  # noqa
        nonpd = lambda n: [(1.0 if i % (n + 1) == 0 else 2.0) for i in range(n * n)]  # noqa: E731
        unknown = lambda n: [-1.0] + [0.0] * (n * n - 1)  # noqa: E731

        def cov(field, values, extra=None):
            def edit(msg):
                set_list(msg, field, values)
                if extra:
                    extra(msg)
            return mutated(edit)
        known = lambda m: setattr(m, "position_covariance_type", NavSatFix.COVARIANCE_TYPE_KNOWN)  # noqa
        cases = [  # topic, field, size, {kind: counted?}
            ("gps/fix", "position_covariance", 3, {"zero": False, "neg": True, "asym": True, "nonpd": True,
                                                   "unknown": True}, known),
            ("wheel/odom", "twist.covariance", 6, {"zero": False, "neg": True, "asym": True, "nonpd": True,
                                                   "unknown": False}, None),
            ("imu/data", "angular_velocity_covariance", 3, {"zero": False, "neg": True, "asym": True,
                                                            "nonpd": True, "unknown": True}, None),
            ("lidar/landmarks", "detections[0].covariance", 3, {"zero": True, "neg": True, "asym": True,
                                                                "nonpd": True}, None),
            ("camera/landmarks", "points[0].covariance", 2, {"zero": True, "neg": True, "asym": True,
                                                             "nonpd": True}, None),
            ("camera/lane_lines", "lines[0].covariance", 2, {"zero": True, "neg": True, "asym": True,
                                                             "nonpd": True}, None),
        ]
        if self.imu_params.get("use_longitudinal_accel", False):   # an unused field's covariance is ignored
            cases.append(("imu/data", "linear_acceleration_covariance", 3, {"neg": True, "asym": True,
                                                                            "nonpd": True, "unknown": True}, None))
        makers = {"zero": zero, "neg": neg, "asym": asym, "nonpd": nonpd, "unknown": unknown}
        for topic, field, n, kinds, extra in cases:
            for kind, rejected in kinds.items():
                self.run_case("%s %s covariance" % (topic, kind), topic, [cov(field, makers[kind](n), extra)] * 3,
                              counted=3 if rejected else 0, accept=accept_for(topic))
        for topic, field in (("vehicle/steering_angle", "variance"), ("road_height", "variance")):
            for v in (0.0, -1.0):
                self.run_case("%s variance %g" % (topic, v), topic, [poisoned(field, v)] * 3, counted=3)
        gps_unknown = mutated(lambda m: setattr(m, "position_covariance_type", NavSatFix.COVARIANCE_TYPE_UNKNOWN))
        self.run_case("gps covariance type UNKNOWN (configured variance)", "gps/fix", [gps_unknown] * 3)

    def test_3_status_and_frames(self):
        no_fix = mutated(lambda m: setattr(m.status, "status", NavSatStatus.STATUS_NO_FIX))
        self.run_case("NavSatFix NO_FIX", "gps/fix", [no_fix] * 5, counted=5)
        frame = lambda f: mutated(lambda m: setattr(m.header, "frame_id", f))  # noqa: E731
        for topic in ("gps/fix", "imu/data", "lidar/landmarks", "camera/landmarks", "camera/lane_lines"):
            self.run_case("empty frame_id on %s" % topic, topic, [frame("")] * 3, counted=3,
                          accept=accept_for(topic))
            self.run_case("frame unknown to TF on %s" % topic, topic, [frame("no_such_frame")] * 3, counted=3,
                          accept=accept_for(topic))
        self.run_case("road_height in a frame other than base_link", "road_height", [frame("lidar")] * 3,
                      counted=3)
        child = mutated(lambda m: setattr(m, "child_frame_id", "no_such_frame"))
        self.run_case("odometry twist in a frame unknown to TF", "wheel/odom", [child] * 3, counted=3)
        self.run_case("odometry header frame empty (unused)", "wheel/odom", [frame("")] * 3)
        self.run_case("steering header frame empty (unused)", "vehicle/steering_angle", [frame("")] * 3)

    def test_4_stamps(self):
        def stamp(offset_s=None, absolute_s=None):
            def edit(msg):
                t = absolute_s if absolute_s is not None else msg.header.stamp.to_sec() + offset_s
                msg.header.stamp = rospy.Time.from_sec(t)
            return mutated(edit)
        for topic in ("gps/fix", "wheel/odom", "imu/data", "camera/lane_lines"):
            accept = accept_for(topic)
            self.run_case("stamp zero on %s" % topic, topic, [stamp(absolute_s=0.0)] * 3, counted=3, accept=accept)
            self.run_case("stamp far in the future on %s" % topic, topic, [stamp(offset_s=1e5)] * 3, counted=3,
                          accept=accept)
            self.run_case("stamp far in the past on %s" % topic, topic, [stamp(offset_s=-900.0)] * 3, counted=3,
                          accept=accept)
            self.run_case("stamp out of order beyond the window on %s" % topic, topic,
                          [stamp(offset_s=-2.0)] * 3, counted=3, accept=accept)
            self.run_case("duplicated message on %s" % topic, topic, [duplicated] * 3, counted=3, accept=accept)
        # A stream of late messages (each with its own stamp): one warning per 5 s, not one per message.
        self.run_case("30 IMU messages 2 s late", "imu/data", [stamp(offset_s=-2.0)] * 30, counted=30)

    def test_5_camera_info_and_detections(self):
        def zero_focal(msg):
            k, p = list(msg.K), list(msg.P)
            k[0] = k[4] = p[0] = p[5] = 0.0
            msg.K, msg.P = k, p
        self.run_case("CameraInfo with zero focal length", "camera/camera_info", [mutated(zero_focal)] * 3,
                      counted=3)
        landmark, polyline = self.elements_behind()
        self.assertIsNotNone(landmark, "no map landmark behind the vehicle")
        self.assertIsNotNone(polyline, "no map polyline behind the vehicle")

        def point_behind(msg):
            msg.points[0].map_id = landmark
        self.run_case("image point of a landmark behind the camera", "camera/landmarks",
                      [mutated(point_behind)] * 3, counted=3, accept=has_items("points"))

        def line_behind(msg):
            msg.lines[0].map_id = polyline
            msg.lines[0].endpoints = [0.0] * 4
        self.run_case("image line of a polyline behind the camera", "camera/lane_lines",
                      [mutated(line_behind)] * 3, counted=3, accept=has_items("lines"))
        for topic, field in ARRAY_FIELD.items():
            self.run_case("map_id not in the map on %s" % topic, topic,
                          [poisoned("%s[0].map_id" % field, 987654321)] * 3, counted=3, accept=has_items(field))
        ids = [mutated(lambda m, k=k: setattr(m.detections[0], "map_id", 900000 + k)) for k in range(20)]
        self.run_case("20 lidar detections with unknown, different map_ids", "lidar/landmarks", ids, counted=20,
                      accept=has_items("detections"))

    def test_6_map_messages(self):
        real = self.map
        header = lambda: copy.deepcopy(real.header)  # noqa: E731
        empty = HdMap(header=header(), projection=real.projection, origin_latitude=real.origin_latitude,
                      origin_longitude=real.origin_longitude, origin_altitude=real.origin_altitude)
        malformed = HdMap(header=header(), projection=real.projection, origin_latitude=real.origin_latitude,
                          origin_longitude=real.origin_longitude, origin_altitude=real.origin_altitude)
        malformed.polylines = [MapPolyline(id=0, type="line_thin", points=[Point(0, 0, 0), Point(1, 0, 0)]),
                               MapPolyline(id=7, type="line_thin", points=[Point(0, 0, 0)]),
                               MapPolyline(id=8, type="line_thin", points=[Point(NAN, 0, 0), Point(1, 0, 0)])]
        wrong_frame = HdMap(header=header(), projection=real.projection)
        wrong_frame.header.frame_id = "odom"
        bad_projection = HdMap(header=header(), projection="mercator", origin_latitude=NAN)
        for label, msg, warning in (("empty map", empty, None), ("malformed map", malformed, "skipped"),
                                    ("map in the wrong frame", wrong_frame, "ignored"),
                                    ("map with an unknown projection", bad_projection, "projection")):
            t0 = time.time()
            gps_before = self.monitor.counters("gps")["used"]
            self.map_pub.publish(msg)
            if warning:
                self.assertTrue(wait_for(lambda: self.monitor.warnings_since(t0, warning), 10.0),
                                "%s: no warning containing '%s'" % (label, warning))
            # GPS keeps being fused with the projection already in use.
            self.assertTrue(wait_for(lambda: self.monitor.counters("gps")["used"] > gps_before + 10, 30.0),
                            "%s: GPS no longer fused" % label)
            self.check_harmless(label)
        lines_before = self.monitor.counters("camera_lane_lines")["used"]
        self.map_pub.publish(real)
        self.assertTrue(wait_for(lambda: self.monitor.counters("camera_lane_lines")["used"] > lines_before + 20,
                                 30.0), "lane lines not used again after the real map came back")
        self.check_harmless("real map restored")

    # --- helpers -------------------------------------------------------------------------------------------
    def elements_behind(self):
        """Ids of a landmark and of a polyline at least 15 m behind the vehicle (ground truth)."""
        _, truth = self.monitor.last_pair()
        x, y, yaw = truth
        ahead = lambda p: (p.x - x) * math.cos(yaw) + (p.y - y) * math.sin(yaw)  # noqa: E731
        landmark = next((l.id for l in self.map.landmarks if ahead(l.position) < -15.0), None)
        polyline = next((p.id for p in self.map.polylines if p.points and max(ahead(q) for q in p.points) < -15.0),
                        None)
        return landmark, polyline


def set_list(msg, field, values):
    for i, v in enumerate(values):
        set_field(msg, "%s[%d]" % (field, i), v)


if __name__ == "__main__":
    rostest.rosrun("dkff_localization", "robustness_bad_input", BadInput)
