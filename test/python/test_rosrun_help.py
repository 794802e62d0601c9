"""`rosrun dkff_localization <exe> --help` for every executable of the sourced workspace: rosrun finds each one
once (no "non-unique executable" prompt, no file system loop) and it prints its usage without a ROS master."""
import os
import subprocess

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
# C++ executables (the benchmark only when google-benchmark was found) and every script of the repository.
CPP = ["dkff_localization_node", "dkff_replay"]
SOURCE_SCRIPTS = sorted(f for d in ("scripts", "nodes") for f in os.listdir(os.path.join(REPO, d))
                        if os.access(os.path.join(REPO, d, f), os.X_OK))


def libexec_dir():
    try:
        from catkin.find_in_workspaces import find_in_workspaces
    except ImportError:
        return None
    found = find_in_workspaces(["libexec"], project="dkff_localization", first_match_only=True)
    return found[0] if found else None


def is_test_binary(name):
    """The gtest executables that `catkin_make tests` puts beside the package's own (test_*, ros_test_*, ...)."""
    return name.startswith("test_") or "_test_" in name


LIBEXEC = libexec_dir()
INSTALLED = sorted(f for f in os.listdir(LIBEXEC) if os.path.isfile(os.path.join(LIBEXEC, f))
                   and os.access(os.path.join(LIBEXEC, f), os.X_OK) and not is_test_binary(f)) if LIBEXEC else []
needs_ws = pytest.mark.skipif(LIBEXEC is None, reason="no dkff_localization workspace sourced (devel/setup.bash)")


@needs_ws
def test_every_script_and_node_is_installed():
    missing = sorted(set(SOURCE_SCRIPTS + CPP) - set(INSTALLED))
    assert not missing, "not in %s (catkin_install_python / install(TARGETS) missing): %s" % (LIBEXEC, missing)


@needs_ws
@pytest.mark.parametrize("exe", INSTALLED or ["none"])
def test_rosrun_help(exe, tmp_path):
    # A master URI nobody listens on: a node that tried to register would hang until the timeout.
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:9", ROS_HOME=str(tmp_path))
    p = subprocess.run(["rosrun", "dkff_localization", exe, "--help"], stdin=subprocess.DEVNULL,
                       capture_output=True, text=True, timeout=90, env=env, cwd=str(tmp_path))
    out = p.stdout + p.stderr
    assert "non-unique" not in out and "File system loop" not in out, out
    assert p.returncode == 0, out
    usage = "benchmark_filter" if exe == "dkff_core_benchmark" else "usage"
    assert usage in p.stdout.lower(), out
