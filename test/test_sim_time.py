"""use_sim_time: hardware timing runs on the steady clock, message stamps on the node's clock."""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from helpers import wait_until
from lifecycle_helpers import RosoutLog
from rclpy.node import Node
from ros_helpers import RIG_LINK, hardware_of, overrides, ros_context, spinning
from rosgraph_msgs.msg import Clock
from task_graph import Graph, assert_safe, fast_profile, scene_file
from test_driver_node import Probe

from octogripper_ros.nodes.driver_node import DriverNode
from octogripper_ros.nodes.task_node import TaskNode

pytestmark = pytest.mark.ros
SIM_T0 = 1000.0  # a simulator's clock, far from the wall clock (1.8e9 s)


def seconds(stamp: Time) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


@contextmanager
def sim_time_graph(scene: str, profile: str) -> Iterator[tuple[Graph, Probe, RosoutLog]]:
    with ros_context() as context:
        sim = overrides(use_sim_time=True)
        driver = DriverNode(
            context=context, parameter_overrides=[*sim, *overrides(sim_scene=scene, **RIG_LINK)]
        )
        task = TaskNode(context=context, parameter_overrides=[*sim, *overrides(profile=profile)])
        user = Node("user", context=context)
        probe = Probe(Node("probe", context=context))
        g, log = Graph(driver, task, user), RosoutLog(user, "octogripper_driver")
        try:
            with spinning(context, driver, task, user, probe.node):
                assert hardware_of(driver).wait_connected(5.0)
                wait_until(lambda: g.phase() == "idle", 5.0, "the latched phase")
                yield g, probe, log
        finally:
            driver.close()
            for node in (driver, task, user, probe.node):
                node.destroy_node()


def test_without_a_clock_the_sheet_task_completes_and_stamps_are_zero_with_a_warning(
    tmp_path: Path,
) -> None:
    with sim_time_graph(scene_file(tmp_path, "sheet"), fast_profile(tmp_path)) as (g, probe, log):
        wait_until(lambda: len(probe.inflation) > 10, 5.0, "pressures")
        assert g.trigger("start_task").success
        wait_until(lambda: "transport" in g.phases and g.phase() == "idle", 20.0, "task done")
        assert g.phases[g.phases.index("attach") :][:4] == ["attach", "lift", "wrap", "transport"]
        assert g.board.max_inflation_seen_kpa > 200.0  # the wrap really inflated the arm
        assert_safe(g)
        with probe.lock:
            assert seconds(probe.inflation[-1].header.stamp) == 0.0  # no /clock: time 0
        wait_until(lambda: log.matching("no /clock has arrived", "warn"), 3.0, "the warning")
        assert len(log.matching("no /clock has arrived")) == 1


def test_with_a_clock_stamps_follow_it(tmp_path: Path) -> None:
    with sim_time_graph(scene_file(tmp_path, "sheet"), fast_profile(tmp_path)) as (g, probe, _):
        clock_pub = g.user.create_publisher(Clock, "/clock", 10)
        start, stop = time.monotonic(), threading.Event()

        def tick() -> None:  # a simulator at 1000 s, running at wall speed
            while not stop.wait(0.01):
                sim = SIM_T0 + time.monotonic() - start
                clock_pub.publish(Clock(clock=Time(sec=int(sim), nanosec=int((sim % 1) * 1e9))))

        thread = threading.Thread(target=tick, daemon=True)
        thread.start()
        try:
            wait_until(
                lambda: probe.inflation and seconds(probe.inflation[-1].header.stamp) > SIM_T0,
                5.0,
                "stamps on the simulator's clock",
            )
            with probe.lock:
                stamp = seconds(probe.inflation[-1].header.stamp)
            assert stamp == pytest.approx(SIM_T0 + time.monotonic() - start, abs=1.0)
            arrays: list[DiagnosticArray] = []
            g.user.create_subscription(DiagnosticArray, "/diagnostics", arrays.append, 10)
            wait_until(lambda: len(arrays) >= 2, 4.0, "diagnostics")
            assert all(SIM_T0 < seconds(a.header.stamp) < SIM_T0 + 100 for a in arrays[-2:])
        finally:
            stop.set()
            thread.join(timeout=2.0)
