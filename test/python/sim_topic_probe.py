#!/usr/bin/env python3
"""Test helper: records what the simulator publishes (counts, stamps, sample values) into a JSON file.

Usage: sim_topic_probe.py OUT.json WALL_TIMEOUT_S. Stops when /clock has not advanced for 2 s of wall time
after it started, or at the timeout.
"""
import json
import math
import sys
import time

import rospy
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, Imu, NavSatFix
from tf2_msgs.msg import TFMessage

from dkff_localization.msg import ImageLineArray, ImagePointArray, PointDetectionArray, RoadHeight, SteeringAngle

TOPICS = {"gps/fix": NavSatFix, "wheel/odom": Odometry, "imu/data": Imu, "vehicle/steering_angle": SteeringAngle,
          "road_height": RoadHeight, "lidar/landmarks": PointDetectionArray, "camera/camera_info": CameraInfo,
          "camera/landmarks": ImagePointArray, "camera/lane_lines": ImageLineArray, "ground_truth/odom": Odometry}


def summary(msg):
    """A few values per message type, for sanity checks."""
    if isinstance(msg, NavSatFix):
        return [msg.latitude, msg.longitude, msg.altitude, msg.position_covariance[0]]
    if isinstance(msg, Odometry):
        p, t = msg.pose.pose.position, msg.twist.twist
        return [p.x, p.y, p.z, t.linear.x, t.angular.z, msg.child_frame_id]
    if isinstance(msg, Imu):
        return [msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z,
                msg.angular_velocity.z, msg.orientation_covariance[0]]
    if isinstance(msg, SteeringAngle):
        return [msg.angle, msg.variance]
    if isinstance(msg, RoadHeight):
        return [msg.distance, msg.height, msg.variance]
    if isinstance(msg, PointDetectionArray):
        return [[d.map_id, d.position.x, d.position.y, d.position.z] for d in msg.detections]
    if isinstance(msg, CameraInfo):
        return [msg.width, msg.height] + list(msg.K)
    if isinstance(msg, ImagePointArray):
        return [[p.map_id, p.u, p.v] for p in msg.points]
    if isinstance(msg, ImageLineArray):
        return [[ln.map_id, ln.rho, ln.gamma] + list(ln.endpoints) for ln in msg.lines]
    return None


def main():
    out_path, timeout_s = sys.argv[1], float(sys.argv[2])
    rospy.init_node("sim_topic_probe")
    record = {t: {"count": 0, "stamps": [], "nsecs": [], "frame_id": None, "samples": []} for t in TOPICS}
    record["clock"] = {"count": 0, "last": 0.0}
    record["tf"] = {"odom_base_link": 0}
    record["tf_static"] = []

    def on_msg(msg, topic):
        r = record[topic]
        r["count"] += 1
        r["stamps"].append(msg.header.stamp.to_sec())
        r["nsecs"].append(msg.header.stamp.nsecs)
        r["frame_id"] = msg.header.frame_id
        if len(r["samples"]) < 400:
            r["samples"].append(summary(msg))

    def on_clock(msg):
        record["clock"]["count"] += 1
        record["clock"]["last"] = msg.clock.to_sec()
        record["clock"]["wall"] = time.monotonic()

    def on_tf(msg):
        record["tf"]["odom_base_link"] += sum(t.header.frame_id == "odom" and t.child_frame_id == "base_link"
                                              for t in msg.transforms)

    def on_static(msg):
        record["tf_static"] += [[t.header.frame_id, t.child_frame_id] for t in msg.transforms]

    subs = [rospy.Subscriber(t, cls, on_msg, t, queue_size=10000) for t, cls in TOPICS.items()]
    subs += [rospy.Subscriber("/clock", Clock, on_clock, queue_size=10000),
             rospy.Subscriber("/tf", TFMessage, on_tf, queue_size=10000),
             rospy.Subscriber("/tf_static", TFMessage, on_static, queue_size=100)]
    start = time.monotonic()
    while time.monotonic() - start < timeout_s:
        wall = record["clock"].get("wall")
        if wall is not None and time.monotonic() - wall > 2.0:
            break
        time.sleep(0.1)
    record["clock"].pop("wall", None)
    with open(out_path, "w") as f:
        json.dump(record, f, default=lambda x: None if isinstance(x, float) and math.isnan(x) else x)


if __name__ == "__main__":
    main()
