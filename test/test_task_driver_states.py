"""The task node over a driver in every lifecycle state and with its cable pulled (real rclpy):
it tells each cause once (not a line a second), and grip says what is true."""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import pytest
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from helpers import wait_until
from lifecycle_helpers import RosoutLog, change_state
from rclpy.node import Node
from ros_helpers import RIG_LINK, call, hardware_of, overrides, ros_context, sim_boards, spinning
from std_srvs.srv import Trigger
from task_graph import fast_profile, scene_file

from octogripper_ros.driver_report import DriverReport
from octogripper_ros.link import LinkState
from octogripper_ros.nodes import driver_state
from octogripper_ros.nodes.driver_node import DriverNode
from octogripper_ros.nodes.task_node import TaskNode

pytestmark = pytest.mark.ros
DRIVER = "octogripper_driver"


@dataclass
class Rig:
    driver: DriverNode
    task: TaskNode
    user: Node
    log: RosoutLog  # the task node's lines

    def __post_init__(self) -> None:
        self.lock = threading.Lock()
        self.states: list[DriverReport] = []
        self.user.create_subscription(
            DiagnosticStatus, driver_state.TOPIC, self._on_state, driver_state.QOS
        )

    def _on_state(self, msg: DiagnosticStatus) -> None:
        if msg.name != driver_state.NAME:
            return  # not the driver's (a test's bogus one)
        with self.lock:
            self.states.append(driver_state.read(msg))

    def wait_states(
        self, n: int, link: LinkState | None = None, active: bool | None = None
    ) -> None:
        """`n` more driver_state messages (1 Hz), the last of them with that link and active."""
        with self.lock:
            start = len(self.states)

        def seen() -> bool:
            with self.lock:
                new = self.states[start:]
            if len(new) < n:
                return False
            last = new[-1]
            return link in (None, last.state.link) and active in (None, last.active)

        wait_until(seen, n + 10.0, f"{n} driver_state messages with {link=}, {active=}")

    def grip(self) -> Trigger.Response:
        return call(self.user, Trigger, "grip", Trigger.Request(), 30.0)

    def told(self, cause: str) -> list[str]:
        """The task node's lines that tell `cause` (not the ones saying it cleared)."""
        return [line for line in self.log.matching(cause) if line.startswith(cause)]

    def lines(self, text: str) -> list[str]:
        return self.log.matching(text)


@contextmanager
def rig(tmp_path: Path, **driver_params: object) -> Iterator[Rig]:
    scene = scene_file(tmp_path, "sheet", contact_delay_s=0.5)
    with ros_context() as context:
        driver = DriverNode(
            context=context,
            parameter_overrides=overrides(
                sim_scene=scene, reconnect_period_s=0.1, **{**RIG_LINK, **driver_params}
            ),
        )
        # A pressure timeout longer than a loaded machine's stalls: the causes here are the
        # driver's own word (the quiet stream is test_driver_watch.py's).
        profile = fast_profile(tmp_path)
        task = TaskNode(
            context=context, parameter_overrides=overrides(profile=profile, link_timeout_s=5.0)
        )
        user = Node("user", context=context)
        r = Rig(driver, task, user, RosoutLog(user, "octogripper_task"))
        try:
            with spinning(context, driver, task, user):
                yield r
        finally:
            driver.close()
            for node in (driver, task, user):
                node.destroy_node()


def test_each_lifecycle_state_is_told_once_and_grip_says_what_is_true(tmp_path: Path) -> None:
    with rig(tmp_path, autostart=False) as r:
        r.wait_states(4, link=LinkState.DISCONNECTED)  # 4 s of the unconfigured driver's 1 Hz state
        refused = r.grip()
        assert not refused.success and "driver is not configured" in refused.message
        told = r.told("driver reports the link disconnected: driver is not configured")
        assert len(told) == 1 and not r.lines("link_lost in idle")

        assert change_state(r.user, DRIVER, "configure")
        r.wait_states(4, link=LinkState.CONNECTED, active=False)
        refused = r.grip()
        assert not refused.success
        assert "driver is connected but not active" in refused.message
        assert "link to the board is down" not in refused.message
        assert len(r.told("driver is connected but not active")) == 1

        assert change_state(r.user, DRIVER, "activate")
        wait_until(lambda: not r.task.not_ready(), 5.0, "the task ready")
        wait_until(lambda: bool(r.lines("driver ready; cleared")), 3.0, "the cause cleared")
        assert not r.lines("no pressure readings")  # activated: not a stream gone quiet
        assert r.grip().success

        assert change_state(r.user, DRIVER, "deactivate")
        r.wait_states(3, active=False)
        assert "driver is connected but not active" in r.grip().message
        assert len(r.told("driver is connected but not active")) == 2  # once each time


def test_a_pulled_cable_is_told_once_and_its_return_once(tmp_path: Path) -> None:
    with rig(tmp_path) as r:
        assert hardware_of(r.driver).wait_connected(5.0)
        wait_until(lambda: not r.task.not_ready(), 5.0, "the task ready")
        board = sim_boards(r.driver)[0]
        board.cut_link()
        r.wait_states(4)  # the driver retrying at 10 Hz, its state at 1 Hz
        assert r.states[-1].state.link is not LinkState.CONNECTED
        refused = r.grip()
        assert not refused.success and "driver reports the link" in refused.message
        assert len(r.told("driver reports the link")) == 1
        board.restore_link()
        wait_until(lambda: not r.task.not_ready(), 10.0, "the task ready again")
        wait_until(lambda: bool(r.lines("driver ready; cleared")), 3.0, "the cause cleared")
        assert len(r.told("driver reports the link")) == 1
        assert r.grip().success


def test_a_driver_state_that_says_no_state_is_ignored_and_told_once(tmp_path: Path) -> None:
    """Another node publishing on driver_state (a typo'd key, a stale tool): the task node
    says so once and goes on with what the driver itself says."""
    with rig(tmp_path) as r:
        wait_until(lambda: not r.task.not_ready(), 5.0, "the task ready")
        bogus = r.user.create_publisher(DiagnosticStatus, driver_state.TOPIC, driver_state.QOS)
        message = DiagnosticStatus(values=[KeyValue(key="link", value="disconnected")])
        for _ in range(3):
            bogus.publish(message)
        wait_until(lambda: bool(r.lines("a driver_state message ignored")), 5.0, "told")
        r.wait_states(2)  # the driver's own, after the bogus ones
        (told,) = r.told("a driver_state message ignored")
        assert "driver_state without link_message" in told
        assert not r.task.not_ready() and r.grip().success  # the driver's word stands
