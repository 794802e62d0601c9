"""CPU of the localizer process by phase, from a `perf record --call-graph` profile (scripts/benchmark_node
--perf, docs/PERFORMANCE.md). Each sample's stack is read from the outermost frame inwards; the phase is
the most specific one whose function appears on it (a TF lookup inside a conversion is a TF lookup)."""
import collections
import re
import subprocess

# (phase, pattern on a frame's symbol), the most specific first.
PHASES = [
    ("TF lookups (sensor extrinsics)", r"tf2::BufferCore::(lookupTransform|walkToTopParent|_getParent)|"
                                       r"dkff_localization::lookupTransform|StaticTransformCache"),
    ("output: ~local_filters", r"Localizer::publishStatus|LocalizerCore::filterStatus|LocalFilterStatus"),
    ("output: diagnostics", r"diagnostic_updater|fill(Input|Filter)Diagnostics"),
    ("output: TF", r"tf2_ros::TransformBroadcaster"),
    ("output: odometry (prediction, covariance, publish)", r"Localizer::publish\b|Localizer::publish\(|"
                                                           r"LocalizerCore::odometry|toOdometry"),
    ("filter (queue, epochs, fusion)", r"dkff_localization::core::"),
    ("conversion (message -> measurement)", r"LocalizerCore::(add|submitMessage|apply|received|stampProblem)|"
                                           r"dkff_localization::convert|Localizer::countSequence"),
    ("filter (queue, epochs, fusion)", r"LocalizerCore::update"),
    ("deserialization", r"ros::serialization|::deserialize|MessageDeserializer|SubscriptionCallbackHelper"),
    ("TF listener (/tf, /tf_static in)", r"tf2_ros::TransformListener|TfListener|"
                                         r"tf2::BufferCore::(setTransform|insertData)|TimeCache"),
    ("timers and /clock", r"clockCallback|ros::Time::setNow|TimerManager|ros::TimeBase|Localizer::onTimer"),
    ("callback queue", r"ros::CallbackQueue|ros::Subscription::|SubscriptionQueue"),
    ("transport (sockets, poll)", r"ros::(TransportTCP|PollSet|PollManager|Connection|TransportPublisherLink|"
                                  r"TransportSubscriberLink|Publication)|XmlRpc"),
]
COMPILED = [(name, re.compile(p)) for name, p in PHASES]


def phase_of(frames):
    """frames: the symbols of one stack, innermost first."""
    best = None
    for sym in frames:
        for rank, (name, pattern) in enumerate(COMPILED):
            if pattern.search(sym) and (best is None or rank < best[0]):
                best = (rank, name)
    if best:
        return best[1]
    if any("[kernel" in f or f.startswith("entry_SYSCALL") or f.startswith("__x64_sys") for f in frames):
        return "other: kernel (scheduling, syscalls outside the above)"
    return "other (thread start, allocator, unresolved)"


def samples(perf_data):
    """(stack symbols innermost first) per sample of `perf script`."""
    text = subprocess.run(["perf", "script", "-i", perf_data, "-F", "ip,sym,dso"], stdout=subprocess.PIPE,
                          stderr=subprocess.DEVNULL, check=True).stdout.decode(errors="replace")
    stack = []
    for line in text.splitlines():
        line = line.strip()
        if not line:
            if stack:
                yield stack
            stack = []
            continue
        # "address symbol+offset (dso)"
        dso = line[line.rfind("(") + 1:-1] if line.endswith(")") else ""
        body = line[:line.rfind("(")].strip() if dso else line
        sym = body.split(None, 1)[-1]
        stack.append(sym + (" [kernel]" if "kernel" in dso else ""))
    if stack:
        yield stack


def breakdown(perf_data):
    """{phase: share of the samples}, number of samples."""
    counts = collections.Counter(phase_of(s) for s in samples(perf_data))
    total = sum(counts.values())
    return {k: v / total for k, v in counts.most_common()}, total


def report(perf_data, cpu_per_message_s=None):
    shares, total = breakdown(perf_data)
    lines = ["| phase | share of the node's CPU | per input message [us] |", "|---|---|---|"]
    for name, share in shares.items():
        per = "%.0f" % (1e6 * share * cpu_per_message_s) if cpu_per_message_s else "-"
        lines.append("| %s | %.1f %% | %s |" % (name, 100.0 * share, per))
    lines.append("")
    lines.append("%d samples" % total)
    return "\n".join(lines)
