"""Writes a simulator drive straight into a bag, without a roscore or ROS time (the fast path of the
evaluation: simulate, then replay with dkff_replay).

The bag has exactly the topics the simulator node publishes (docs/SIMULATOR.md), recorded as `rosbag record`
would in the root namespace: /gps/fix, /wheel/odom, /imu/data, ..., /ground_truth/odom, /tf (odom ->
base_link), /tf_static (the sensor mounts) and the HD map on /map, each at its delivery time. A feature
selection can thin the detections first (the paper's "one 3D point", "one line", "N camera points"); the
same thinned records go to an optional callback (e.g. the PCRLB, pcrlb_sim.py).
"""
from dataclasses import dataclass
from typing import Callable, Dict, Optional

import numpy as np

from dkff_localization.sim.sensors import Measurement

SENSOR_TOPICS = {
    "gps": ["/gps/fix"], "wheel_odometry": ["/wheel/odom"], "imu": ["/imu/data"],
    "steering": ["/vehicle/steering_angle"], "road_height": ["/road_height"], "lidar": ["/lidar/landmarks"],
    "camera": ["/camera/camera_info", "/camera/landmarks", "/camera/lane_lines"],
    "ground_truth": ["/ground_truth/odom"],
}


@dataclass
class FeatureSelection:
    """Keeps at most this many true detections per message (None = all; false detections are dropped
    whenever a limit is set): lidar landmarks nearest to the sensor, camera landmarks nearest to the camera,
    camera lines with the longest image segment."""
    lidar_points: Optional[int] = None
    camera_points: Optional[int] = None
    camera_lines: Optional[int] = None

    def apply(self, scenario, m):
        """A thinned copy of record m (m itself is not changed)."""
        m = Measurement(m.sensor, m.stamp, m.frame_id, dict(m.data), m.true_stamp)
        if m.sensor == "lidar" and self.lidar_points is not None:
            dets = [d for d in m.data["detections"] if d["true_id"] != 0]
            dets.sort(key=lambda d: float(np.linalg.norm(d["position"])))
            m.data["detections"] = dets[:self.lidar_points]
        elif m.sensor == "camera":
            if self.camera_points is not None and m.data.get("points") is not None:
                cam = scenario.sensor("camera")
                origin = cam.pose(scenario.trajectory.state(m.describes_s)).t
                where = dict(zip(cam.landmark_ids.tolist(), cam.landmark_positions))
                pts = [p for p in m.data["points"] if p["true_id"] != 0]
                pts.sort(key=lambda p: float(np.linalg.norm(where[p["true_id"]] - origin)))
                m.data["points"] = pts[:self.camera_points]
            if self.camera_lines is not None and m.data.get("lines") is not None:
                lines = [ln for ln in m.data["lines"] if ln["true_id"] != 0]
                lines.sort(key=lambda ln: -float(np.linalg.norm(ln["true_endpoints"][2:] - ln["true_endpoints"][:2])))
                m.data["lines"] = lines[:self.camera_lines]
        return m


def _tf_message(transforms):
    from tf2_msgs.msg import TFMessage
    return TFMessage(transforms=list(transforms))


def write_bag(scenario, path, selection: Optional[FeatureSelection] = None,
              on_measurement: Optional[Callable] = None, variants: Optional[Dict[str, FeatureSelection]] = None):
    """Simulates the whole drive into the bag at `path`. on_measurement(m) sees every (thinned) record.
    variants: extra topics, each a copy of a detection topic ("/lidar/landmarks", "/camera/landmarks",
    "/camera/lane_lines") thinned by its own selection, named by appending a suffix: {"/camera/landmarks_n2":
    FeatureSelection(camera_points=2)}. Returns {topic: message count}."""
    import rosbag
    from dkff_localization.hd_map.conversion import to_msg
    from dkff_localization.sim import node as sim_node
    from dkff_localization.sim import ros_io

    converters = {s: [(t, conv) for (_, _, conv), t in zip(sim_node.TOPICS[s], topics)]
                  for s, topics in SENSOR_TOPICS.items()}
    camera = scenario.sensor("camera")
    counts = {}
    t0 = scenario.start_time_s
    with rosbag.Bag(str(path), "w") as bag:
        def write(topic, msg, t_s):
            bag.write(topic, msg, ros_io.ros_time(t_s))
            counts[topic] = counts.get(topic, 0) + 1
        statics = [ros_io.static_transform(p, c, tr, t0) for p, c, tr in scenario.static_transforms()]
        # Recorded just before the drive starts, so that a replay has the mounts and the map first.
        write("/tf_static", _tf_message(statics), t0 - 1e-3)
        write("/map", to_msg(scenario.published_map, stamp=ros_io.ros_time(t0)), t0 - 1e-3)
        for t, m in scenario.events():
            if m is None:
                continue
            if selection is not None:
                m = selection.apply(scenario, m)
            if on_measurement is not None:
                on_measurement(m)
            stamp = t0 + m.stamp
            for topic, convert in converters.get(m.sensor, []):
                part = {"/camera/landmarks": "points", "/camera/lane_lines": "lines"}.get(topic)
                if part is not None and not getattr(camera, part + "_enabled"):
                    continue
                write(topic, convert(m, stamp), t0 + t)
            for topic, sel in (variants or {}).items():
                base = next((b for b in SENSOR_TOPICS.get(m.sensor, []) if topic.startswith(b + "_")), None)
                convert = dict(converters.get(m.sensor, [])).get(base)
                if convert is not None:
                    write(topic, convert(sel.apply(scenario, m), stamp), t0 + t)
            if m.sensor == "wheel_odometry":
                write("/tf", _tf_message([ros_io.odom_transform(m, stamp)]), t0 + t)
    return counts
