"""Soak recorder: while a (simulated) drive runs, samples the localizer's RSS and CPU time from /proc together
with the measurements it has processed (~local_filters) and its output lag, then tells whether memory grew
beyond a bound or the per-measurement CPU or the lag crept up (docs/ROBUSTNESS.md)."""
import json
import math
import statistics
import threading
import time

import rosgraph
import rospy
from dkff_localization.msg import LocalFilterStatusArray
from nav_msgs.msg import Odometry

from .process_stats import ProcessSampler, node_pid


def processed(status):
    """Measurements the localizer has handled so far: used, gated out, invalid or late, over all inputs."""
    return sum(f.used + f.rejected_gate + f.rejected_invalid + f.dropped_late for f in status.filters)


def fusion_lag_s(status):
    """[s] of ROS time between the status stamp and the newest measurement fused by any local filter."""
    stamps = [f.last_stamp.to_sec() for f in status.filters if f.last_stamp.to_sec() > 0.0]
    return status.header.stamp.to_sec() - max(stamps) if stamps else float("nan")


class SoakRecorder:
    """Samples the node every period_s of wall time. rospy must be initialized by the caller."""

    def __init__(self, node="/dkff_localization", truth_topic="ground_truth/odom"):
        self.node = node
        self.lock = threading.Lock()
        self.status = None
        self.truth = None
        self.estimate = None
        self.non_finite = 0
        self.samples = []
        rospy.Subscriber(node + "/local_filters", LocalFilterStatusArray, self._on_status, queue_size=10)
        rospy.Subscriber("odometry/filtered", Odometry, self._on_estimate, queue_size=10)
        if truth_topic:
            rospy.Subscriber(truth_topic, Odometry, self._on_truth, queue_size=10)

    def _on_status(self, msg):
        with self.lock:
            self.status = msg

    def _on_truth(self, msg):
        with self.lock:
            self.truth = msg

    def _on_estimate(self, msg):
        p = msg.pose.pose.position
        with self.lock:
            self.estimate = msg
            if not all(math.isfinite(v) for v in (p.x, p.y, p.z)):
                self.non_finite += 1

    def _error_m(self):
        if self.truth is None or self.estimate is None:
            return float("nan")
        a, b = self.estimate.pose.pose.position, self.truth.pose.pose.position
        return math.hypot(a.x - b.x, a.y - b.y)   # stamps differ by < 1/30 s: a few dm at 10 m/s, for trends

    def run(self, done, period_s=2.0, wait_node_s=120.0):
        """Samples until done() is true or the node exits. Returns the samples (list of dicts)."""
        deadline = time.monotonic() + wait_node_s
        pid = None
        while pid is None and time.monotonic() < deadline and not rospy.is_shutdown():
            try:
                pid = node_pid(rosgraph.Master("/soak_recorder"), self.node)
            except Exception:
                time.sleep(0.5)
        if pid is None:
            raise RuntimeError("node %s not found" % self.node)
        sampler = ProcessSampler(pid)
        while not done() and sampler.alive() and not rospy.is_shutdown():
            wall, rss, cpu = sampler.sample()
            with self.lock:
                status = self.status
                sample = {"wall_s": wall, "ros_s": rospy.get_time(), "rss_mb": rss, "cpu_s": cpu,
                          "processed": processed(status) if status else 0,
                          "lag_s": fusion_lag_s(status) if status else float("nan"),
                          "error_m": self._error_m(), "non_finite": self.non_finite}
            self.samples.append(sample)
            time.sleep(period_s)
        return self.samples


