"""task_node + driver_node + simulated board, real rclpy: the grip task end to end."""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
import yaml
from helpers import wait_until
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile
from ros_helpers import call, overrides, ros_context, spinning
from std_msgs.msg import String
from std_srvs.srv import Trigger

from octogripper_ros.nodes.common import ParameterError
from octogripper_ros.nodes.driver_node import DriverNode
from octogripper_ros.nodes.task_node import TaskNode
from octogripper_ros.resources import config_dir

pytestmark = pytest.mark.ros
TASK_ORDER = ["attach", "lift", "wrap", "transport", "deliver", "release", "idle"]


def fast_profile(tmp_path: Path, **task: object) -> str:
    """The shipped alpha 4.5 profile with the arm motions shortened for tests."""
    data = yaml.safe_load((config_dir("profiles") / "alpha_4_5.yaml").read_text())
    data["task"].update(
        {
            "lift_s": 0.3,
            "transport_s": 1.5,
            "wrap_s": 0.4,
            "seal_settle_s": 0.2,
            "attach_timeout_s": 4.0,
            "release_s": 0.5,
            **task,
        }
    )
    path = tmp_path / "fast.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


def scene_file(tmp_path: Path, name: str, **obj: object) -> str:
    data = yaml.safe_load((config_dir("scenes") / f"{name}.yaml").read_text())
    if obj:
        data["object"].update(obj)
    path = tmp_path / f"{name}_test.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


class Graph:
    def __init__(self, driver: DriverNode, task: TaskNode, user: Node) -> None:
        self.driver, self.task, self.user = driver, task, user
        self.phases: list[str] = []
        self.lock = threading.Lock()
        latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        user.create_subscription(String, "task_phase", self._on_phase, latched)

    def _on_phase(self, msg: String) -> None:
        with self.lock:
            if not self.phases or self.phases[-1] != msg.data:
                self.phases.append(msg.data)

    def trigger(self, name: str, timeout: float = 30.0) -> Trigger.Response:
        return call(self.user, Trigger, name, Trigger.Request(), timeout)

    @property
    def board(self):
        return self.driver.hardware.runners[0].board

    def phase(self) -> str:
        with self.lock:
            return self.phases[-1] if self.phases else ""

    def wait_phase(self, phase: str, timeout: float = 15.0) -> None:
        wait_until(lambda: self.phase() == phase, timeout, f"phase {phase}")


@contextmanager
def graph(scene: str, profile: str, **driver_params: object) -> Iterator[Graph]:
    with ros_context() as context:
        driver = DriverNode(
            context=context,
            parameter_overrides=overrides(sim_scene=scene, reconnect_period_s=0.1, **driver_params),
        )
        task = TaskNode(context=context, parameter_overrides=overrides(profile=profile))
        user = Node("user", context=context)
        g = Graph(driver, task, user)
        try:
            with spinning(context, driver, task, user):
                assert driver.hardware.wait_connected(5.0)
                wait_until(lambda: task._last_sample is not None, 5.0, "task sees pressures")
                wait_until(lambda: g.phase() == "idle", 5.0, "the latched phase")
                yield g
        finally:
            driver.close()  # stop the I/O threads before their publishers go away
            for node in (driver, task, user):
                node.destroy_node()


def assert_safe(g: Graph) -> None:
    wait_until(lambda: g.board.world.inflation.pressure_kpa < 5.0, 3.0, "inflation vented")
    assert g.board.inflation_setpoint_kpa == 0.0


def test_whole_sequence_on_the_sheet_in_order(tmp_path: Path) -> None:
    with graph(scene_file(tmp_path, "sheet", contact_delay_s=0.5), fast_profile(tmp_path)) as g:
        response = g.trigger("start_task")
        assert response.success, response.message
        g.wait_phase("idle", 20.0)
        seen = g.phases[g.phases.index("attach") :]
        # A latched topic keeps only the newest phase, so a zero-length phase (deliver takes
        # 0 s in the sheet task) may be overtaken; everything seen is in order, nothing else.
        assert seen == [p for p in TASK_ORDER if p in seen], g.phases
        assert {"attach", "lift", "wrap", "transport", "release", "idle"} <= set(seen)
        assert g.board.max_inflation_seen_kpa == pytest.approx(250.0, abs=6.0)  # it did wrap
        assert g.task.core.machine.last_finished.outcome == "delivered"
        assert_safe(g)
        assert g.board.world.vacuum.level_kpa == 0.0


