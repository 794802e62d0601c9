#!/usr/bin/env python3
"""The multihost_* rostests (argument: the scenario): the localizer on one host, the sensors (the simulator's
demo-town drive, seed 1) on another, the map server and a consumer of the estimate on a third, as network
namespaces (multihost_harness.py). rostest's own master is not used: the hosts have their own roscore.

  nominal         accuracy of the three-host run within 5 % of the same drive on one host
  link_cut        the sensor-localizer link down for 10 s: inputs stale in /diagnostics, covariance growing,
                  output rate kept; fusion back within 2 s of the link coming up
  delay_loss      50 +- 20 ms delay and 2 % loss on the sensor link: in-order fusion, accuracy within 1.2x
  master_restart  roscore killed and restarted: the node exits non-zero within 5 s, respawn brings it back
  map_server_late the map host comes up 30 s after the localizer: GPS/odometry meanwhile, the map once it is there
"""
import json
import math
import os
import re
import sys
import threading
import time
import unittest

import rostest

from dkff_test_helpers import wait_for
from multihost_harness import Network, why_unsupported

DRIVE_START_S = 1000.0      # the simulator's start_time_s
WARMUP_S = 6.0              # [s] of the drive not scored (GPS initialization)
SENSOR_INPUTS = ("gps", "wheel_odometry", "imu", "steering", "road_height")
MAP_INPUTS = ("lidar_landmarks", "camera_landmarks", "camera_lane_lines")
ALL_INPUTS = SENSOR_INPUTS + MAP_INPUTS
OUTPUT_HZ = 30.0            # config/default.yaml frequency
DRIVE_S = 25.0              # [s] the scored drives (nominal, delay and loss)
GPS_ORIGIN = {"projection": "utm", "latitude": 49.02, "longitude": 8.43, "altitude": 0.0}


class History:
    """The consumer's JSON lines, kept in order of arrival."""

    def __init__(self):
        self.lock = threading.Lock()
        self.lines = []
        self.errors = []       # (stamp, error [m], stddev [m])
        self.relay = {}

    def add(self, line):
        with self.lock:
            if "relay_in" in line:
                self.relay = line
                return
            self.lines.append(line)
            self.errors.extend(line["errors"])

    def dump(self, path):
        with self.lock, open(path, "w") as f:
            json.dump(self.lines, f)

    def latest(self):
        with self.lock:
            return self.lines[-1] if self.lines else None

    def since(self, wall_t):
        with self.lock:
            return [ln for ln in self.lines if ln["wall"] >= wall_t]

    def rmse(self, first_stamp, last_stamp=float("inf")):
        with self.lock:
            e = [err for s, err, _ in self.errors if first_stamp <= s <= last_stamp]
        return (math.sqrt(sum(x * x for x in e) / len(e)) if e else float("nan")), len(e)

    def last_error(self):
        with self.lock:
            return self.errors[-1] if self.errors else None

    def used(self, name):
        line = self.latest()
        return line["filters"].get(name, [0])[0] if line else 0