def _quarters(samples):
    n = len(samples)
    return [samples[i * n // 4:(i + 1) * n // 4 + 1] for i in range(4)]


def _cpu_ms_per_measurement(window):
    d_meas = window[-1]["processed"] - window[0]["processed"]
    d_cpu = window[-1]["cpu_s"] - window[0]["cpu_s"]
    return 1000.0 * d_cpu / d_meas if d_meas > 0 else float("nan")


def _interval_cpu_ms(window):
    """[ms] CPU per measurement of each sampling interval of a window (intervals without measurements skipped)."""
    out = []
    for a, b in zip(window, window[1:]):
        d_meas = b["processed"] - a["processed"]
        if d_meas > 0:
            out.append(1000.0 * (b["cpu_s"] - a["cpu_s"]) / d_meas)
    return out


def _percentile(values, q):
    values = sorted(values)
    if not values:
        return float("nan")
    return values[min(len(values) - 1, int(round(q / 100.0 * (len(values) - 1))))]


def _median(values):
    values = [v for v in values if math.isfinite(v)]
    return statistics.median(values) if values else float("nan")


def analyze(samples, warmup_fraction=0.15):
    """Summary figures of a soak; the first warmup_fraction of the samples (start-up, map loading) is skipped."""
    if len(samples) < 8:
        raise ValueError("too few samples (%d) for a soak analysis" % len(samples))
    steady = samples[int(len(samples) * warmup_fraction):]
    q = _quarters(steady)
    ros_span = steady[-1]["ros_s"] - steady[0]["ros_s"]
    wall_span = steady[-1]["wall_s"] - steady[0]["wall_s"]
    half = steady[len(steady) // 2:]
    return {
        "samples": len(samples),
        # From the first /clock on (samples before it have ROS time 0).
        "simulated_s": samples[-1]["ros_s"] - next((x["ros_s"] for x in samples if x["ros_s"] > 0.0), 0.0),
        "wall_s": samples[-1]["wall_s"] - samples[0]["wall_s"],
        "rate_factor": ros_span / wall_span if wall_span > 0 else float("nan"),
        "processed": samples[-1]["processed"],
        "rss_start_mb": steady[0]["rss_mb"],
        "rss_end_mb": steady[-1]["rss_mb"],
        "rss_max_mb": max(s["rss_mb"] for s in steady),
        "rss_growth_mb": steady[-1]["rss_mb"] - steady[0]["rss_mb"],
        "rss_growth_second_half_mb": half[-1]["rss_mb"] - half[0]["rss_mb"],
        "cpu_ms_per_measurement_first": _cpu_ms_per_measurement(q[0]),
        "cpu_ms_per_measurement_last": _cpu_ms_per_measurement(q[-1]),
        "cpu_fraction": (steady[-1]["cpu_s"] - steady[0]["cpu_s"]) / wall_span if wall_span > 0 else float("nan"),
        # Per sampling interval (period_s of wall time), per quarter of the steady run: the spread over time.
        "cpu_ms_p50_by_quarter": [_percentile(_interval_cpu_ms(w), 50) for w in q],
        "cpu_ms_p99_by_quarter": [_percentile(_interval_cpu_ms(w), 99) for w in q],
        "rss_mb_by_quarter": [w[-1]["rss_mb"] for w in q],
        "lag_s_first": _median(s["lag_s"] for s in q[0]),
        "lag_s_last": _median(s["lag_s"] for s in q[-1]),
        "error_m_median": _median(s["error_m"] for s in steady),
        "error_m_max": max((s["error_m"] for s in steady if math.isfinite(s["error_m"])), default=float("nan")),
        "non_finite": samples[-1]["non_finite"],
    }


def check(summary, max_growth_mb, max_cpu_ratio=1.5, max_lag_increase_s=0.1):
    """Failed conditions (empty = the soak passed)."""
    s = summary
    failures = []
    if not s["rss_growth_mb"] < max_growth_mb:
        failures.append("RSS grew %.1f MB (bound %.1f MB)" % (s["rss_growth_mb"], max_growth_mb))
    first, last = s["cpu_ms_per_measurement_first"], s["cpu_ms_per_measurement_last"]
    if not (math.isfinite(first) and math.isfinite(last)):
        failures.append("no measurements processed in a quarter of the run")
    elif last > max_cpu_ratio * first + 0.005:
        failures.append("CPU per measurement crept from %.4f to %.4f ms" % (first, last))
    if not s["lag_s_last"] <= s["lag_s_first"] + max_lag_increase_s:
        failures.append("fusion lag crept from %.3f to %.3f s" % (s["lag_s_first"], s["lag_s_last"]))
    if s["non_finite"]:
        failures.append("%d non-finite estimates" % s["non_finite"])
    return failures


def save(path, samples, summary):
    with open(path, "w") as f:
        json.dump({"summary": summary, "samples": samples}, f, indent=1)
