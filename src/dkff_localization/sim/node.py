"""The simulator's ROS node: parameters -> Scenario, then /clock, sensor topics and TF in simulated time.

Parameters: config/simulator.yaml of the package is the default; `~config_file` (path) is merged over it, then
every private parameter (e.g. `_duration:=10`, `_seed:=3`, or a whole section loaded with <rosparam>).
The node paces itself on the wall clock (`rate_factor` x real time; 0 = as fast as possible) and publishes
/clock itself, so every other node runs with use_sim_time. It exits when `duration` is reached.
"""
import os
import sys
import time

import rospy
import tf2_ros
import yaml
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, Imu, NavSatFix

from dkff_localization import paths
from dkff_localization.msg import ImageLineArray, ImagePointArray, PointDetectionArray, RoadHeight, SteeringAngle

from . import ros_io
from .params import deep_merge

QUEUE = 200   # generous: when running faster than real time, slow subscribers should not lose messages

# sensor name -> [(topic, message type, converter)]
TOPICS = {
    "gps": [("gps/fix", NavSatFix, ros_io.nav_sat_fix)],
    "wheel_odometry": [("wheel/odom", Odometry, ros_io.wheel_odometry)],
    "imu": [("imu/data", Imu, ros_io.imu)],
    "steering": [("vehicle/steering_angle", SteeringAngle, ros_io.steering_angle)],
    "road_height": [("road_height", RoadHeight, ros_io.road_height)],
    "lidar": [("lidar/landmarks", PointDetectionArray, ros_io.point_detections)],
    "camera": [("camera/camera_info", CameraInfo, ros_io.camera_info),
               ("camera/landmarks", ImagePointArray, ros_io.image_points),
               ("camera/lane_lines", ImageLineArray, ros_io.image_lines)],
    "ground_truth": [("ground_truth/odom", Odometry, ros_io.ground_truth)],
}
CAMERA_PARTS = {"camera/landmarks": "points", "camera/lane_lines": "lines"}


package_dir = paths.package_dir


def _read_yaml(path):
    with open(path) as f:
        d = yaml.safe_load(f) or {}
    if not isinstance(d, dict):
        raise ValueError(f"{path}: the simulator configuration must be a YAML dict")
    return d


def load_config(pkg):
    """Defaults from config/simulator.yaml, then ~config_file, then the private parameters."""
    config = _read_yaml(os.path.join(pkg, "config", "simulator.yaml"))
    private = rospy.get_param("~", {})
    config_file = private.pop("config_file", "")
    if config_file:
        config = deep_merge(config, _read_yaml(config_file))
    return deep_merge(config, private)


class SimulatorNode:
    def __init__(self, scenario):
        self.scenario = scenario
        self.clock_pub = rospy.Publisher("/clock", Clock, queue_size=QUEUE)
        self.pubs = {}
        for sensor in scenario.sensors:
            for topic, msg_type, convert in TOPICS[sensor.name]:
                if topic in CAMERA_PARTS and not getattr(sensor, CAMERA_PARTS[topic] + "_enabled"):
                    continue
                self.pubs.setdefault(sensor.name, []).append(
                    (rospy.Publisher(topic, msg_type, queue_size=QUEUE), convert))
        self.tf = tf2_ros.TransformBroadcaster()
        self.static_tf = tf2_ros.StaticTransformBroadcaster()
        self.counts = {}

    def _clock(self, stamp):
        self.clock_pub.publish(Clock(clock=ros_io.ros_time(stamp)))

    def publish(self, m):
        stamp = self.scenario.start_time_s + m.stamp
        for pub, convert in self.pubs.get(m.sensor, []):
            pub.publish(convert(m, stamp))
            self.counts[pub.resolved_name] = self.counts.get(pub.resolved_name, 0) + 1
        if m.sensor == "wheel_odometry":
            self.tf.sendTransform(ros_io.odom_transform(m, stamp))

    def run(self):
        sc = self.scenario
        t0 = sc.start_time_s
        self.static_tf.sendTransform([ros_io.static_transform(p, c, tr, t0) for p, c, tr in sc.static_transforms()])
        # Let subscribers connect while the clock stands at the start time.
        wait_until = time.monotonic() + sc.start_delay_s
        while time.monotonic() < wait_until and not rospy.is_shutdown():
            self._clock(t0)
            time.sleep(0.05)
        wall0, last_clock = time.monotonic(), None
        for t, m in sc.events():
            if rospy.is_shutdown():
                break
            if sc.rate_factor > 0.0:
                delay = wall0 + t / sc.rate_factor - time.monotonic()
                if delay > 0.0:
                    time.sleep(delay)
            if last_clock is None or t > last_clock:
                self._clock(t0 + t)
                last_clock = t
            if m is not None:
                self.publish(m)
        wall = time.monotonic() - wall0
        rospy.loginfo("simulator: %.1f s simulated in %.1f s wall (%.1fx real time); messages: %s",
                      last_clock or 0.0, wall, (last_clock or 0.0) / max(wall, 1e-9),
                      ", ".join(f"{k} {v}" for k, v in sorted(self.counts.items())))


def main():
    rospy.init_node("simulator", disable_signals=False)
    try:
        from .scenario import Scenario
        pkg = package_dir()
        scenario = Scenario(load_config(pkg), package_dir=pkg)
    except Exception as e:  # every configuration, map and route problem: one clear line, no traceback
        rospy.logfatal("simulator: %s", e)
        sys.exit(1)
    for w in scenario.warnings:
        rospy.logwarn("simulator: %s", w)
    rospy.loginfo("simulator: %s, route of %d lanelets (%s %.0f m), %s for %.0f s at %s x real time",
                  scenario.map_file, len(scenario.route_lanelets), "a loop of" if scenario.route_closed else "open,",
                  scenario.route_length_m, ", ".join(s.name for s in scenario.sensors), scenario.duration_s,
                  scenario.rate_factor or "max")
    SimulatorNode(scenario).run()