class Drive:
    """One drive over the hosts of `net`. roles: host of each of master, clock, consumer, map, sensor,
    localizer (one host for all = the single-host run)."""

    def __init__(self, net, duration_s, sensor_ns="", respawn=False, map_server=True):
        self.net, self.duration_s = net, duration_s
        self.history = History()
        self.roles = {r: (r if r in net.hosts else next(iter(net.hosts))) for r in ("sensor", "localizer", "map")}
        self.sensor_ns = sensor_ns
        self.respawn = respawn
        self.start_map = map_server
        self.clock_host = net.master
        self.consumer_host = self.roles["map"]
        self.simulator = self.localizer = None

    def host(self, role):
        return self.roles[role]

    def bring_up(self):
        net = self.net
        net.start_master()
        self.start_infrastructure()
        self.localizer = net.start_localizer(self.host("localizer"), respawn=self.respawn)
        self.localizer_start = time.time()
        if self.start_map:
            net.start_map_server(self.host("map"))
        assert wait_for(self.localizer_ready, 90.0, 0.1), "the localizer did not come up:\n" + net.logs()
        self.start_sensors()

    def start_infrastructure(self):
        """Parameters, the clock relay and the consumer on the current master."""
        # The consumer reads the fused counts from ~local_filters: at 10 Hz the time fusion resumes after the link
        # cut is measured to 0.1 s, at the default 2 Hz only to 0.5 s.
        self.net.load_localizer_params(gps_origin=GPS_ORIGIN, local_filters_frequency=10.0)
        self.net.start_agent(self.clock_host, "clock", "/sensor_clock")
        truth = (self.sensor_ns + "/" if self.sensor_ns else "") + "ground_truth/odom"
        self.net.start_agent(self.consumer_host, "consumer", truth, reader=self.history.add)

    def start_sensors(self, relay=None):
        self.simulator = self.net.start_simulator(self.host("sensor"), ns=self.sensor_ns, duration_s=self.duration_s)
        if relay:
            self.net.start_agent(self.host("sensor"), "relay", *[str(v) for v in relay], reader=self.history.add)

    def localizer_started_ago(self):
        return time.time() - self.localizer_start

    def localizer_ready(self):
        return self.net.master_call("lookupService", "/dkff_localization/reset") is not None

    def stamp(self):
        line = self.history.latest()
        return line["last"][0] if line and line["last"] else 0.0

    def wait_stamp(self, stamp_s, timeout_s):
        return wait_for(lambda: self.stamp() >= stamp_s, timeout_s, 0.1)

    def finish(self):
        """Waits for the drive to end; returns the RMSE [m] and sample count after the warm-up."""
        assert wait_for(lambda: not self.simulator.alive(), self.duration_s + 60.0, 0.2), "the drive did not end"
        wait_for(lambda: self.stamp() >= DRIVE_START_S + self.duration_s - 0.2, 3.0)
        self.history.dump(os.path.join(self.net.dir, "consumer.json"))
        return self.history.rmse(DRIVE_START_S + WARMUP_S)


def output_rates(lines, t0, t1, window_s=1.0):
    """Estimates per second of ROS time (the node's clock: the simulator's, which a loaded machine slows down to
    0.6x of wall time) in consecutive windows of wall time [t0, t1]."""
    rates = []
    t = t0
    while t + window_s <= t1:
        inside = [ln for ln in lines if t <= ln["wall"] <= t + window_s]
        if len(inside) >= 2 and inside[-1]["ros"] > inside[0]["ros"]:
            rates.append((inside[-1]["odometry"] - inside[0]["odometry"]) / (inside[-1]["ros"] - inside[0]["ros"]))
        t += window_s
    return rates


def three_hosts(tag="a", **kwargs):
    return Network(tag=tag, **kwargs)


def single_host(tag="b"):
    return Network(hosts={"one": 1}, master="one", tag=tag)


