"""What the benches that time a running driver share: DDS kept on this machine (a domain of the
run's own unless one is set), driver_node as its own process, an in-process node spun on a
thread, and waiting on a condition with a deadline."""

from __future__ import annotations

import os
import random
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ.setdefault("ROS_DOMAIN_ID", str(random.SystemRandom().randint(1, 101)))

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

ROOT = Path(__file__).resolve().parents[1]


def start_driver(
    params: Mapping[str, object], out: IO[Any] | int | None, *extra: str
) -> subprocess.Popen:
    """driver_node of this checkout as `ros2 run` would start it, with `-p name:=value` each;
    its output to `out` (a file, or subprocess.DEVNULL)."""
    env = dict(os.environ, PYTHONPATH=f"{ROOT}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    command = [sys.executable, "-m", "octogripper_ros.nodes.driver_node", "--ros-args"]
    for name, value in params.items():
        command += ["-p", f"{name}:={value}"]
    return subprocess.Popen([*command, *extra], env=env, stdout=out, stderr=subprocess.STDOUT)


class DriverProcess:
    """driver_node of this checkout as its own process (`start_driver`), its output in a log."""

    def __init__(self, params: Mapping[str, object], log_path: Path, *extra: str) -> None:
        self.log_path = log_path
        self._log = log_path.open("w")
        self.process = start_driver(params, self._log, *extra)

    def said(self, chars: int = 2000) -> str:
        """The end of what the driver has logged so far (to quote when a bench fails)."""
        self._log.flush()
        return self.log_path.read_text()[-chars:]

    def stop(self) -> None:
        self.process.terminate()
        self.process.wait(timeout=10)
        self._log.close()


@contextmanager
def driver_process(
    params: Mapping[str, object], log_path: Path, *extra: str
) -> Iterator[DriverProcess]:
    """A DriverProcess, stopped and its log closed on the way out."""
    driver = DriverProcess(params, log_path, *extra)
    try:
        yield driver
    finally:
        driver.stop()


@contextmanager
def spinning(make: Callable[[], Node]) -> Iterator[Node]:
    """rclpy started, the node made and spun on a thread of its own; all shut down after."""
    rclpy.init()
    node = make()
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    threading.Thread(target=executor.spin, daemon=True).start()
    try:
        yield node
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()


def wait(predicate: Callable[..., object], timeout: float, what: str, poll_s: float) -> None:
    """Poll `predicate` (called without arguments: a lambda may bind loop variables as
    defaults) every `poll_s` until it is truthy; RuntimeError naming `what` after `timeout`."""
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise RuntimeError(f"timed out waiting for {what}")
        time.sleep(poll_s)
