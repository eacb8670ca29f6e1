"""The one way to build a simulated board: from `SimSettings` to a board behind a pty.

Used by the driver (through `SimBoards`, the transport factory for port 'sim', which
`BOARD_PLUGIN` brings to the driver as the `octogripper_ros.boards` entry point), the standalone
runner (`python -m octogripper_ros.sim`), sim_board_node, the tests and the benches.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ..link import PortRouter, SerialTransport, Transport, TransportFactory, link_path_problem
from ..link.ports import BoardPlugin
from ..parameters import Change, Param
from ..settings import SettingsError, from_mapping
from .board import BoardConfig, SimBoard
from .grippers import FILL_TIME_S, gripper_params
from .pty_runner import PtyBoardRunner
from .scene import Scene, SceneError, load_scene
from .world import GripperParams, SensorParams, SimWorld

SIM_PORT = "sim"
SIM_PREFIX = "sim_"  # of the driver's parameters that set SimSettings' fields

BOTH_LINES = frozenset({"INF", "VAC"})
LINE_CHOICES = {"INF+VAC": BOTH_LINES, "INF": frozenset({"INF"}), "VAC": frozenset({"VAC"})}
LINE_NAMES = {"INF": "inflation", "VAC": "vacuum"}


@dataclass(frozen=True)
class SimSettings:
    """A simulated board; the fields are the driver's `sim_*` parameters without the prefix."""

    scene: str = "sheet"  # name in config/scenes, or a YAML path
    gripper: str = "alpha_4_5"
    noise_kpa: float = 0.3  # standard deviation of each sensor reading
    link_path: str = ""  # where the pty's link appears ('' = a temporary path)
    seed: int = -1  # of the sensor noise; -1 = random
    leak_per_s: float = 0.0  # inflation leak, share of the gauge pressure lost per second

    def load(self) -> tuple[Scene, GripperParams]:
        """The scene and gripper these names stand for (SceneError / ValueError if none)."""
        return load_scene(self.scene), gripper_params(self.gripper)

    def world(self) -> SimWorld:
        scene, gripper = self.load()
        seed = None if self.seed < 0 else self.seed
        return make_world(gripper, scene, self.noise_kpa, seed, self.leak_per_s)


SIM_DEFAULTS = SimSettings()
# The driver parameters that set SimSettings (SIM_PREFIX + a field's name), read at configure.
# The simulated board and the emulated firmware's rig both read them; the driver declares them
# from the plug-ins that carry them, whichever port it opens.
SIM_PARAMETERS = (
    Param(
        "sim_scene",
        SIM_DEFAULTS.scene,
        "scene of the simulated board (name in config/scenes or path)",
        change=Change.CONFIGURE,
    ),
    Param(
        "sim_gripper",
        SIM_DEFAULTS.gripper,
        "gripper the simulated board plays",
        choices=tuple(FILL_TIME_S),
        change=Change.CONFIGURE,
    ),
    Param(
        "sim_noise_kpa",
        SIM_DEFAULTS.noise_kpa,
        "simulated sensor noise (standard deviation)",
        0.0,
        10.0,
        change=Change.CONFIGURE,
    ),
    Param(
        "sim_link_path",
        SIM_DEFAULTS.link_path,
        "where the simulated board's pty appears ('' = temporary path)",
        change=Change.CONFIGURE,
    ),
    Param(
        "sim_seed",
        SIM_DEFAULTS.seed,
        "seed of the simulated sensor noise (-1 = random)",
        -1,
        2**31 - 1,
        change=Change.CONFIGURE,
    ),
    Param(
        "sim_leak_per_s",
        SIM_DEFAULTS.leak_per_s,
        "simulated inflation leak, share of pressure lost per s",
        0.0,
        10.0,
        change=Change.CONFIGURE,
    ),
)


def make_world(
    gripper: GripperParams,
    scene: Scene,
    noise_kpa: float,
    seed: int | None = None,
    leak_per_s: float = 0.0,
) -> SimWorld:
    """The physics alone (benches that need no board use it directly)."""
    # Distinct seeds for the two sensors, so their noise is independent yet reproducible.
    return SimWorld(
        gripper,
        scene,
        inflation_sensor=SensorParams(noise_kpa=noise_kpa, seed=seed),
        vacuum_sensor=SensorParams(noise_kpa=noise_kpa, seed=None if seed is None else seed + 7),
        leak_per_s=leak_per_s,
    )


def board_runner(
    settings: SimSettings,
    lines: frozenset[str] = BOTH_LINES,
    link_path: str | None = None,
    world: SimWorld | None = None,
) -> PtyBoardRunner:
    """A simulated board behind a pty (not started yet: `start()` it or use it in `with`).

    `link_path` overrides `settings.link_path`; `world` lets two boards share one world."""
    board = SimBoard(world or settings.world(), BoardConfig(lines=lines))
    return PtyBoardRunner(board, link_path or settings.link_path or None)


class SimBoards:
    """Transport factory for port 'sim': each call starts a simulated board in this process.

    The regulator and the vacuum generator on separate 'sim' ports share one world. The
    transport opens the board's pty itself, never the published link, so a stale link cannot
    lead anywhere."""

    def __init__(self, settings: SimSettings, baud: int) -> None:
        self.settings = settings
        self.baud = baud
        self.runners: list[PtyBoardRunner] = []
        self._world: SimWorld | None = None

    def transport(self, port: str, lines: frozenset[str]) -> Transport:
        self._world = self._world or self.settings.world()
        path = self.settings.link_path or None
        if path and lines != BOTH_LINES:
            path = f"{path}_{'_'.join(LINE_NAMES[line] for line in sorted(lines))}"
        runner = board_runner(self.settings, lines, path, self._world).start()
        self.runners.append(runner)
        return SerialTransport(str(runner.link_path), self.baud, device=lambda: runner.slave_name)

    def close(self) -> None:
        for runner in self.runners:
            runner.stop()


def sim_settings_from(values: Mapping[str, Any]) -> SimSettings:
    """SimSettings from the driver's `sim_*` parameters (those not given keep their defaults),
    checked: SettingsError names the parameter whose scene or gripper does not exist."""
    settings = from_mapping(SimSettings, values, prefix=SIM_PREFIX, shared=True)
    if settings.link_path and (why := link_path_problem(settings.link_path)):
        raise SettingsError(f"parameter 'sim_link_path': {why}")
    try:
        settings.load()
    except SceneError as exc:
        raise SettingsError(f"parameter 'sim_scene': {exc}") from exc
    except ValueError as exc:
        raise SettingsError(f"parameter 'sim_gripper': {exc}") from exc
    return settings


def _factory(settings: object, baud: int) -> TransportFactory:
    assert isinstance(settings, SimSettings)
    return SimBoards(settings, baud)


# Port 'sim' names a simulated board this process starts; naming it twice (regulator and vacuum
# generator) gives two boards on one world.
BOARD_PLUGIN = BoardPlugin(
    "sim",
    frozenset({SIM_PORT}),
    sim_settings_from,
    _factory,
    shared_ports=frozenset({SIM_PORT}),
    parameters=SIM_PARAMETERS,
)


def sim_runners(transports: TransportFactory | None) -> list[PtyBoardRunner]:
    """The simulated boards a driver's transports started on port 'sim' (for tests, demos)."""
    if isinstance(transports, PortRouter):
        transports = transports.factory_for(SIM_PORT)
    return transports.runners if isinstance(transports, SimBoards) else []
