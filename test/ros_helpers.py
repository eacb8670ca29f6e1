"""Real rclpy for integration tests: one context per test, nodes spun on a background thread."""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING, Any

import rclpy
from rclpy.context import Context
from rclpy.executors import Executor
from rclpy.node import Node
from rclpy.parameter import Parameter

from octogripper_ros.nodes.common import make_executor
from octogripper_ros.sim.factory import sim_runners
from octogripper_ros.sim.pty_runner import PtyBoardRunner

if TYPE_CHECKING:
    from octogripper_ros.hardware import GripperHardware
    from octogripper_ros.nodes.driver_node import DriverNode


# The board watchdog and the link's answer deadline of the rigs whose tests are about neither.
# A loaded machine starves a whole test process for 0.3-0.7 s at a time (measured: load 15 on
# the 2 cores, a 10 ms sleeper woke 0.3 s late, the board saw 0.66 s between host frames), past
# the 500 ms watchdog and the 3 x 0.2 s of answer tries: the board vents and latches WATCHDOG,
# or the driver drops the link ("stopped answering"), as each should, and a grip test fails for
# a reason not its own. The tests of the watchdog and of a frozen board keep their settings.
RIG_WATCHDOG_MS = 2000.0
RIG_LINK = {"watchdog_timeout_ms": RIG_WATCHDOG_MS, "ack_timeout_s": 0.5, "retries": 3}
# The task node's "no pressure readings for this long = link lost" in the same rigs: a loaded
# run starved a graph's process 1.58 s mid-attach, past the shipped 1 s.
RIG_TASK_LINK_TIMEOUT_S = 5.0


def overrides(**values: Any) -> list[Parameter]:
    return [Parameter(name, value=value) for name, value in values.items()]


@contextmanager
def ros_context() -> Iterator[Context]:
    context = Context()
    rclpy.init(context=context)
    try:
        yield context
    finally:
        context.try_shutdown()


@contextmanager
def spinning(context: Context, *nodes: Node) -> Iterator[Executor]:
    executor = make_executor(context)  # the executor the package's own entry points use
    for node in nodes:
        executor.add_node(node)
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()
    try:
        yield executor
    finally:
        executor.shutdown(timeout_sec=2.0)
        thread.join(timeout=2.0)


def call(node: Node, srv_type: Any, name: str, request: Any, timeout: float = 5.0) -> Any:
    """Call a service from a node that is being spun elsewhere; return the response."""
    client = node.create_client(srv_type, name)
    if not client.wait_for_service(timeout_sec=timeout):
        raise AssertionError(f"service {name} did not appear within {timeout} s")
    future = client.call_async(request)
    done = threading.Event()
    future.add_done_callback(lambda _f: done.set())
    if not done.wait(timeout):
        raise AssertionError(f"service {name} did not answer within {timeout} s")
    node.destroy_client(client)
    return future.result()


def sim_boards(driver: DriverNode) -> list[PtyBoardRunner]:
    """The simulated boards the driver started on port 'sim' (none while unconfigured)."""
    return sim_runners(driver.hardware.transports if driver.hardware is not None else None)


def hardware_of(driver: DriverNode) -> GripperHardware:
    """The driver's hardware as it is now (a fresh one after each configure)."""
    assert driver.hardware is not None, "the driver is not configured"
    return driver.hardware
