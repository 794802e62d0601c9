"""Shared pytest fixtures: `ros_env`, a roscore of the test module's own on a free port."""
import os
import signal
import socket
import subprocess
import time

import pytest


def free_port():
    with socket.socket() as s:
        s.bind(("localhost", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def ros_env(tmp_path_factory):
    """Starts roscore on a free port (so tests never meet a user's master) and stops it after the module;
    yields the environment that points nodes at it (Debian's python first on PATH: rospy lives there)."""
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f"http://localhost:{port}",
               ROS_HOME=str(tmp_path_factory.mktemp("ros_home")), PYTHONUNBUFFERED="1",
               PATH="/usr/bin:" + os.environ.get("PATH", ""))
    core = subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.monotonic() + 30.0
    while subprocess.run(["rosparam", "list"], env=env, capture_output=True).returncode != 0:
        if time.monotonic() > deadline or core.poll() is not None:
            os.killpg(core.pid, signal.SIGKILL)
            pytest.fail(f"roscore did not come up on port {port}")
        time.sleep(0.3)
    yield env
    os.killpg(core.pid, signal.SIGINT)
    try:
        core.wait(timeout=15)
    except subprocess.TimeoutExpired:
        os.killpg(core.pid, signal.SIGKILL)
        core.wait()
