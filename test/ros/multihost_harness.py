"""Three ROS hosts on one machine for the multihost_* rostests: Linux network namespaces joined by veth links
(iproute2, root only). Traffic stays inside the namespaces made here: the addresses are in 10.231.0.0/24, which
exists only between them, and no namespace has a default route.

    sensor (10.231.0.1) ---- localizer (10.231.0.2)
          \\                   /
           ---- map (10.231.0.3)            roscore on the map host unless told otherwise

Every host has its address on lo and on each of its links (with the peer's address as a /32 route), so that cutting one
link (`ip link set ... down`) leaves the other two working. Processes run with `ip netns exec`, each host with
its own ROS_IP and ROS_HOME; their output goes to log files in the run's directory (printed on failure).
Namespaces are named dkffmh_<pid>_<host>: a run cleans up the namespaces of runs whose process is gone.
"""
import concurrent.futures
import copy
import ctypes
import json
import os
import re
import shutil
import signal
import subprocess
import tempfile
import threading
import time
import xmlrpc.client

import rospkg
import yaml

PREFIX = "dkffmh"
SUBNET = "10.231.0."
HOSTS = {"sensor": 1, "localizer": 2, "map": 3}
LINKS = [("sensor", "localizer"), ("localizer", "map"), ("sensor", "map")]
MASTER_PORT = 11311
PKG = rospkg.RosPack().get_path("dkff_localization")
HERE = os.path.dirname(os.path.abspath(__file__))
AGENT = os.path.join(HERE, "multihost_agent.py")
PYTHON = "/usr/bin/python3"
MAP_FILE = os.path.join(PKG, "maps", "demo_town.osm")
ORIGIN = {"latitude": 49.02, "longitude": 8.43}


def run(cmd, check=True):
    """Runs an iproute2 command; returns (exit code, output)."""
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if check and p.returncode != 0:
        raise RuntimeError("%s: %s" % (" ".join(cmd), p.stdout.strip()))
    return p.returncode, p.stdout


def why_unsupported():
    """None when network namespaces can be made here, else the reason (for the skip message)."""
    if os.geteuid() != 0:
        return "the multihost tests need root (ip netns add)"
    if shutil.which("ip") is None:
        return "iproute2 (ip) is not installed"
    name = "%s_%d_probe" % (PREFIX, os.getpid())
    code, out = run(["ip", "netns", "add", name], check=False)
    if code != 0:
        return "network namespaces unavailable: %s" % out.strip()
    run(["ip", "netns", "del", name], check=False)
    return None


def enter_namespace(ns):
    """Moves the calling thread (only it: setns is per thread) into network namespace ns."""
    libc = ctypes.CDLL(None, use_errno=True)
    with open("/run/netns/" + ns) as f:
        if libc.setns(f.fileno(), 0x40000000) != 0:  # CLONE_NEWNET
            raise OSError(ctypes.get_errno(), "setns " + ns)


