"""A ROS master of one's own: a free port, waiting for the master to answer, and stopping what was
started (tests/ros and bench/ros share it; each starts `roscore -p PORT` with its own ROS_HOME)."""

import os
import signal
import socket
import subprocess
import time
import xmlrpc.client


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for_master(uri, timeout_s=30.0):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            code, _, _ = xmlrpc.client.ServerProxy(uri).getPid("/fras_private_master")
            if code == 1:
                return
        except OSError:
            pass
        time.sleep(0.2)
    raise RuntimeError(f"roscore at {uri} did not answer within {timeout_s} s")


def stop(process):
    """Ends a process group one started (SIGINT first, as roscore expects)."""
    if process.poll() is None:
        os.killpg(process.pid, signal.SIGINT)
        try:
            process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
