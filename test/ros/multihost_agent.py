#!/usr/bin/env python3
"""The helper nodes of the multihost_* rostests, one per role, run inside a host's network namespace:

  clock IN          republishes rosgraph_msgs/Clock from IN on /clock (ROS time from the map host, as a
                    vehicle's synchronized clock: it does not travel over the sensor link)
  relay DELAY JITTER LOSS
                    the sensor link's delay and loss where the kernel has no netem: every simulator topic
                    raw/<t> -> <t>, each message delayed by DELAY +- JITTER [s] (uniform, independently, so they
                    can overtake each other as netem's jitter does) or dropped with probability LOSS
  consumer TRUTH    a client of the localizer on another host: prints one JSON line every 0.2 s of wall time
                    with what arrived since the last line (estimate errors against the ground truth on TRUTH,
                    interpolated at the estimate's stamp), the /diagnostics levels and the ~local_filters counts
"""
import bisect
import heapq
import json
import math
import random
import sys
import threading
import time

import rospy
from diagnostic_msgs.msg import DiagnosticArray
from dkff_localization.msg import LocalFilterStatusArray
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock

from robustness_common import odometry_finite
from robustness_relay import TOPICS


def clock_relay(source):
    pub = rospy.Publisher("/clock", Clock, queue_size=10)
    rospy.Subscriber(source, Clock, pub.publish, queue_size=10, tcp_nodelay=True)
    rospy.spin()


def lossy_relay(delay_s, jitter_s, loss):
    rng = random.Random(7)
    heap, cond = [], threading.Condition()
    counts = {"in": 0, "dropped": 0, "held_over_0_4_s": 0, "max_hold_s": 0.0}
    pubs = {t: rospy.Publisher(t, cls, queue_size=200) for t, (cls, _) in TOPICS.items()}

    def on_message(msg, topic):
        with cond:
            counts["in"] += 1
            if rng.random() < loss:
                counts["dropped"] += 1
                return
            now = time.time()
            due = now + max(0.0, delay_s + rng.uniform(-jitter_s, jitter_s))
            heapq.heappush(heap, (due, counts["in"], topic, msg, now))
            cond.notify()

    for t, (cls, _) in TOPICS.items():
        rospy.Subscriber("raw/" + t, cls, on_message, callback_args=t, queue_size=200, tcp_nodelay=True)
    last_report = time.time()
    while not rospy.is_shutdown():
        with cond:
            while heap and heap[0][0] <= time.time():
                _, _, topic, msg, received = heapq.heappop(heap)
                pubs[topic].publish(msg)
                hold_s = time.time() - received   # more than the delay when this process was starved of CPU
                counts["max_hold_s"] = max(counts["max_hold_s"], round(hold_s, 3))
                counts["held_over_0_4_s"] += hold_s > 0.4
            cond.wait(min(0.005, max(0.0, heap[0][0] - time.time())) if heap else 0.05)
        if time.time() - last_report > 1.0:
            last_report = time.time()
            print(json.dumps(dict(("relay_" + k, v) for k, v in counts.items())), flush=True)


class Consumer:
    def __init__(self, truth_topic):
        self.lock = threading.Lock()
        self.truth_t, self.truth_xy = [], []    # sorted by stamp
        self.pending = []                      # (stamp, x, y, stddev) waiting for the truth after them
        self.errors = []
        self.odometry = 0
        self.non_finite = 0
        self.last = None                       # (stamp, stddev) of the newest estimate
        self.diag = {}
        self.filters = {}
        rospy.Subscriber("odometry/filtered", Odometry, self.on_odometry, queue_size=100, tcp_nodelay=True)
        rospy.Subscriber(truth_topic, Odometry, self.on_truth, queue_size=200, tcp_nodelay=True)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diagnostics, queue_size=20)
        rospy.Subscriber("dkff_localization/local_filters", LocalFilterStatusArray, self.on_filters, queue_size=20)

    def on_truth(self, msg):
        t, p = msg.header.stamp.to_sec(), msg.pose.pose.position
        with self.lock:
            if self.truth_t and t < self.truth_t[-1] - 1.0:   # a new drive: forget the old one
                self.truth_t, self.truth_xy = [], []
            self.truth_t.append(t)
            self.truth_xy.append((p.x, p.y))
            self.match()

    def on_odometry(self, msg):
        c = msg.pose.covariance
        stddev = math.sqrt(max(c[0] + c[7], 0.0)) if odometry_finite(msg) else float("nan")
        p = msg.pose.pose.position
        with self.lock:
            self.odometry += 1
            if not odometry_finite(msg):
                self.non_finite += 1
                return
            self.last = (msg.header.stamp.to_sec(), stddev)
            self.pending.append((msg.header.stamp.to_sec(), p.x, p.y, stddev))
            self.match()

    def match(self):
        """Errors of the pending estimates whose stamp the truth has passed (linear interpolation)."""
        keep = []
        for stamp, x, y, stddev in self.pending:
            i = bisect.bisect_left(self.truth_t, stamp)
            if i >= len(self.truth_t):
                keep.append((stamp, x, y, stddev))
                continue
            if i == 0 or self.truth_t[i] - self.truth_t[i - 1] > 0.1:
                continue                       # no truth around this stamp
            t0, t1 = self.truth_t[i - 1], self.truth_t[i]
            w = (stamp - t0) / (t1 - t0) if t1 > t0 else 0.0
            (x0, y0), (x1, y1) = self.truth_xy[i - 1], self.truth_xy[i]
            ex, ey = x - (x0 + w * (x1 - x0)), y - (y0 + w * (y1 - y0))
            self.errors.append((round(stamp, 4), math.hypot(ex, ey), stddev))
        self.pending = keep[-500:]
        if len(self.truth_t) > 4000:
            del self.truth_t[:2000], self.truth_xy[:2000]

    def on_diagnostics(self, msg):
        with self.lock:
            for s in msg.status:
                key = s.name.split(": ", 1)[-1]
                values = {kv.key: kv.value for kv in s.values}
                self.diag[key] = [ord(s.level) if isinstance(s.level, bytes) else int(s.level), s.message,
                                  values.get("horizontal position stddev [m]"),
                                  values.get("re-filters (out-of-order data)")]

    def on_filters(self, msg):
        with self.lock:
            for f in msg.filters:
                self.filters[f.name] = [f.used, f.dropped_late, f.rejected_gate, f.rejected_invalid]

    def report(self):
        with self.lock:
            line = {"wall": time.time(), "ros": rospy.get_time(), "odometry": self.odometry,
                    "non_finite": self.non_finite, "errors": self.errors, "last": self.last, "diag": self.diag,
                    "filters": self.filters}
            self.errors = []
            self.diag = dict(self.diag)
            self.filters = dict(self.filters)
        print(json.dumps(line), flush=True)


def main():
    role = sys.argv[1]
    rospy.init_node("multihost_" + role, disable_signals=False)
    if role == "clock":
        clock_relay(sys.argv[2])
    elif role == "relay":
        lossy_relay(float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]))
    elif role == "consumer":
        consumer = Consumer(sys.argv[2])
        while not rospy.is_shutdown():
            time.sleep(0.2)
            consumer.report()
    else:
        raise SystemExit("unknown role %s" % role)


if __name__ == "__main__":
    main()
