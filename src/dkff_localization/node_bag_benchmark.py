"""Node benchmark on a bag (scripts/benchmark_node --bag, docs/PERFORMANCE.md): the localizer node (or
nodelet) on a ROS master of its own with use_sim_time, first idle under a /clock of its own at clock_hz, then
with `rosbag play --clock -r RATE` of the bag. It reports the node process's CPU (from /proc: user + system)
idle and per input message with the idle cost taken out, the messages that did not make it (~local_filters:
dropped_queue, dropped_late, rejected_invalid), and the final odometry/filtered."""
import bisect
import json
import os
import signal
import subprocess
import time
import xmlrpc.client

import rosbag
import rosgraph
import rospy
import yaml
from dkff_localization.msg import LocalFilterStatusArray
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock

from dkff_localization.node_benchmark import cpu_s, free_port, start_localizer, stop

PLAY_DELAY_S = 1.0   # rosbag play -d: the node's subscriptions connect before the first message
SETTLE_S = 2.0       # [s] wall after the play for the node to work off its queues


def bag_inputs(bag_path, topics):
    """(number of messages on `topics`, start [s], end [s]) of the bag."""
    with rosbag.Bag(bag_path) as bag:
        info = bag.get_type_and_topic_info().topics
        present = [t for t in info if t.lstrip("/") in {x.lstrip("/") for x in topics}]
        return (sum(info[t].message_count for t in present), bag.get_start_time(), bag.get_end_time())


def config_topics(config_paths):
    """The input topics (and CameraInfo topics) of the configuration files, the last `inputs` list winning."""
    inputs = []
    for path in config_paths:
        with open(path) as f:
            tree = yaml.safe_load(f) or {}
        inputs = tree.get("inputs", inputs)
    return [i["topic"] for i in inputs] + [i["camera_info_topic"] for i in inputs if "camera_info_topic" in i]


def run(bag_path, config_path, rate, idle_s=10.0, clock_hz=100.0, nodelet=False, node="/dkff_localization",
        perf_path=None, play_queue=10000):
    """One rate on a fresh master; returns a dict (JSON-serializable). perf_path: also profile the node
    process during the play with `perf record` (call graphs by DWARF unwinding) into this file. play_queue:
    rosbag play --queue (its default of 100 drops messages for a subscriber that reads late)."""
    port = free_port()
    os.environ["ROS_MASTER_URI"] = "http://localhost:%d" % port
    launch = start_localizer(port, os.path.abspath(config_path), nodelet, "use_sim_time:=true")
    try:
        return _measure(bag_path, config_path, rate, idle_s, clock_hz, nodelet, node, perf_path, play_queue)
    finally:
        stop(launch)


def _process_pid(name):
    """The pid of ROS node `name`, None while it is not registered."""
    try:
        uri = rosgraph.Master("/benchmark_node").lookupNode(name)
        code, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/benchmark_node")
    except Exception:  # not registered yet (rosgraph.MasterError) or not answering yet (socket errors)
        return None
    return pid if code == 1 else None


def _wait(condition, timeout_s, what):
    deadline = time.time() + timeout_s
    while not condition():
        if time.time() > deadline:
            raise RuntimeError(what)
        time.sleep(0.1)


def _subscribed(process, topics):
    state = rosgraph.Master("/benchmark_node").getSystemState()[1]
    subs = {t.lstrip("/"): nodes for t, nodes in state}
    return all(process in subs.get(t.lstrip("/"), []) for t in topics)


