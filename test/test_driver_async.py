"""No driver callback waits on the wire: services answer asynchronously, the rest goes on.

The driver spins alone on its own executor (as `ros2 run` runs it) and the user is another
participant, so nothing else keeps the driver's executor awake.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import ExitStack
from typing import Any

import pytest
from helpers import wait_until
from rclpy.node import Node
from ros_helpers import hardware_of, overrides, ros_context, sim_boards, spinning
from std_msgs.msg import Float64
from std_srvs.srv import SetBool, Trigger
from test_driver_node import Probe

from octogripper_ros.link import wire as p
from octogripper_ros.nodes.driver_node import DriverNode

pytestmark = pytest.mark.ros


class Call:
    """A service call in flight from the user's node."""

    def __init__(self, node: Node, srv_type: type, name: str, request: object) -> None:
        client = node.create_client(srv_type, name)
        assert client.wait_for_service(timeout_sec=5.0), name
        self.done = threading.Event()
        self.future = client.call_async(request)
        self.future.add_done_callback(lambda _f: self.done.set())

    def result(self, timeout: float) -> Any:  # the service's Response (rclpy is untyped)
        assert self.done.wait(timeout), "no answer"
        return self.future.result()


@pytest.fixture
def apart() -> Iterator[tuple[ExitStack, Probe]]:
    """A user's probe on a context and executor of its own; the test adds the driver."""
    with ExitStack() as stack:
        context = stack.enter_context(ros_context())
        probe = Probe(Node("probe", context=context))
        stack.callback(probe.node.destroy_node)
        stack.enter_context(spinning(context, probe.node))
        yield stack, probe


def start_driver(stack: ExitStack, **params: object) -> DriverNode:
    context = stack.enter_context(ros_context())
    driver = DriverNode(context=context, parameter_overrides=overrides(**params))
    stack.callback(driver.destroy_node)
    stack.callback(driver.close)
    stack.enter_context(spinning(context, driver))
    assert hardware_of(driver).wait_connected(5.0)
    return driver


def test_services_answer_when_the_driver_spins_alone(apart) -> None:
    stack, probe = apart
    start_driver(stack, shape_rate_hz=0.0)
    for srv_type, name, request in (
        (Trigger, "vent", Trigger.Request()),
        (Trigger, "clear_faults", Trigger.Request()),
        (SetBool, "set_vacuum", SetBool.Request(data=True)),
    ):
        answer = Call(probe.node, srv_type, name, request).result(3.0)
        assert answer.success, (name, answer.message)


def test_while_a_service_waits_on_a_frozen_board_the_driver_goes_on(apart) -> None:
    stack, probe = apart
    # The figure: ack_timeout_s 2, retries 4 kept every callback waiting ~10 s.
    driver = start_driver(stack, vacuum_port="sim", ack_timeout_s=2.0, retries=1)
    regulator, generator = sim_boards(driver)
    wire_log: list[tuple[float, bytes]] = []
    generator.wire_log = wire_log
    generator.board.faults_injected.frozen = True
    pending = Call(probe.node, SetBool, "set_vacuum", SetBool.Request(data=True))
    # Meanwhile the control loop ramps a setpoint to the other board,
    wait_until(
        lambda: (
            probe.setpoint.publish(Float64(data=80_000.0)),
            regulator.board.inflation_setpoint_kpa == 80.0,
        )[1],
        2.0,
        "the setpoint applied",
    )
    # diagnostics go on,
    seen = len(probe.diagnostics)
    wait_until(lambda: len(probe.diagnostics) > seen, 1.5, "diagnostics")
    assert not pending.done.is_set(), "set_vacuum answered before its tries ran out"
    # A vent reaches the frozen board's wire at once, ahead of the outstanding VAC, which it
    # supersedes: set_vacuum answers that the vent overtook it.
    vent = Call(probe.node, Trigger, "vent", Trigger.Request())

    def vent_on_the_wire() -> bool:
        decoder = p.FrameDecoder()
        frames = [f for _t, data in list(wire_log) for f in decoder.feed(data)]
        return any(f.kind == p.Kind.VENT for f in frames)

    wait_until(vent_on_the_wire, 1.0, "VENT at the frozen board")
    answer = pending.result(1.0)
    assert not answer.success and "overtaken by VENT" in answer.message
    wait_until(lambda: regulator.board.inflation_setpoint_kpa == 0.0, 2.0, "the regulator vented")
    assert not vent.done.is_set()  # the frozen board never confirms it: answered after its tries