def test_grip_answers_once_held_then_release(tmp_path: Path) -> None:
    with graph(scene_file(tmp_path, "sheet", contact_delay_s=0.5), fast_profile(tmp_path)) as g:
        response = g.trigger("grip")
        assert response.success, response.message
        assert "held" in response.message
        assert g.phase() == "hold"
        assert g.board.world.contact.state == "sealed"
        refused = g.trigger("start_task")
        assert not refused.success and "refused" in refused.message
        assert g.phase() == "hold"  # the refusal changed nothing
        assert g.trigger("release").success
        g.wait_phase("idle")
        assert_safe(g)


def test_no_object_attach_times_out_and_ends_safe(tmp_path: Path) -> None:
    with graph("empty", fast_profile(tmp_path, attach_timeout_s=1.5)) as g:
        response = g.trigger("grip")
        assert not response.success
        assert "attach_timeout" in response.message
        assert g.phase() == "fault"
        assert_safe(g)
        wait_until(lambda: g.board.world.vacuum.level_kpa == 0.0, 3.0, "vacuum off")


def test_slip_in_transport_is_detected_and_ends_safe(tmp_path: Path) -> None:
    scene = scene_file(
        tmp_path, "slip", contact_delay_s=0.5, disturbance={"after_seal_s": 1.6, "load_n": 3.0}
    )
    with graph(scene, fast_profile(tmp_path, transport_s=3.0)) as g:
        assert g.trigger("start_task").success
        g.wait_phase("fault", 20.0)
        finished = g.task.core.machine.last_finished
        assert finished.reason == "object_lost"
        assert "transport" in g.phases
        assert g.board.world.contact.detached_at is not None  # the scene really let go
        assert_safe(g)


def test_link_cut_mid_task_aborts_safe_with_the_reason(tmp_path: Path) -> None:
    with graph(
        scene_file(tmp_path, "sheet", contact_delay_s=0.5), fast_profile(tmp_path, transport_s=5.0)
    ) as g:
        assert g.trigger("start_task").success
        g.wait_phase("transport", 15.0)
        g.driver.hardware.runners[0].cut_link()
        g.wait_phase("fault", 5.0)
        assert g.task.core.machine.last_finished.reason == "link_lost"
        # The board, alone, vents on its watchdog.
        wait_until(lambda: g.board.world.inflation.pressure_kpa < 5.0, 3.0, "board vented")
        assert g.board.world.vacuum.level_kpa == 0.0


def test_calls_in_the_wrong_phase_are_refused_and_change_nothing(tmp_path: Path) -> None:
    with graph(scene_file(tmp_path, "sheet", contact_delay_s=0.5), fast_profile(tmp_path)) as g:
        refused = g.trigger("release")
        assert not refused.success and "refused" in refused.message
        assert g.phase() == "idle"
        assert g.trigger("start_task").success
        g.wait_phase("lift", 10.0)
        for name in ("grip", "start_task"):
            response = g.trigger(name)
            assert not response.success and "busy" in response.message
        assert g.phase() == "lift"
        assert g.trigger("abort").success
        g.wait_phase("idle", 3.0)
        assert_safe(g)


def test_bad_profile_stops_the_node_naming_it(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("task:\n  wrap_kpa: lots\n")
    for profile, name in ((str(bad), "wrap_kpa"), ("no_such_profile", "profile")):
        with ros_context() as context, pytest.raises(ParameterError, match=name):
            TaskNode(context=context, parameter_overrides=overrides(profile=profile))
