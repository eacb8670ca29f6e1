"""Building simulated boards from plain settings (shared by the CLI, the nodes and the driver)."""

from __future__ import annotations

from .board import BoardConfig, SimBoard
from .pty_runner import PtyBoardRunner
from .scene import Scene
from .world import GripperParams, SensorParams, SimWorld

LINE_CHOICES = {
    "INF+VAC": frozenset({"INF", "VAC"}),
    "INF": frozenset({"INF"}),
    "VAC": frozenset({"VAC"}),
}


def make_world(
    gripper: GripperParams,
    scene: Scene,
    noise_kpa: float,
    seed: int | None = None,
    leak_per_s: float = 0.0,
) -> SimWorld:
    # Distinct seeds for the two sensors, so their noise is independent yet reproducible.
    return SimWorld(
        gripper,
        scene,
        inflation_sensor=SensorParams(noise_kpa=noise_kpa, seed=seed),
        vacuum_sensor=SensorParams(noise_kpa=noise_kpa, seed=None if seed is None else seed + 7),
        leak_per_s=leak_per_s,
    )


def board_runner(world: SimWorld, lines: frozenset[str], link_path: str | None) -> PtyBoardRunner:
    return PtyBoardRunner(SimBoard(world, BoardConfig(lines=lines)), link_path or None)
