"""Soak recorder: while a (simulated) drive runs, samples the localizer's RSS and CPU time from /proc together
with the measurements it has processed (~local_filters) and its output lag, then tells whether memory grew
beyond a bound or the per-measurement CPU or the lag crept up (docs/ROBUSTNESS.md)."""
import bisect
import collections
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


def counters(status):
    """Totals over the inputs of the counters that explain an excursion: measurements dropped late, gated out,
    held back (waiting), GPS re-initializations, and the inputs excluded at the moment."""
    f = status.filters
    return {"dropped_late": sum(x.dropped_late for x in f), "gated": sum(x.rejected_gate for x in f),
            "waiting": sum(x.waiting for x in f), "reinitializations": sum(x.reinitializations for x in f),
            "excluded": [x.name for x in f if x.excluded]}


def fusion_lag_s(status):
    """[s] of ROS time between the status stamp and the newest measurement fused by any local filter."""
    stamps = [f.last_stamp.to_sec() for f in status.filters if f.last_stamp.to_sec() > 0.0]
    return status.header.stamp.to_sec() - max(stamps) if stamps else float("nan")


MAX_TRUTH_GAP_S = 0.1   # [s] ground truth is interpolated between messages at most this far apart


class SoakRecorder:
    """Samples the node every period_s of wall time. rospy must be initialized by the caller."""

    def __init__(self, node="/dkff_localization", truth_topic="ground_truth/odom"):
        self.node = node
        self.lock = threading.Lock()
        self.status = None
        self.truth = collections.deque(maxlen=2000)   # (stamp [s], x, y): a few seconds of ground truth
        self.estimate = None
        self.estimates = collections.deque(maxlen=300)   # (stamp [s], x, y, horizontal stddev [m])
        self.non_finite = 0
        self.samples = []
        rospy.Subscriber(node + "/local_filters", LocalFilterStatusArray, self._on_status, queue_size=10)
        rospy.Subscriber("odometry/filtered", Odometry, self._on_estimate, queue_size=500)
        if truth_topic:
            rospy.Subscriber(truth_topic, Odometry, self._on_truth, queue_size=500)

    def _on_status(self, msg):
        with self.lock:
            self.status = msg

    def _on_truth(self, msg):
        p = msg.pose.pose.position
        with self.lock:
            self.truth.append((msg.header.stamp.to_sec(), p.x, p.y))

    def _on_estimate(self, msg):
        p = msg.pose.pose.position
        c = msg.pose.covariance
        with self.lock:
            self.estimate = msg
            self.estimates.append((msg.header.stamp.to_sec(), p.x, p.y, math.sqrt(max(c[0] + c[7], 0.0))))
            if not all(math.isfinite(v) for v in (p.x, p.y, p.z)):
                self.non_finite += 1

    def _error(self):
        """(horizontal error [m] against the ground truth interpolated at the estimate's stamp, the estimate's
        horizontal stddev [m], the estimate's stamp minus the newest ground truth stamp [s], the distance [m]
        between the newest estimate and the newest ground truth). That last one, the comparison of earlier
        versions, counts any difference of their stamps as error: metres at 10 m/s when one of the streams
        stalls on a loaded machine (docs/ROBUSTNESS.md)."""
        nan = float("nan")
        if not self.truth or not self.estimates:
            return nan, nan, nan, nan
        gap = self.estimates[-1][0] - self.truth[-1][0]
        newest = math.hypot(self.estimates[-1][1] - self.truth[-1][1], self.estimates[-1][2] - self.truth[-1][2])
        # The newest estimate the buffered truth covers.
        stamps = [x[0] for x in self.truth]
        for t, x, y, stddev in reversed(self.estimates):
            i = bisect.bisect_left(stamps, t)
            if i == len(stamps):
                continue
            if i == 0:
                break
            (t0, x0, y0), (t1, x1, y1) = self.truth[i - 1], self.truth[i]
            if t1 - t0 > MAX_TRUTH_GAP_S:   # messages lost in a stall: a straight line across a curve is no truth
                continue
            w = (t - t0) / (t1 - t0) if t1 > t0 else 0.0
            return math.hypot(x - (x0 + w * (x1 - x0)), y - (y0 + w * (y1 - y0))), stddev, gap, newest
        return nan, self.estimates[-1][3], gap, newest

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
                error_m, stddev_m, gap_s, newest_m = self._error()
                sample = {"wall_s": wall, "ros_s": rospy.get_time(), "rss_mb": rss, "cpu_s": cpu,
                          "processed": processed(status) if status else 0,
                          "lag_s": fusion_lag_s(status) if status else float("nan"),
                          "error_m": error_m, "stddev_m": stddev_m, "truth_gap_s": gap_s,
                          "newest_distance_m": newest_m,
                          "non_finite": self.non_finite}
                if status:
                    sample.update(counters(status))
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


