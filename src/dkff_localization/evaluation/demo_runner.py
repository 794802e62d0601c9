"""Runs launch/demo.launch headless for a fixed simulated drive with its own roscore on a free port, then
evaluates the recorded bag (scripts/run_demo, `make demo`)."""
import argparse
import os
import signal
import socket
import subprocess
import sys
import time

from dkff_localization.evaluation import recorder, report
from dkff_localization.evaluation.trajectory import EvaluationError

BAG_NAME = "demo.bag"


def free_port():
    """A TCP port nobody listens on now (the OS picks it), for a roscore that collides with no other."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def descendants(pid):
    """Every process below pid, from /proc (roslaunch starts each node in its own session, so a process
    group signal would not reach them)."""
    children = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open("/proc/%s/stat" % entry) as f:
                ppid = int(f.read().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
        children.setdefault(ppid, []).append(int(entry))
    out, todo = [], [pid]
    while todo:
        for c in children.get(todo.pop(), []):
            out.append(c)
            todo.append(c)
    return out


def _signal_all(pids, sig):
    for p in pids:
        try:
            os.kill(p, sig)
        except ProcessLookupError:
            pass


def stop(proc, grace_s=25.0):
    """SIGINT to roslaunch (it stops its nodes, rosbag closes the bag), then SIGTERM and SIGKILL to whatever
    of that process tree is left."""
    if proc.poll() is None:
        tree = descendants(proc.pid)
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=grace_s)
        except subprocess.TimeoutExpired:
            _signal_all([proc.pid] + tree, signal.SIGTERM)
            try:
                proc.wait(timeout=5.0)
            except subprocess.TimeoutExpired:
                _signal_all([proc.pid] + tree, signal.SIGKILL)
                proc.wait()
        _signal_all([p for p in tree if os.path.exists("/proc/%d" % p)], signal.SIGKILL)


def default_output_dir():
    try:
        import rospkg
        root = rospkg.RosPack().get_path("dkff_localization")
    except Exception:
        root = os.getcwd()
    return os.path.join(root, ".build", "demo_output")


def launch_arguments(a, out_dir):
    args = ["record:=true", "output_dir:=%s" % out_dir, "duration:=%g" % a.duration, "seed:=%d" % a.seed,
            "rate_factor:=%g" % a.rate_factor]
    if a.map:
        args.append("map:=%s" % os.path.abspath(a.map))
    return args + list(a.launch_arg)


def run_stack(a, out_dir, log_path):
    """Starts roslaunch (it brings up a master on the free port) and waits for the simulator to end the
    drive (it is required="true", so roslaunch then shuts down). Returns True when it ended by itself."""
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_HOME=os.path.join(out_dir, "ros_home"))
    env["PATH"] = "/usr/bin:" + env.get("PATH", "")
    launch = "from_images.launch" if a.from_images else "demo.launch"
    cmd = ["roslaunch", "--port", str(port), "dkff_localization", launch] + launch_arguments(a, out_dir)
    print("demo: %s (roscore on port %d, log %s)" % (" ".join(cmd), port, log_path), flush=True)
    with open(log_path, "w") as log:
        proc = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        deadline = time.monotonic() + a.timeout
        try:
            while proc.poll() is None and time.monotonic() < deadline:
                time.sleep(0.5)
        except KeyboardInterrupt:
            print("demo: interrupted; shutting the stack down", file=sys.stderr)
            signal.signal(signal.SIGINT, signal.SIG_IGN)   # a second Ctrl-C must not leave nodes behind
            stop(proc)
            raise
        finished = proc.poll() is not None
        if not finished:
            print("demo: the drive did not end within %g s wall time; stopping" % a.timeout, file=sys.stderr)
        stop(proc)
    return finished


def _terminate_as_interrupt(_signum, _frame):
    raise KeyboardInterrupt


def tail(path, lines=25):
    try:
        with open(path, errors="replace") as f:
            return "".join(f.readlines()[-lines:])
    except OSError:
        return ""


def main(argv=None):
    p = argparse.ArgumentParser(description="Runs the simulated demo headless and evaluates it.")
    p.add_argument("--out", default=None, help="output folder (default: <package>/.build/demo_output)")
    p.add_argument("--duration", type=float, default=60.0, help="[s] simulated drive")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--rate-factor", type=float, default=2.0, help="simulated seconds per wall second")
    p.add_argument("--map", default=None, help="Lanelet2 map (default: the package's demo town)")
    p.add_argument("--timeout", type=float, default=None, help="[s] wall time limit (default: generous)")
    p.add_argument("--skip", type=float, default=5.0,
                   help="[s] initial convergence left out of the statistics (the plots show it)")
    p.add_argument("--launch-arg", action="append", default=[], help="extra name:=value for demo.launch")
    p.add_argument("--from-images", action="store_true",
                   help="the camera path from pixels: rendered images -> lane-marking detector -> localizer "
                        "(launch/from_images.launch; GPS, odometry, IMU, detected lines; 640x360, 0.5x real time)")
    a = p.parse_args(argv)
    if a.from_images:
        if a.rate_factor == 2.0:
            a.rate_factor = 0.5
        a.launch_arg = ["width:=640", "height:=360"] + list(a.launch_arg)
    if a.timeout is None:
        a.timeout = 60.0 + 3.0 * a.duration / max(a.rate_factor, 0.1)
    out_dir = os.path.abspath(a.out or default_output_dir())
    os.makedirs(out_dir, exist_ok=True)
    bag = os.path.join(out_dir, BAG_NAME)
    for stale in (bag, bag + ".active"):
        if os.path.exists(stale):
            os.remove(stale)
    log_path = os.path.join(out_dir, "roslaunch.log")
    signal.signal(signal.SIGTERM, _terminate_as_interrupt)
    try:
        finished = run_stack(a, out_dir, log_path)
    except KeyboardInterrupt:
        return 130
    if not os.path.exists(bag):
        print("demo: FAILED, no bag was recorded. Last lines of %s:\n%s" % (log_path, tail(log_path)),
              file=sys.stderr)
        return 1
    try:
        data = recorder.read_bag(bag)
        if len(data.estimate) == 0:
            raise EvaluationError("the localizer published no estimate")
        print("demo: %s drive of %.1f s simulated time" % ("complete" if finished else "INCOMPLETE",
                                                          data.truth.stamps_s[-1] - data.truth.stamps_s[0]))
        report.run(data, out_dir, "Demo drive: estimate minus ground truth", skip_s=a.skip)
    except EvaluationError as e:
        print("demo: FAILED, %s. Last lines of %s:\n%s" % (e, log_path, tail(log_path)), file=sys.stderr)
        return 1
    return 0 if finished else 1
