"""A driver + task node graph on the simulated board, for benchmark scripts (real rclpy)."""

from __future__ import annotations

import os
import random
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ.setdefault("ROS_DOMAIN_ID", str(random.SystemRandom().randint(1, 101)))

import rclpy
import yaml
from control_msgs.action import GripperCommand
from rclpy.action import ActionClient
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile
from std_msgs.msg import String
from std_srvs.srv import Trigger

from octogripper_ros.nodes.common import make_executor
from octogripper_ros.nodes.driver_node import DriverNode
from octogripper_ros.nodes.task_node import TaskNode
from octogripper_ros.resources import config_dir
from octogripper_ros.sim.factory import sim_runners
from octogripper_ros.sim.pty_runner import PtyBoardRunner


def sim_boards(driver: DriverNode) -> list[PtyBoardRunner]:
    """The simulated boards the driver started on port 'sim'."""
    return sim_runners(driver.hardware.transports if driver.hardware is not None else None)


def write_yaml(path: Path, data: dict) -> str:
    path.write_text(yaml.safe_dump(data))
    return str(path)


def profile_with(tmp: Path, name: str, **task: object) -> str:
    data = yaml.safe_load((config_dir("profiles") / "alpha_4_5.yaml").read_text())
    data["task"].update(task)
    return write_yaml(tmp / f"{name}.yaml", data)


@dataclass
class Graph:
    driver: DriverNode
    task: TaskNode
    user: Node
    phases: list[str] = field(default_factory=list)
    lock: threading.Lock = field(default_factory=threading.Lock)

    def watch_phase(self) -> None:
        """Called before the nodes spin: rclpy's ActionClient joins its node's waitables before
        it has its lock (ros2/rclpy#1589), so one made on a spinning node can be met half made."""
        latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.user.create_subscription(String, "task_phase", self._on_phase, latched)
        self.start_client = self.user.create_client(Trigger, "start_task")
        self.gripper_client = ActionClient(self.user, GripperCommand, "gripper_cmd")

    def _on_phase(self, msg: String) -> None:
        with self.lock:
            if not self.phases or self.phases[-1] != msg.data:
                self.phases.append(msg.data)

    def phase(self) -> str:
        with self.lock:
            return self.phases[-1] if self.phases else ""

    @property
    def board(self):
        return sim_boards(self.driver)[0].board


@contextmanager
def graph(scene: str, profile: str, noise_kpa: float, seed: int) -> Iterator[Graph]:
    context = Context()
    rclpy.init(context=context)
    driver = DriverNode(
        context=context,
        parameter_overrides=[
            Parameter("sim_scene", value=scene),
            Parameter("sim_noise_kpa", value=noise_kpa),
            Parameter("reconnect_period_s", value=0.1),
        ],
    )
    task = TaskNode(context=context, parameter_overrides=[Parameter("profile", value=profile)])
    user = Node("bench_user", context=context)
    g = Graph(driver, task, user)
    g.watch_phase()
    executor = make_executor(context)
    for node in (driver, task, user):
        executor.add_node(node)
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()
    try:
        yield g
    finally:
        executor.shutdown(timeout_sec=2.0)
        thread.join(timeout=2.0)
        driver.close()
        for node in (driver, task, user):
            node.destroy_node()
        context.try_shutdown()
