"""A fault-injecting relay between the simulator (publishing under raw/) and the localizer: every simulator
message is forwarded unchanged unless a fault is queued for its topic, in which case the fault replaces (or
drops, duplicates, delays) that message. Bad input therefore never adds measurements: the localizer loses at
most the messages that were broken, as it would with a broken sensor. Also enumerates the float fields of a
message for the NaN/Inf cases."""
import copy
import threading

import rospy
from dkff_localization.msg import (ImageLineArray, ImagePointArray, PointDetectionArray, RoadHeight,
                                   SteeringAngle)
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, Imu, NavSatFix

# topic -> (type, localizer input names fed by it)
TOPICS = {
    "gps/fix": (NavSatFix, ["gps"]),
    "wheel/odom": (Odometry, ["wheel_odometry"]),
    "imu/data": (Imu, ["imu"]),
    "vehicle/steering_angle": (SteeringAngle, ["steering"]),
    "road_height": (RoadHeight, ["road_height"]),
    "lidar/landmarks": (PointDetectionArray, ["lidar_landmarks"]),
    "camera/camera_info": (CameraInfo, ["camera_landmarks", "camera_lane_lines"]),
    "camera/landmarks": (ImagePointArray, ["camera_landmarks"]),
    "camera/lane_lines": (ImageLineArray, ["camera_lane_lines"]),
}


class Relay:
    """raw/<topic> -> <topic> for every topic of TOPICS, with queued faults.

    A fault is a function msg -> list of messages to publish instead (empty = drop, two = duplicate).
    `accept(msg)`, when given with a fault, chooses which raw message the fault applies to (e.g. one with at
    least one detection); the others pass unchanged meanwhile.
    """

    def __init__(self, raw_ns="raw", topics=TOPICS):
        self.lock = threading.Lock()
        self.faults = {t: [] for t in topics}
        self.latest = {}
        self.paused = set()           # topics whose messages are dropped (sensor dropout)
        self.rewrites = {}            # topic -> fn(msg) applied to every message (a persistent fault)
        self.forwarded = {t: 0 for t in topics}
        self.pubs = {t: rospy.Publisher(t, cls, queue_size=100) for t, (cls, _) in topics.items()}
        self.subs = [rospy.Subscriber("%s/%s" % (raw_ns, t), cls, self._callback, callback_args=t,
                                      queue_size=200, tcp_nodelay=True)
                     for t, (cls, _) in topics.items()]

    def _callback(self, msg, topic):
        with self.lock:
            self.latest[topic] = msg
            if topic in self.paused:
                return
            queue = self.faults[topic]
            fault = None
            if queue and (queue[0][1] is None or queue[0][1](msg)):
                fault = queue.pop(0)[0]
            rewrite = self.rewrites.get(topic)
        if rewrite is not None:
            msg = copy.deepcopy(msg)
            rewrite(msg)
        out = [msg] if fault is None else fault(copy.deepcopy(msg))
        for m in out:
            self.pubs[topic].publish(m)
        with self.lock:
            self.forwarded[topic] += len(out)

    def inject(self, topic, faults, accept=None):
        with self.lock:
            self.faults[topic].extend((f, accept) for f in faults)

    def pending(self, topic=None):
        with self.lock:
            if topic:
                return len(self.faults[topic])
            return sum(len(q) for q in self.faults.values())

    def set_rewrite(self, topic, fn):
        """Applies fn(msg) (in place) to every later message of topic; None stops it."""
        with self.lock:
            if fn is None:
                self.rewrites.pop(topic, None)
            else:
                self.rewrites[topic] = fn

    def pause(self, topic, paused=True):
        with self.lock:
            (self.paused.add if paused else self.paused.discard)(topic)


def float_fields(msg, prefix=""):
    """Paths of every float64 number in a message, e.g. 'twist.covariance[3]', 'detections[0].position.x'
    (array-of-message fields: their first element only)."""
    paths = []
    for name, kind in zip(msg.__slots__, msg._slot_types):
        value = getattr(msg, name)
        path = prefix + name
        if kind == "float64":
            paths.append(path)
        elif kind.startswith("float64["):
            paths += ["%s[%d]" % (path, i) for i in range(len(value))]
        elif kind.endswith("[]") and value and hasattr(value[0], "__slots__"):
            paths += float_fields(value[0], "%s[0]." % path)
        elif hasattr(value, "__slots__") and hasattr(value, "_slot_types"):
            paths += float_fields(value, path + ".")
    return paths


def set_field(msg, path, value):
    """Sets the number at `path` (float_fields syntax) in msg."""
    parts = path.split(".")
    obj = msg
    for part in parts[:-1]:
        obj = _index(obj, part)
    last = parts[-1]
    if last.endswith("]"):
        name, index = last[:-1].split("[")
        seq = list(getattr(obj, name))
        seq[int(index)] = value
        setattr(obj, name, seq)
    else:
        setattr(obj, last, value)


def _index(obj, part):
    if part.endswith("]"):
        name, index = part[:-1].split("[")
        return getattr(obj, name)[int(index)]
    return getattr(obj, part)


def poisoned(path, value):
    """A fault that writes `value` at `path`."""
    def fault(msg):
        set_field(msg, path, value)
        return [msg]
    return fault


def mutated(fn):
    """A fault from a function that edits the message in place."""
    def fault(msg):
        fn(msg)
        return [msg]
    return fault


def duplicated(msg):
    return [msg, copy.deepcopy(msg)]


def has_items(field):
    """accept() for array messages: only messages with at least one element in `field`."""
    return lambda msg: len(getattr(msg, field)) > 0