def kill_namespace(ns):
    """Kills every process in namespace ns, then deletes it."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        _, out = run(["ip", "netns", "pids", ns], check=False)
        pids = [int(p) for p in out.split() if p.isdigit()]
        for pid in pids:
            try:
                os.kill(pid, sig)
            except ProcessLookupError:
                pass
        if not pids:
            break
        for _ in range(20):
            time.sleep(0.05)
            if all(not os.path.exists("/proc/%d" % pid) for pid in pids):
                break
    run(["ip", "netns", "del", ns], check=False)


def clean_stale():
    """Deletes the namespaces (and their processes) of earlier runs whose test process is gone."""
    _, out = run(["ip", "netns", "list"], check=False)
    for line in out.splitlines():
        name = line.split()[0] if line.split() else ""
        m = re.match(r"%s_(\d+)_" % PREFIX, name)
        if m and not os.path.exists("/proc/%s" % m.group(1)):
            kill_namespace(name)


def merged_params(*files, **overrides):
    """The localizer's private parameters as roslaunch would load them: each YAML file over the previous one (a
    nested dict merges key by key, anything else replaces), then the overrides."""
    def merge(base, top):
        for k, v in top.items():
            if isinstance(v, dict) and isinstance(base.get(k), dict):
                merge(base[k], v)
            else:
                base[k] = copy.deepcopy(v)
    params = {}
    for f in files:
        with open(f) as fh:
            merge(params, yaml.safe_load(fh) or {})
    merge(params, overrides)
    return params


class Process:
    """A process in a namespace, its output in a log file (or, for the agent, JSON lines read by a thread)."""

    def __init__(self, net, host, name, cmd, env, reader=None):
        self.host, self.name = host, name
        self.log_path = os.path.join(net.dir, "%s-%s.log" % (host, name))
        self.log = open(self.log_path, "w")
        self.popen = subprocess.Popen(["ip", "netns", "exec", net.ns(host)] + cmd, env=env, text=True,
                                      stdout=subprocess.PIPE if reader else self.log, stderr=self.log,
                                      start_new_session=True)
        self.thread = None
        if reader:
            self.thread = threading.Thread(target=self._read, args=(reader,), daemon=True)
            self.thread.start()

    def _read(self, reader):
        for line in self.popen.stdout:
            try:
                reader(json.loads(line))
            except ValueError:
                self.log.write(line)

    def alive(self):
        return self.popen.poll() is None

    def send(self, sig):
        try:
            os.killpg(self.popen.pid, sig)
        except ProcessLookupError:
            pass

    def stop(self, sig=signal.SIGINT, timeout_s=10.0):
        """Signals the process group (roslaunch and its children), then SIGKILL after timeout_s."""
        if self.popen.poll() is None:
            try:
                os.killpg(self.popen.pid, sig)
                self.popen.wait(timeout_s)
            except (ProcessLookupError, subprocess.TimeoutExpired):
                try:
                    os.killpg(self.popen.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                self.popen.wait()
        if self.thread:
            self.thread.join(2.0)
        self.log.flush()

    def output(self):
        self.log.flush()
        with open(self.log_path) as f:
            return f.read()


class Network:
    """The hosts and links, their processes, and the link operations of the tests. Use as a context manager:
    everything is torn down on exit, also when the test fails."""

    def __init__(self, hosts=None, master="map", tag="a"):
        self.hosts = hosts or HOSTS
        self.master = master
        self.short = "%d%s" % (os.getpid(), tag)   # tag: one letter, for two networks at once
        self.tag = "%s_%s" % (PREFIX, self.short)
        self.dir = tempfile.mkdtemp(prefix="dkff_multihost_")
        self.processes = []
        self.netem = None
        self.master_thread = None   # a thread inside the master's namespace, for XML-RPC calls to the master

    # --- names -----------------------------------------------------------------------------------------------
    def ns(self, host):
        return "%s_%s" % (self.tag, host)

    def ip(self, host):
        return SUBNET + str(self.hosts[host])

    def veth(self, a, b):
        return "mh%s%s%s" % (self.short, a[0], b[0])  # at most 15 characters (pid < 2^22)

    def env(self, host):
        env = dict(os.environ)
        env.pop("ROS_HOSTNAME", None)
        env["ROS_IP"] = self.ip(host)
        env["ROS_MASTER_URI"] = "http://%s:%d" % (self.ip(self.master), MASTER_PORT)
        env["ROS_HOME"] = os.path.join(self.dir, "ros_home_" + host)
        env.pop("ROS_LOG_DIR", None)
        env["PYTHONUNBUFFERED"] = "1"
        return env

    # --- setup / teardown ------------------------------------------------------------------------------------
    def __enter__(self):
        clean_stale()
        try:
            for host in self.hosts:
                run(["ip", "netns", "add", self.ns(host)])
                run(["ip", "-n", self.ns(host), "link", "set", "lo", "up"])
                run(["ip", "-n", self.ns(host), "addr", "add", self.ip(host) + "/32", "dev", "lo"])
            for a, b in LINKS:
                if a not in self.hosts or b not in self.hosts:
                    continue
                run(["ip", "link", "add", self.veth(a, b), "netns", self.ns(a), "type", "veth",
                     "peer", "name", self.veth(b, a), "netns", self.ns(b)])
                for x, y in ((a, b), (b, a)):
                    run(["ip", "-n", self.ns(x), "addr", "add", self.ip(x), "peer", self.ip(y),
                         "dev", self.veth(x, y)])
                    run(["ip", "-n", self.ns(x), "link", "set", self.veth(x, y), "up"])
        except Exception:
            self.__exit__(None, None, None)
            raise
        return self

    def __exit__(self, *exc):
        if self.master_thread:
            self.master_thread.shutdown(wait=False)
        # The hosts are thrown away: 2 s for the processes to end on SIGINT, then SIGKILL.
        for p in self.processes:
            p.send(signal.SIGINT)
        deadline = time.time() + 2.0
        while time.time() < deadline and any(p.alive() for p in self.processes):
            time.sleep(0.05)
        for p in self.processes:
            p.stop(signal.SIGKILL, timeout_s=5.0)
        for host in self.hosts:
            kill_namespace(self.ns(host))
        failed = exc and exc[0] is not None
        if failed or os.environ.get("DKFF_MULTIHOST_KEEP_LOGS"):
            print("multihost logs kept in %s" % self.dir)
        else:
            shutil.rmtree(self.dir, ignore_errors=True)
        return False

    def logs(self, tail_lines=30):
        """The last lines of every process's log (for a failure message)."""
        parts = []
        for p in self.processes:
            lines = p.output().splitlines()[-tail_lines:]
            parts.append("--- %s/%s (%s)\n%s" % (p.host, p.name, "running" if p.alive() else
                                                  "exit %s" % p.popen.returncode, "\n".join(lines)))
        return "\n".join(parts)

    # --- links -----------------------------------------------------------------------------------------------
    def set_link(self, a, b, up):
        """Takes the link a-b down or up, at both ends."""
        for x, y in ((a, b), (b, a)):
            run(["ip", "-n", self.ns(x), "link", "set", self.veth(x, y), "up" if up else "down"])

    def sysctl(self, host, key, value):
        run(["ip", "netns", "exec", self.ns(host), "sysctl", "-q", "-w", "%s=%s" % (key, value)])

    def try_netem(self, a, b, spec):
        """Applies a netem qdisc (e.g. 'delay 50ms 20ms loss 2%') on a's end of link a-b; False when the kernel
        has no netem."""
        code, out = run(["ip", "netns", "exec", self.ns(a), "tc", "qdisc", "add", "dev", self.veth(a, b), "root",
                         "netem"] + spec.split(), check=False)
        self.netem = spec if code == 0 else None
        return code == 0

    # --- processes -------------------------------------------------------------------------------------------
    def start(self, host, name, cmd, reader=None):
        p = Process(self, host, name, cmd, self.env(host), reader)
        self.processes.append(p)
        return p

    def rosrun(self, host, name, executable, *args, reader=None):
        return self.start(host, name, [os.path.join(self.libexec(), executable)] + list(args), reader)

    @staticmethod
    def libexec():
        from catkin.find_in_workspaces import find_in_workspaces
        found = find_in_workspaces(["libexec"], project="dkff_localization", path="simulator", first_match_only=True)
        if not found:
            raise RuntimeError("dkff_localization's executables not found in the workspaces")
        return os.path.dirname(found[0])

    def on(self, host, *cmd):
        """Runs a short command on a host and waits for it; (exit code, output)."""
        p = subprocess.run(["ip", "netns", "exec", self.ns(host)] + list(cmd), env=self.env(host), text=True,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=60)
        return p.returncode, p.stdout

    def master_call(self, method, *args):
        """An XML-RPC call to the master from inside its namespace (no process to start); the value, or None
        when the master does not answer or reports an error."""
        if self.master_thread is None:
            self.master_thread = concurrent.futures.ThreadPoolExecutor(
                1, initializer=enter_namespace, initargs=(self.ns(self.master),))

        def call():
            proxy = xmlrpc.client.ServerProxy("http://%s:%d" % (self.ip(self.master), MASTER_PORT))
            try:
                code, _, value = getattr(proxy, method)("/multihost_test", *args)
            except (OSError, xmlrpc.client.Error):
                return None
            return value if code == 1 else None
        return self.master_thread.submit(call).result(30.0)

    def start_master(self, timeout_s=60.0):
        """roscore on the master host; returns once the master answers (roscore has set /run_id)."""
        p = self.start(self.master, "roscore", ["roscore", "-p", str(MASTER_PORT)])
        self.master_process = p
        deadline = time.time() + timeout_s
        while time.time() < deadline and p.alive():
            if self.master_call("getParam", "/run_id"):
                return p
            time.sleep(0.1)
        raise RuntimeError("roscore did not come up:\n" + p.output())

    def load_localizer_params(self, config="full_sensor_suite.yaml", node="/dkff_localization", **overrides):
        """The parameters of localization.launch (default.yaml, then the sensor-set config), set on the master as
        the bring-up of a vehicle does; also /use_sim_time."""
        params = merged_params(os.path.join(PKG, "config", "default.yaml"), os.path.join(PKG, "config", config),
                               **overrides)
        for key, value in (("/use_sim_time", True), (node, params)):
            if self.master_call("setParam", key, value) is None:
                raise RuntimeError("could not set %s on the master" % key)

    def pids_of(self, host, *names):
        """The pids of the processes of `host` whose command line contains one of `names`."""
        _, out = run(["ip", "netns", "pids", self.ns(host)], check=False)
        pids = []
        for pid in out.split():
            try:
                with open("/proc/%s/cmdline" % pid, "rb") as f:
                    cmdline = f.read()
            except OSError:
                continue
            if any(n.encode() in cmdline for n in names):
                pids.append(int(pid))
        return pids

    def kill_master(self):
        """SIGKILL to roscore and what it started (rosmaster and rosout run in sessions of their own)."""
        for pid in self.pids_of(self.master, "roscore", "rosmaster", "rosout"):
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        self.master_process.stop(signal.SIGKILL)

    def start_localizer(self, host="localizer", respawn=False):
        """The standalone node under roslaunch (which gives `respawn`); parameters come from the master."""
        path = os.path.join(self.dir, "localizer.launch")
        with open(path, "w") as f:
            f.write('<launch>\n  <node pkg="dkff_localization" type="dkff_localization_node" name="dkff_localization"'
                    ' output="screen" respawn="%s" respawn_delay="1"/>\n</launch>\n' % ("true" if respawn else "false"))
        return self.start(host, "localizer", ["roslaunch", "--wait", path])

    def start_simulator(self, host="sensor", ns="", duration_s=30.0, rate_factor=1.0, clock_topic="/sensor_clock"):
        """The simulator (the demo town, seed 1) publishing its /clock as clock_topic (the clock relay republishes
        it, so that ROS time does not travel over the sensor link) and its topics under ns."""
        cmd = [os.path.join(self.libexec(), "simulator"), "_duration:=%g" % duration_s,
               "_rate_factor:=%g" % rate_factor, "_start_delay_s:=1.0", "/clock:=" + clock_topic]
        if ns:
            cmd.append("__ns:=" + ns)
        return self.start(host, "simulator", cmd)

    def start_map_server(self, host="map"):
        return self.start(host, "map_server", [os.path.join(self.libexec(), "map_server"), "_map_file:=" + MAP_FILE,
                                               "_origin_latitude:=%g" % ORIGIN["latitude"],
                                               "_origin_longitude:=%g" % ORIGIN["longitude"]])

    def start_agent(self, host, role, *args, reader=None):
        """multihost_agent.py ROLE on a host (clock relay, lossy relay or consumer)."""
        return self.start(host, role, [PYTHON, AGENT, role] + list(args), reader)