def _measure(bag_path, config_path, rate, idle_s, clock_hz, nodelet, node, perf_path, play_queue):
    _wait(rosgraph.is_master_online, 30.0, "the ROS master did not come up")
    rospy.init_node("benchmark_node", disable_signals=True)
    outputs = []  # (stamp [s], x, y, z)
    rospy.Subscriber("odometry/filtered", Odometry, lambda m: outputs.append(
        (m.header.stamp.to_sec(), m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z)),
        queue_size=100000)
    status = []
    rospy.Subscriber(node + "/local_filters", LocalFilterStatusArray, status.append, queue_size=100)
    clocks = []  # the /clock stamps seen [s]: rosbag play publishes none while it is behind its schedule
    rospy.Subscriber("/clock", Clock, lambda m: clocks.append(m.clock.to_sec()), queue_size=10000)
    topics = [t for t in config_topics([config_path])]
    messages, t_begin, t_end = bag_inputs(bag_path, topics)
    process = "/dkff_localization_manager" if nodelet else node
    _wait(lambda: _process_pid(process) is not None and _subscribed(process, topics), 30.0,
          "the localizer did not subscribe to its inputs")
    pid = _process_pid(process)

    # Idle: no inputs, /clock at clock_hz advancing with the wall clock, ending before the bag's start.
    clock = rospy.Publisher("/clock", Clock, queue_size=10)
    _wait(lambda: clock.get_num_connections() > 0, 10.0, "the localizer did not subscribe to /clock")
    ticks = int(idle_s * clock_hz)
    t_sim = t_begin - idle_s - 0.5  # ends just before the bag: its first messages are not ahead of the clock
    start_wall = time.monotonic()
    cpu0 = wall0 = None
    for k in range(ticks):
        clock.publish(Clock(rospy.Time.from_sec(t_sim + k / clock_hz)))
        if k == int(clock_hz):  # the first second settles
            cpu0, wall0 = cpu_s(pid), time.monotonic()
        time.sleep(max(0.0, start_wall + (k + 1) / clock_hz - time.monotonic()))
    idle_cpu, idle_wall = cpu_s(pid) - cpu0, time.monotonic() - wall0
    clock.unregister()
    idle_fraction = idle_cpu / idle_wall
    time.sleep(0.5)

    # The bag.
    perf = None
    if perf_path:
        perf = subprocess.Popen(["perf", "record", "-q", "-F", "999", "--call-graph", "dwarf,16384", "-p", str(pid),
                                 "-o", perf_path], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(1.0)
    cpu0, wall0, clocks_before = cpu_s(pid), time.monotonic(), len(clocks)
    subprocess.run(["rosbag", "play", "--clock", "-q", "-d", str(PLAY_DELAY_S), "-r", str(rate),
                    "--hz", str(clock_hz), "--queue", str(play_queue), bag_path], check=True, timeout=3600,
                   stdout=subprocess.DEVNULL)
    play_wall = time.monotonic() - wall0 - PLAY_DELAY_S
    time.sleep(SETTLE_S)
    play_cpu = cpu_s(pid) - cpu0
    play_clocks = clocks[clocks_before:]
    if perf:
        perf.send_signal(signal.SIGINT)  # the perf this function started: it writes its file and ends
        perf.wait(timeout=120)
    final = [o for o in outputs if o[0] <= t_end + 1e-6]
    # Ticks past the status period: the counters of the whole bag in a last ~local_filters, and outputs at the
    # same stamps (t_end + 1.0, 1.1, ... s) in every run: the estimate of the whole bag, even when /clock lagged
    # behind the messages during the play and few outputs came.
    clock = rospy.Publisher("/clock", Clock, queue_size=10)
    _wait(lambda: clock.get_num_connections() > 0, 10.0, "the localizer did not subscribe to /clock again")
    for k in range(20):
        clock.publish(Clock(rospy.Time.from_sec(t_end + 1.0 + 0.1 * k)))
        time.sleep(0.1)
    time.sleep(0.5)
    after = [o for o in outputs if o[0] > t_end + 1e-6]
    rospy.signal_shutdown("benchmark done")
    filters = {}
    if status:
        for f in status[-1].filters:
            filters[f.name] = {"used": f.used, "rejected_gate": f.rejected_gate,
                               "rejected_invalid": f.rejected_invalid, "dropped_late": f.dropped_late,
                               "dropped_queue": getattr(f, "dropped_queue", 0)}
    # The idle cost runs while /clock does: the bag's span at the rate (rosbag's start-up has no clock).
    clocked_wall = (t_end - t_begin) / rate
    marginal_s = (play_cpu - idle_fraction * clocked_wall) / messages
    return {"rate": rate, "messages": messages, "idle_fraction": idle_fraction, "idle_wall_s": idle_wall,
            "play_cpu_s": play_cpu, "play_wall_s": play_wall,
            "clocked_wall_s": clocked_wall, "cpu_per_message_s": play_cpu / messages,
            "marginal_per_message_s": marginal_s, "filters": filters, "final": final[-1] if final else None,
            "trajectory": final, "after_play": after,
            "play_clocks": len(play_clocks), "last_play_clock_s": max(play_clocks) if play_clocks else None,
            "load_average": os.getloadavg(), "clock_hz": clock_hz,
            "play_queue": play_queue}


def position_at(trajectory, t_s):
    """The trajectory's (x, y, z) linearly interpolated at t_s (clamped to its ends)."""
    stamps = [p[0] for p in trajectory]
    i = bisect.bisect_left(stamps, t_s)
    if i <= 0:
        return trajectory[0][1:]
    if i >= len(trajectory):
        return trajectory[-1][1:]
    (t0, *a), (t1, *b) = trajectory[i - 1], trajectory[i]
    w = (t_s - t0) / (t1 - t0) if t1 > t0 else 0.0
    return tuple(u + w * (v - u) for u, v in zip(a, b))


def report(results):
    """Markdown table; the final positions compared with the first result's trajectory at the same stamp."""
    lines = ["| rate | input messages | CPU per message [us] | idle CPU [% of a core] | marginal CPU per message "
             "[us] | dropped_queue / dropped_late / rejected_invalid | final stamp [s] | final x, y, z [m] | "
             "against the first rate at that stamp [m] | outputs in the play; largest difference [m] | "
             "outputs after the play against the first rate's at the same stamps [m] | /clock messages in the "
             "play (last stamp [s]) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    reference = results[0]["trajectory"] if results and results[0]["trajectory"] else None
    reference_after = results[0].get("after_play") if results else None
    for r in results:
        worst = "-"
        if reference and r["trajectory"]:
            worst = "%.3f" % max(sum((a - b) ** 2 for a, b in zip(o[1:], position_at(reference, o[0]))) ** 0.5
                                 for o in r["trajectory"])
        after_diff = "-"
        common = [(o, q) for o in r.get("after_play") or [] for q in reference_after or []
                  if abs(o[0] - q[0]) < 1e-6]
        if common:
            after_diff = "%.3f (%d stamps)" % (max(sum((a - b) ** 2 for a, b in zip(o[1:], q[1:])) ** 0.5
                                                   for o, q in common), len(common))
        drops = [sum(f[k] for f in r["filters"].values()) for k in ("dropped_queue", "dropped_late",
                                                                    "rejected_invalid")]
        final = r["final"]
        if final and reference:
            ref = position_at(reference, final[0])
            diff = sum((a - b) ** 2 for a, b in zip(final[1:], ref)) ** 0.5
            where = "%.3f, %.3f, %.3f" % tuple(final[1:])
            stamp = "%.2f" % final[0]
            against = "%.3f" % diff
        else:
            where = stamp = against = "-"
        last_clock = r.get("last_play_clock_s")
        clock = "%d (%s)" % (r.get("play_clocks", 0), "%.2f" % last_clock if last_clock is not None else "-")
        lines.append("| %gx | %d | %.0f | %.2f | %.0f | %d / %d / %d | %s | %s | %s | %d; %s | %s | %s |" % (
            r["rate"], r["messages"], 1e6 * r["cpu_per_message_s"], 100.0 * r["idle_fraction"],
            1e6 * r["marginal_per_message_s"], drops[0], drops[1], drops[2], stamp, where, against,
            len(r["trajectory"]), worst, after_diff, clock))
    lines.append("")
    lines.append("/clock at %.0f Hz, rosbag play --queue %d; load average at the end of each run: %s" % (
        results[0]["clock_hz"] if results else 0.0, results[0].get("play_queue", 100) if results else 0,
        "; ".join("%gx: %.1f %.1f %.1f" % (r["rate"], *r["load_average"]) for r in results)))
    return "\n".join(lines)


def save(result, path):
    with open(path, "w") as f:
        json.dump(result, f)


def load(path):
    with open(path) as f:
        return json.load(f)