def _fraction(flags):
    flags = list(flags)
    return sum(1 for f in flags if f) / len(flags) if flags else float("nan")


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
        # A stall shows here: the output is extrapolated for as long (docs/ROBUSTNESS.md, Soak).
        "lag_s_max": max((s["lag_s"] for s in steady if math.isfinite(s["lag_s"])), default=float("nan")),
        "error_m_median": _median(s["error_m"] for s in steady),
        "error_m_max": max((s["error_m"] for s in steady if math.isfinite(s["error_m"])), default=float("nan")),
        "samples_over_1_5_m": sum(1 for s in steady if s["error_m"] > 1.5),
        "newest_distance_over_1_5_m": sum(1 for s in steady if s.get("newest_distance_m", 0.0) > 1.5),
        # Outside the estimate's own 3-sigma bound (the horizontal stddev; samples without a comparison skipped).
        "outside_3_sigma_fraction": _fraction(s.get("error_m", float("nan")) > 3.0 * s.get("stddev_m", float("inf"))
                                              for s in steady if math.isfinite(s.get("error_m", float("nan")))),
        # Over the second half of the steady run: the first minutes of a drive still fill the allocator's
        # arenas and the map regions of the route (docs/ROBUSTNESS.md), a growth that levels off.
        "rss_growth_fraction": (half[-1]["rss_mb"] - half[0]["rss_mb"]) / half[0]["rss_mb"]
        if half[0]["rss_mb"] > 0 else float("nan"),
        "non_finite": samples[-1]["non_finite"],
    }


def check(summary, max_growth_mb, max_cpu_ratio=1.5, max_lag_increase_s=0.1, max_error_m=None,
          max_outside_3_sigma=None, max_rss_growth_fraction=None, max_cpu_p50_ratio=None):
    """Failed conditions (empty = the soak passed). The bounds given as None are not checked."""
    s = summary
    failures = []
    if max_error_m is not None and not s["error_m_max"] <= max_error_m:
        failures.append("%d samples more than %.2f m off (max %.2f m)" % (s["samples_over_1_5_m"], max_error_m,
                                                                        s["error_m_max"]))
    if max_outside_3_sigma is not None and not s["outside_3_sigma_fraction"] <= max_outside_3_sigma:
        failures.append("%.2f %% of the samples outside their 3-sigma bound" % (100 * s["outside_3_sigma_fraction"]))
    if max_rss_growth_fraction is not None and not s["rss_growth_fraction"] <= max_rss_growth_fraction:
        failures.append("RSS grew by %.1f %%" % (100 * s["rss_growth_fraction"]))
    p50 = s["cpu_ms_p50_by_quarter"]
    if max_cpu_p50_ratio is not None and not p50[-1] <= max_cpu_p50_ratio * p50[0] + 0.005:
        failures.append("CPU per measurement (p50) went from %.4f to %.4f ms" % (p50[0], p50[-1]))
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
