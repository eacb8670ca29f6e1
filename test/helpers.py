"""Shared test helpers: waiting on conditions and building simulated boards."""

from __future__ import annotations

import time
from collections.abc import Callable

from octogripper_ros.sim.board import BoardConfig, SimBoard
from octogripper_ros.sim.pty_runner import PtyBoardRunner
from octogripper_ros.sim.scene import load_scene
from octogripper_ros.sim.world import GripperParams, SimWorld


def wait_until(predicate: Callable[[], bool], timeout: float, what: str = "condition") -> None:
    """Poll a condition; fail with its name if it does not come true in time."""
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout:.1f} s waiting for {what}")
        time.sleep(0.005)


def sim_runner(
    scene: str = "sheet",
    lines: frozenset[str] = frozenset({"INF", "VAC"}),
    link_path: str | None = None,
) -> PtyBoardRunner:
    world = SimWorld(GripperParams(), load_scene(scene))
    return PtyBoardRunner(SimBoard(world, BoardConfig(lines=lines)), link_path)
