"""Memory and CPU of a process from /proc (Linux), and the process id of a ROS node."""
import os
import time
import xmlrpc.client

CLOCK_TICKS_PER_S = os.sysconf("SC_CLK_TCK")


def rss_mb(pid):
    """Resident set size [MB] (VmRSS of /proc/<pid>/status)."""
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    raise RuntimeError("no VmRSS for process %d" % pid)


def cpu_s(pid):
    """User + system CPU time [s] the process has used (/proc/<pid>/stat fields 14 and 15)."""
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()   # the command name may contain spaces
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS_PER_S


def node_pid(master, node_name, caller="/robustness"):
    """Process id of a ROS node, asked through its own XML-RPC API (rosgraph.Master `master`)."""
    uri = master.lookupNode(node_name)
    code, message, pid = xmlrpc.client.ServerProxy(uri).getPid(caller)
    if code != 1:
        raise RuntimeError("getPid of %s failed: %s" % (node_name, message))
    return pid


class ProcessSampler:
    """Samples (wall time [s], RSS [MB], CPU time [s]) of one process."""

    def __init__(self, pid):
        self.pid = pid

    def alive(self):
        return os.path.exists("/proc/%d" % self.pid)

    def sample(self):
        return time.monotonic(), rss_mb(self.pid), cpu_s(self.pid)
