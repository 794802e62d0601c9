"""Shared pieces of the robustness rostests (imported from test/ros, not a node): a monitor of the localizer's
outputs (odometry/filtered, ~local_filters, /rosout warnings, ground truth), finite checks, and process helpers.
"""
import math
import os
import subprocess
import threading
import time
import xmlrpc.client

import rosgraph
import rospy
from catkin.find_in_workspaces import find_in_workspaces
from dkff_localization.msg import LocalFilterStatusArray
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Log

NODE = "/dkff_localization"


def odometry_finite(msg):
    """True when every number of a nav_msgs/Odometry is finite."""
    p, q, t = msg.pose.pose.position, msg.pose.pose.orientation, msg.twist.twist
    values = [p.x, p.y, p.z, q.w, q.x, q.y, q.z, t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y,
              t.angular.z]
    values += list(msg.pose.covariance) + list(msg.twist.covariance)
    return all(math.isfinite(v) for v in values)


def yaw_of(q):
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


class Monitor:
    """Everything the localizer publishes, recorded as it arrives (wall time of arrival in the records)."""

    def __init__(self, node=NODE, truth_topic="ground_truth/odom"):
        self.node = node
        self.lock = threading.Lock()
        self.odometry = []          # (wall time, msg)
        self.non_finite = []        # odometry messages with a non-finite number
        self.status = None          # last LocalFilterStatusArray
        self.status_count = 0
        self.warnings = []          # (wall time, text) of WARN/ERROR/FATAL /rosout lines of the node
        self.truth = []             # (stamp [s], x, y, yaw)
        rospy.Subscriber("odometry/filtered", Odometry, self._on_odometry, queue_size=200)
        rospy.Subscriber(node + "/local_filters", LocalFilterStatusArray, self._on_status, queue_size=50)
        rospy.Subscriber("/rosout", Log, self._on_log, queue_size=500)
        if truth_topic:
            rospy.Subscriber(truth_topic, Odometry, self._on_truth, queue_size=500)

    def _on_odometry(self, msg):
        with self.lock:
            self.odometry.append((time.time(), msg))
            if len(self.odometry) > 20000:
                del self.odometry[:10000]
            if not odometry_finite(msg):
                self.non_finite.append(msg)

    def _on_status(self, msg):
        with self.lock:
            self.status = msg
            self.status_count += 1

    def _on_log(self, msg):
        if msg.name == self.node and msg.level >= Log.WARN:
            with self.lock:
                self.warnings.append((time.time(), msg.msg))

    def _on_truth(self, msg):
        p = msg.pose.pose.position
        with self.lock:
            self.truth.append((msg.header.stamp.to_sec(), p.x, p.y, yaw_of(msg.pose.pose.orientation)))
            if len(self.truth) > 20000:
                del self.truth[:10000]

    def clear_truth(self):
        """Forgets the ground truth (a new simulation restarts the clock: old stamps would repeat)."""
        with self.lock:
            self.truth = []

    # --- queries -------------------------------------------------------------------------------------------
    def counters(self, name):
        """The ~local_filters entry of input `name` as a dict (None before the first status)."""
        with self.lock:
            if self.status is None:
                return None
            for f in self.status.filters:
                if f.name == name:
                    return {"used": f.used, "rejected_gate": f.rejected_gate,
                            "rejected_invalid": f.rejected_invalid, "dropped_late": f.dropped_late,
                            "dropped_duplicate": f.dropped_duplicate, "waiting": f.waiting,
                            "excluded": f.excluded, "last_stamp": f.last_stamp.to_sec(), "nis": f.nis}
        return None

    def last_odometry(self):
        with self.lock:
            return self.odometry[-1] if self.odometry else (None, None)

    def odometry_count(self):
        with self.lock:
            return len(self.odometry)

    def warnings_since(self, wall_t, containing=""):
        with self.lock:
            return [w for t, w in self.warnings if t >= wall_t and containing in w]

    def truth_at(self, stamp_s):
        """Ground truth (x, y, yaw) nearest to stamp_s (within 0.05 s), else None."""
        with self.lock:
            best = min(self.truth, key=lambda r: abs(r[0] - stamp_s), default=None)
        if best is None or abs(best[0] - stamp_s) > 0.05:
            return None
        return best[1:]

    def last_pair(self):
        """(estimate, truth (x, y, yaw)) of the newest estimate with a ground truth within 0.03 s of its stamp (the
        truth may arrive a little after the estimate), or (None, None)."""
        with self.lock:
            recent = [m for _, m in self.odometry[-90:]]
            truth = list(self.truth[-200:])
        for odom in reversed(recent):
            stamp = odom.header.stamp.to_sec()
            best = min(truth, key=lambda r: abs(r[0] - stamp), default=None)
            if best is not None and abs(best[0] - stamp) <= 0.03:
                return odom, best[1:]
        return None, None

    def error(self):
        """(horizontal error [m], horizontal stddev [m], stamp [s]) of last_pair(), or None."""
        odom, truth = self.last_pair()
        if odom is None:
            return None
        p, c = odom.pose.pose.position, odom.pose.covariance
        return math.hypot(p.x - truth[0], p.y - truth[1]), math.sqrt(max(c[0] + c[7], 0.0)), odom.header.stamp.to_sec()


def wait_for(predicate, timeout_s, period_s=0.05):
    """Polls predicate() on the wall clock until it is true or timeout_s passes; returns its last value."""
    deadline = time.time() + timeout_s
    value = predicate()
    while not value and time.time() < deadline and not rospy.is_shutdown():
        time.sleep(period_s)
        value = predicate()
    return value


def node_pid(name=NODE):
    """The process id of a ROS node (through its XML-RPC API)."""
    master = rosgraph.Master("/robustness")
    uri = master.lookupNode(name)
    code, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/robustness")
    return pid if code == 1 else None


def node_alive(name=NODE):
    try:
        pid = node_pid(name)
    except Exception:
        return False
    return pid is not None and os.path.exists("/proc/%d" % pid)


def executable(package, name):
    """Path of a package's executable in the workspaces (faster than rosrun, whose `find` walks the package)."""
    found = find_in_workspaces(["libexec"], project=package, path=name, first_match_only=True)
    if not found:
        raise RuntimeError("%s/%s not found in the workspaces" % (package, name))
    return found[0]


def stop(process, timeout_s=10.0):
    """Ends a process this test started: SIGTERM, and SIGKILL when it has not exited within timeout_s (a
    rospy node can take longer than that to shut down on a loaded machine; cleanup must not fail the test)."""
    if process.poll() is not None:
        return
    process.terminate()
    try:
        process.wait(timeout_s)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()


def rosrun(*args, **kwargs):
    """Starts an executable of dkff_localization with arguments, or `rosrun <package> <name> ...`; returns the
    Popen (stdout and stderr together, text)."""
    if args[0] == "rosrun":
        cmd = [executable(args[1], args[2])] + list(args[3:])
    else:
        cmd = [executable("dkff_localization", args[0])] + list(args[1:])
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kwargs)