def parallel(*functions):
    """Runs the functions at once (two drives share the machine's load alike); their results, or the first
    exception."""
    results, errors = [None] * len(functions), []

    def call(i, f):
        try:
            results[i] = f()
        except BaseException as e:  # re-raised below, in the test's thread
            errors.append(e)
    threads = [threading.Thread(target=call, args=(i, f)) for i, f in enumerate(functions)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    if errors:
        raise errors[0]
    return results


class MultiHost(unittest.TestCase):
    scenario = None

    def setUp(self):
        reason = why_unsupported()
        if reason:
            self.skipTest(reason)
        self.figures = {}

    def tearDown(self):
        if self.figures:
            print("multihost_%s figures: %s" % (self.scenario, self.figures))

    def drive(self, net, duration_s, **kwargs):
        d = Drive(net, duration_s, **kwargs)
        d.bring_up()
        return d

    def check_clean(self, d, label):
        line = d.history.latest()
        self.assertIsNotNone(line, label + ": the consumer received nothing")
        self.assertEqual(line["non_finite"], 0, label + ": non-finite numbers in odometry/filtered")
        self.assertNotIn("process has died", d.localizer.output(), label + ": the localizer died")

    # --- scenarios -------------------------------------------------------------------------------------------
    def test_scenario(self):
        getattr(self, "scenario_" + self.scenario)()

    def plain_drive(self, network, label, duration_s=DRIVE_S):
        with network as net:
            d = self.drive(net, duration_s)
            result = d.finish()
            self.check_clean(d, label)
        return result

    def scenario_nominal(self):
        (single, n1), (multi, n3) = parallel(lambda: self.plain_drive(single_host(), "single host"),
                                             lambda: self.plain_drive(three_hosts(), "three hosts"))
        self.figures.update(single_rmse_m=round(single, 4), multi_rmse_m=round(multi, 4), samples=(n1, n3))
        self.assertGreater(min(n1, n3), 0.8 * OUTPUT_HZ * (DRIVE_S - WARMUP_S), "estimates missing: %s" % self.figures)
        self.assertLess(single, 0.5, self.figures)
        # No worse across hosts: within 5 % or 3 mm of the single host (two live runs of a cm-level drive differ
        # by a few mm with the message timing alone: the online calibration states converge along its path).
        self.assertLessEqual(multi, max(1.05 * single, single + 0.003), "three hosts vs one: %s" % self.figures)

    def scenario_link_cut(self):
        with three_hosts() as net:
            # TCP backs off exponentially while the link is down: the first retransmission after the cut can come
            # seconds after the link is back. A sensor host caps it (Linux >= 6.15; docs/ROBUSTNESS.md).
            if os.path.exists("/proc/sys/net/ipv4/tcp_rto_max_ms") and not os.environ.get("DKFF_MULTIHOST_NO_RTO_MAX"):
                net.sysctl("sensor", "net.ipv4.tcp_rto_max_ms", 1000)
            d = self.drive(net, 40.0)
            self.assertTrue(d.wait_stamp(DRIVE_START_S + 10.0, 60.0), "no estimate:\n" + net.logs())
            before = d.history.latest()
            stddev_before = before["last"][1]
            used_before = {n: d.history.used(n) for n in SENSOR_INPUTS}
            t_cut = time.time()
            net.set_link("sensor", "localizer", False)
            stale_at = {}

            def all_stale():
                line = d.history.latest()
                for n in SENSOR_INPUTS:
                    level, msg = line["diag"].get("input " + n, [0, ""])[:2]
                    if level >= 1 and "no messages" in msg and n not in stale_at:
                        stale_at[n] = time.time() - t_cut
                return len(stale_at) == len(SENSOR_INPUTS)
            wait_for(all_stale, 10.0 - 0.3, 0.1)
            time.sleep(max(0.0, t_cut + 10.0 - time.time()))
            during = d.history.latest()
            t_up = time.time()
            net.set_link("sensor", "localizer", True)
            ros_up = d.history.latest()["ros"]
            resumed_at = {}

            def resumed():  # in ROS time (the simulator's clock runs slower than wall time on a loaded machine)
                for n in SENSOR_INPUTS:
                    if n not in resumed_at and d.history.used(n) > used_before[n] + 0:
                        resumed_at[n] = d.history.latest()["ros"] - ros_up
                return len(resumed_at) == len(SENSOR_INPUTS)
            # "used" only counts after the link is back: the counters froze during the cut.
            used_at_up = {n: d.history.used(n) for n in SENSOR_INPUTS}
            used_before.update(used_at_up)
            wait_for(resumed, 8.0, 0.05)
            back = wait_for(lambda: (d.history.latest()["last"][1] <= 2.0 * stddev_before) and time.time(), 15.0, 0.1)
            time.sleep(max(0.0, t_up + 5.2 - time.time()))
            d.history.dump(os.path.join(net.dir, "consumer.json"))
            self.check_clean(d, "link cut")
            rates = output_rates(d.history.since(t_cut - 2.0), t_cut - 2.0, t_up + 5.0)
            # Never confidently wrong: every estimate after the link is up within 3 sigma + 0.5 m of the truth.
            after = [e for ln in d.history.since(t_up) for e in ln["errors"]]
            wrong = [(round(s, 2), round(err, 2), round(sd, 3)) for s, err, sd in after if err > 3.0 * sd + 0.5]
            self.figures.update(
                stale_after_s={n: round(v, 2) for n, v in stale_at.items()},
                stddev_m=(round(stddev_before, 3), round(during["last"][1], 3)),
                resumed_after_s={n: round(v, 2) for n, v in resumed_at.items()},
                ros_time_rate=round((d.history.latest()["ros"] - ros_up) / max(1e-3, time.time() - t_up), 2),
                stddev_back_within_2x_after_s=round(back - t_up, 2) if back else None,
                min_output_rate_hz=round(min(rates), 1) if rates else None,
                max_error_after_m=round(max(e[1] for e in after), 3) if after else None,
                confidently_wrong=(len(wrong), len(after), wrong[:3]))
            self.assertEqual(len(stale_at), len(SENSOR_INPUTS), "inputs not reported stale: %s" % self.figures)
            self.assertGreater(during["last"][1], 1.5 * stddev_before, "covariance did not grow: %s" % self.figures)
            self.assertGreater(during["last"][0], before["last"][0] + 8.0, "the estimate stopped during the cut")
            self.assertEqual(len(resumed_at), len(SENSOR_INPUTS), "fusion did not resume: %s" % self.figures)
            self.assertLessEqual(max(resumed_at.values()), 2.0, "fusion resumed too late: %s" % self.figures)
            self.assertTrue(rates and min(rates) >= 0.8 * OUTPUT_HZ, "output rate not kept: %s" % self.figures)
            self.assertTrue(back, "the covariance did not come back: %s" % self.figures)
            self.assertEqual(wrong, [], "confidently wrong after the cut: %s" % self.figures)

    def scenario_delay_loss(self):
        (nominal, _), (lossy, late, refilters) = parallel(
            lambda: self.plain_drive(three_hosts("b"), "nominal"), self.lossy_drive)
        self.figures.update(nominal_rmse_m=round(nominal, 4), lossy_rmse_m=round(lossy, 4))
        relay = self.figures["relay"]
        if relay is not None:
            self.assertTrue(0.01 <= relay["relay_dropped"] / relay["relay_in"] <= 0.03, "loss not 2 %%: %s" % relay)
        # In order: nothing dropped as late but what the relay itself held for most of out_of_order_window (0.5 s)
        # when the loaded machine starved it of CPU (counted by the relay).
        held = relay["relay_held_over_0_4_s"] if relay else 0
        self.assertLessEqual(sum(late.values()), held, "measurements dropped as late: %s" % self.figures)
        self.assertGreater(int(refilters or 0), 0, "no out-of-order arrival re-filtered: %s" % self.figures)
        self.assertLessEqual(lossy, 1.2 * nominal, "accuracy with delay and loss: %s" % self.figures)

    def lossy_drive(self):
        with three_hosts() as net:
            relay = None
            d = Drive(net, DRIVE_S, sensor_ns="")
            if not net.try_netem("sensor", "localizer", "delay 50ms 20ms loss 2%"):
                relay = (0.05, 0.02, 0.02)
                d.sensor_ns = "raw"
            d.net.start_master()
            d.start_infrastructure()
            d.localizer = net.start_localizer()
            net.start_map_server()
            self.assertTrue(wait_for(d.localizer_ready, 90.0, 0.1), net.logs())
            d.start_sensors(relay)
            # Counted from the end of the warm-up: a measurement stamped just before the initializing GPS fix
            # that arrives after it (jitter) is older than the new filter and dropped, as on one host it would
            # have been skipped as "not initialized".
            self.assertTrue(d.wait_stamp(DRIVE_START_S + WARMUP_S, 60.0), "no estimate:\n" + net.logs())
            late_before = {n: v[1] for n, v in d.history.latest()["filters"].items()}
            lossy, _ = d.finish()
            self.check_clean(d, "delay and loss")
            line = d.history.latest()
            late = {n: v[1] - late_before.get(n, 0) for n, v in line["filters"].items()}
            refilters = line["diag"].get("filter", [0, "", None, "0"])[3]
            self.figures.update(emulation="netem" if net.netem else "relay",
                                relay=d.history.relay if relay else None, dropped_late=late, refilters=refilters)
        return lossy, late, refilters

    def scenario_master_restart(self):
        with three_hosts() as net:
            d = self.drive(net, 60.0, respawn=True)
            self.assertTrue(d.wait_stamp(DRIVE_START_S + 6.0, 60.0), "no estimate:\n" + net.logs())
            pid = net.pids_of("localizer", "dkff_localization_node")[0]
            t_kill = time.time()
            net.kill_master()
            exited = wait_for(lambda: not os.path.exists("/proc/%d" % pid) and time.time(), 10.0, 0.05)
            for p in net.processes:      # the rospy nodes do not re-register either: the vehicle's bring-up
                if p is not d.localizer:  # starts them again with the master
                    p.stop()
            net.start_master()
            t_master = time.time()
            d.history = History()
            d.start_infrastructure()
            net.start_map_server()
            self.assertTrue(wait_for(d.localizer_ready, 60.0, 0.1), "not respawned:\n" + net.logs())
            d.duration_s = 25.0
            d.start_sensors()
            converged = wait_for(lambda: d.stamp() > DRIVE_START_S + 6.0 and (d.history.last_error() or
                                                                              (0, 99.0))[1] < 0.5, 60.0, 0.2)
            log = d.localizer.output()
            self.figures.update(exit_after_s=round(exited - t_kill, 2) if exited else None,
                                master_back_after_s=round(t_master - t_kill, 2),
                                fatal=[ln for ln in log.splitlines() if "ROS master" in ln][:1],
                                exit_codes=re.findall(r"process has died \[pid \d+, exit code (-?\d+)", log),
                                error_after_m=d.history.last_error())
            self.assertTrue(exited, "the localizer kept running without its master: %s" % self.figures)
            self.assertLessEqual(exited - t_kill, 5.0, "exited too late: %s" % self.figures)
            self.assertRegex(log, r"\[dkff_localization-1\] process has died \[pid %d, exit code 2," % pid,
                             "no exit code 2: %s" % self.figures)
            self.assertIn("restarting process", log, "not respawned: %s" % self.figures)
            self.assertTrue(converged, "no converged estimate after the respawn: %s\n%s" % (self.figures, net.logs()))
            self.assertEqual(d.history.latest()["non_finite"], 0)

    def scenario_map_server_late(self):
        # roscore and the clock on the localizer host; the consumer on the sensor host: the map host is the one
        # that comes up late (its links down until then).
        with three_hosts(master="localizer") as net:
            net.set_link("localizer", "map", False)
            net.set_link("sensor", "map", False)
            d = Drive(net, 60.0, map_server=False)
            d.clock_host, d.consumer_host = "localizer", "sensor"
            d.bring_up()
            t_localizer = time.time() - d.localizer_started_ago()
            self.assertTrue(d.wait_stamp(DRIVE_START_S + WARMUP_S, 60.0), "no estimate:\n" + net.logs())
            errors_before = []
            while time.time() < t_localizer + 30.0:
                self.assertEqual([d.history.used(n) for n in MAP_INPUTS], [0] * 3, "map inputs used without a map")
                e = d.history.last_error()
                if e:
                    errors_before.append(e[1])
                time.sleep(0.2)
            net.set_link("localizer", "map", True)
            net.set_link("sensor", "map", True)
            t_map = time.time()
            net.start_map_server()
            used = {n: d.history.used(n) for n in MAP_INPUTS}
            in_use = wait_for(lambda: all(d.history.used(n) > used[n] + 10 for n in MAP_INPUTS) and time.time(),
                              40.0, 0.1)
            time.sleep(5.0)
            d.history.dump(os.path.join(net.dir, "consumer.json"))
            self.check_clean(d, "map server late")
            after = [err for s, err, _ in d.history.errors if s >= d.history.errors[-1][0] - 5.0]
            self.figures.update(max_error_before_map_m=round(max(errors_before), 3) if errors_before else None,
                                map_used_after_s=round(in_use - t_map, 2) if in_use else None,
                                max_error_last_5_s_m=round(max(after), 3) if after else None)
            self.assertTrue(errors_before and max(errors_before) < 3.0, "GPS/odometry only: %s" % self.figures)
            self.assertTrue(in_use, "the map was not used once it appeared: %s" % self.figures)
            self.assertLess(max(after), 0.5, "not accurate with the map: %s" % self.figures)


if __name__ == "__main__":
    MultiHost.scenario = sys.argv[1] if len(sys.argv) > 1 and not sys.argv[1].startswith("-") else "nominal"
    rostest.rosrun("dkff_localization", "multihost_" + MultiHost.scenario, MultiHost)
