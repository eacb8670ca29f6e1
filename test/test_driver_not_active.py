"""A driver that is not active never commands the board, whatever is set or called.

Every parameter that applies at once (each alone, all in one call, all atomically), every
service, a setpoint and a reconnect, in each lifecycle state the driver can be in with a board
on its port: unconfigured (before the first configure, after cleanup, after on_error), inactive
(before and after being active), active. On the simulated board and on the reference firmware.
The verdict is the wire (wire_tap.py: every frame the board received), never the driver's own
bookkeeping: outside active nothing but VENT, LIM and the link's housekeeping reaches the board,
and it never inflates; while active the same inputs bring the board's setpoint and its own limit
down at once.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
from helpers import sim_runner, wait_until
from lifecycle_helpers import RosoutLog, change_state, get_state, set_parameter
from rcl_interfaces.srv import SetParameters, SetParametersAtomically
from rclpy.node import Node
from rclpy.parameter import Parameter
from ros_helpers import call, overrides, ros_context, spinning
from std_msgs.msg import Float64
from std_srvs.srv import SetBool, Trigger
from wire_tap import WireTap, commands

from octogripper_ros.emulated import EmulatedBoard
from octogripper_ros.link import wire as p
from octogripper_ros.nodes.driver_node import DriverNode
from octogripper_ros.nodes.driver_params import PARAMS
from octogripper_ros.parameters import Change, Param

pytestmark = pytest.mark.ros

DRIVER = "/octogripper_driver"
LIVE = [spec for spec in PARAMS if spec.change is Change.LIVE]
DEFAULT_MAX_KPA = 250.0


def fresh(spec: Param, old: Any) -> Any:
    """Another valid value: the maximum lowered (the one way it applies at once), the rest
    nudged inside their ranges."""
    if isinstance(spec.default, str):
        return "tapped_hand" if old != "tapped_hand" else "tapped_hand_2"
    assert spec.low is not None and spec.high is not None
    new = round(old * (0.85 if spec.name == "max_inflation_kpa" else 0.9), 1)
    return new if new >= spec.low else round(old * 1.1, 1)


@dataclass
class Drive:
    user: Node
    driver: DriverNode
    tap: WireTap
    log: RosoutLog
    commanded_kpa: float = 0.0  # the last inflation the test asked for while active

    def services(self) -> dict[str, tuple[bool, str]]:
        answers = {}
        for on in (True, False):
            answer = call(self.user, SetBool, "set_vacuum", SetBool.Request(data=on))
            answers[f"set_vacuum {on}"] = (answer.success, answer.message)
        for name in ("clear_faults", "vent"):
            answer = call(self.user, Trigger, name, Trigger.Request())
            answers[name] = (answer.success, answer.message)
        return answers

    def set_all(self, atomically: bool) -> list[bool]:
        params = [
            Parameter(s.name, value=fresh(s, self.driver.values[s.name])).to_parameter_msg()
            for s in LIVE
        ]
        if atomically:
            request = SetParametersAtomically.Request(parameters=params)
            name = f"{DRIVER}/set_parameters_atomically"
            return [call(self.user, SetParametersAtomically, name, request).result.successful]
        request = SetParameters.Request(parameters=params)
        results = call(self.user, SetParameters, f"{DRIVER}/set_parameters", request).results
        return [r.successful for r in results]

    def limit_on_the_wire(self, since: int, kpa: float) -> bool:
        return any(
            f.kind == p.Kind.SET_LIMITS and f.fields[0] == f"{kpa:g}"
            for f in self.tap.frames(since)
        )


def every_input(drive: Drive, state: str) -> tuple[int, float]:
    """Every parameter that applies at once, every service, a setpoint: the answers as the
    state says. Returns where the wire stood before, and when (for the board's readings)."""
    assert get_state(drive.user, DRIVER) == state
    mark, started = drive.tap.caught_up_mark(), time.monotonic()
    for spec in LIVE:
        new = fresh(spec, drive.driver.values[spec.name])
        assert set_parameter(drive.user, DRIVER, spec.name, new) == (True, ""), spec.name
    assert drive.set_all(atomically=False) == [True] * len(LIVE)
    assert drive.set_all(atomically=True) == [True]
    lowered = drive.driver.values["max_inflation_kpa"]
    raised = set_parameter(drive.user, DRIVER, "max_inflation_kpa", lowered + 10.0)
    port_closed = state in ("unconfigured", "finalized")
    assert raised[0] is port_closed, raised  # the next configure's, then
    if raised[0]:
        assert set_parameter(drive.user, DRIVER, "max_inflation_kpa", lowered) == (True, "")
    answers = drive.services()
    if state == "active":  # carried out: done, or the board's or the link's own answer
        refusals = [w for _, w in answers.values() if "driver is " in w or "not commanding" in w]
        assert refusals == [], answers
    else:
        refused = {n: a for n, a in answers.items() if not (n == "vent" and state == "inactive")}
        assert not any(ok for ok, _ in refused.values()), answers
        assert all(f"driver is {state}" in why for _, why in refused.values()), answers
        ignored = len(drive.log.matching(f"ignored: the driver is {state}"))
        publish_setpoint(drive, 100.0)
        wait_until(
            lambda: len(drive.log.matching(f"ignored: the driver is {state}")) > ignored,
            5.0,
            "the setpoint's refusal",
        )
    if not port_closed:
        wait_until(lambda: drive.limit_on_the_wire(mark, lowered), 5.0, "the lowered LIM")
    else:  # raising is for the next configure: back to the default for the next state
        assert set_parameter(drive.user, DRIVER, "max_inflation_kpa", DEFAULT_MAX_KPA)[0]
    return mark, started


def publish_setpoint(drive: Drive, kpa: float) -> None:
    publisher = drive.user.create_publisher(Float64, "inflation_setpoint", 10)
    wait_until(lambda: publisher.get_subscription_count() > 0, 5.0, "the driver's subscription")
    publisher.publish(Float64(data=kpa * 1000.0))
    drive.user.destroy_publisher(publisher)


def inflate(drive: Drive) -> float:
    """To 80 % of the present maximum, as the board reports it (on/off valves hold it within a
    few kPa)."""
    target, started = 0.8 * drive.driver.values["max_inflation_kpa"], time.monotonic()
    drive.commanded_kpa = target
    publish_setpoint(drive, target)
    wait_until(
        lambda: any(kpa > target - 5.0 for kpa in drive.tap.inflation_since(started)),
        20.0,
        "the board inflated",
    )
    return target


def assert_nothing_commanded(drive: Drive, mark: int, started: float, port_open: bool) -> None:
    """Nothing but VENT, LIM and housekeeping on the wire since `mark` (with the port closed,
    at most the closing transition's VENT); the board never rose above where it was and ends
    vented."""
    frames = drive.tap.frames(mark)
    assert commands(frames) == []
    if not port_open:  # at most the last words of the transition that closed it, in the pty
        assert {f.kind for f in frames} <= {p.Kind.VENT, p.Kind.HEARTBEAT}
    # What the board reports, while it reports (a board whose host went quiet may not).
    readings = drive.tap.inflation_since(started)
    if readings:
        # A board may finish the rise it was commanded while active, never go past it.
        assert max(readings) <= max(readings[0], drive.commanded_kpa) + 5.0
        wait_until(lambda: drive.tap.inflation_since(0.0)[-1] < 5.0, 10.0, "the board vented")
        assert commands(drive.tap.frames(mark)) == []


def link_up(drive: Drive) -> bool:
    hardware = drive.driver.hardware
    return hardware is not None and hardware.connected


@pytest.fixture(params=["sim", "firmware"])
def board_path(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[Path]:
    path = tmp_path / "board"
    if request.param == "sim":
        runner = sim_runner(scene="empty", link_path=str(path)).start()
        yield path
        runner.stop()
    else:
        board = EmulatedBoard(link_path=path, scene="empty", seed=1).start()
        yield path
        board.stop()


@pytest.fixture
def drive(board_path: Path) -> Iterator[Drive]:
    tap = WireTap(board_path, board_path.with_name("link"))
    try:
        with ros_context() as context:
            driver = DriverNode(
                context=context,
                parameter_overrides=overrides(
                    port=str(tap.link_path),
                    autostart=False,
                    publish_rate_hz=100.0,
                    reconnect_period_s=0.1,
                ),
            )
            user = Node("user", context=context)
            log = RosoutLog(user, "octogripper_driver")
            try:
                with spinning(context, driver, user):
                    yield Drive(user, driver, tap, log)
            finally:
                driver.close()
                driver.destroy_node()
                user.destroy_node()
    finally:
        tap.stop()


def test_in_no_state_but_active_does_any_input_command_the_board(drive: Drive) -> None:
    def transition(name: str) -> None:
        assert change_state(drive.user, DRIVER, name), name

    mark, started = every_input(drive, "unconfigured")  # before the first configure
    assert_nothing_commanded(drive, mark, started, port_open=False)

    transition("configure")
    wait_until(lambda: link_up(drive), 10.0, "connected")
    mark, started = every_input(drive, "inactive")  # never active yet
    assert_nothing_commanded(drive, mark, started, port_open=True)

    transition("activate")
    inflated = inflate(drive)
    mark, _ = every_input(drive, "active")  # lowered at once: the board's setpoint and LIM
    lowered = drive.driver.values["max_inflation_kpa"]
    setpoints = [float(f.fields[0]) for f in drive.tap.frames(mark) if f.kind == "INF"]
    assert setpoints and max(setpoints) < inflated
    accepted = [f for f in drive.tap.answers() if f.kind == "OK" and f.fields[0] == "LIM"]
    assert accepted[-1].fields[1] == f"{lowered:g}"  # the board took its new limit

    inflate(drive)  # the red team's case: inflated, deactivated, then lowered
    transition("deactivate")
    mark, started = every_input(drive, "inactive")
    drive.tap.cut()  # and a reconnect while inactive: its handshake, nothing more
    wait_until(lambda: not link_up(drive), 5.0, "the link lost")
    drive.tap.plug()
    wait_until(lambda: link_up(drive), 10.0, "connected")
    assert drive.driver.values["max_inflation_kpa"] < lowered
    assert_nothing_commanded(drive, mark, started, port_open=True)

    transition("cleanup")
    mark, started = every_input(drive, "unconfigured")
    assert_nothing_commanded(drive, mark, started, port_open=False)

    transition("configure")
    wait_until(lambda: link_up(drive), 10.0, "connected")
    transition("activate")
    inflate(drive)
    drive.tap.cut()
    wait_until(lambda: not link_up(drive), 5.0, "the link lost")
    assert not change_state(drive.user, DRIVER, "deactivate")  # cannot vent: on_error
    drive.tap.plug()
    mark, started = every_input(drive, "unconfigured")  # after on_error
    assert_nothing_commanded(drive, mark, started, port_open=False)
    transition("configure")
    wait_until(lambda: link_up(drive), 10.0, "connected")
    mark, started = every_input(drive, "inactive")
    assert_nothing_commanded(drive, mark, started, port_open=True)

    transition("shutdown")  # finalized: the node lives on in a process that hosts others
    mark, started = every_input(drive, "finalized")
    assert_nothing_commanded(drive, mark, started, port_open=False)
