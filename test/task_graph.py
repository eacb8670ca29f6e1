"""A driver + task node graph on the simulated board, for integration tests (real rclpy)."""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path

import yaml
from action_client import GripperClient
from helpers import wait_until
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile
from ros_helpers import (
    RIG_LINK,
    RIG_TASK_LINK_TIMEOUT_S,
    call,
    hardware_of,
    overrides,
    ros_context,
    sim_boards,
    spinning,
)
from std_msgs.msg import String
from std_srvs.srv import Trigger

from octogripper_ros.nodes.driver_node import DriverNode
from octogripper_ros.nodes.task_node import TaskNode
from octogripper_ros.resources import config_dir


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
    executor_add: Callable[[Iterable[Node]], object]  # set while the graph spins

    def __init__(self, driver: DriverNode, task: TaskNode, user: Node) -> None:
        """Made before the nodes spin: rclpy's ActionClient joins its node's waitables before it
        has its lock (ros2/rclpy#1589), so one made on a spinning node can be met half made."""
        self.driver, self.task, self.user = driver, task, user
        self.phases: list[str] = []
        self.lock = threading.Lock()
        latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        user.create_subscription(String, "task_phase", self._on_phase, latched)
        self.gripper = GripperClient(user)  # the gripper_cmd action, as MoveIt drives it
        self.other_gripper = GripperClient(user)  # a second client (a BT beside MoveIt)

    def _on_phase(self, msg: String) -> None:
        with self.lock:
            if not self.phases or self.phases[-1] != msg.data:
                self.phases.append(msg.data)

    def trigger(self, name: str, timeout: float = 30.0) -> Trigger.Response:
        return call(self.user, Trigger, name, Trigger.Request(), timeout)

    @property
    def board(self):
        return sim_boards(self.driver)[0].board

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
            parameter_overrides=overrides(
                **{
                    "sim_scene": scene,
                    "reconnect_period_s": 0.1,
                    **RIG_LINK,
                    **driver_params,
                }
            ),
        )
        task = TaskNode(
            context=context,
            parameter_overrides=overrides(profile=profile, link_timeout_s=RIG_TASK_LINK_TIMEOUT_S),
        )
        user = Node("user", context=context)
        g = Graph(driver, task, user)
        try:
            with spinning(context, driver, task, user) as executor:
                g.executor_add = lambda nodes: [executor.add_node(n) for n in nodes]
                assert hardware_of(driver).wait_connected(5.0)
                wait_until(lambda: not task.not_ready(), 5.0, "the task ready")
                wait_until(lambda: g.phase() == "idle", 5.0, "the latched phase")
                yield g
        finally:
            driver.close()  # stop the I/O threads before their publishers go away
            for node in (driver, task, user):
                node.destroy_node()


def assert_safe(g: Graph) -> None:
    wait_until(lambda: g.board.world.inflation.pressure_kpa < 5.0, 3.0, "inflation vented")
    assert g.board.inflation_setpoint_kpa == 0.0
