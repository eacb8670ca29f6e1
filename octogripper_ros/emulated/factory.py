"""Transport factory for port 'emulated': the reference firmware on an emulated ATmega2560.

`driver_node --ros-args -p port:=emulated` (or `make demo BOARD=firmware`) starts the compiled
firmware on simavr, closed on the simulated rig that the `sim_*` parameters describe, and opens
its pty like any serial port. `emulated-proportional` runs the proportional-valve build.
"""

from __future__ import annotations

from ..link import SerialTransport, Transport, TransportFactory
from ..link.ports import BoardPlugin
from ..sim.factory import SIM_PARAMETERS, SimSettings, sim_settings_from
from .runner import EmulatedBoard

EMULATED_PORTS = {"emulated": "valves", "emulated-proportional": "proportional"}


class EmulatedBoards:
    """Each call starts one emulated board (a process of its own) on a rig of its own."""

    def __init__(self, settings: SimSettings, baud: int) -> None:
        self.settings = settings
        self.baud = baud
        self.boards: list[EmulatedBoard] = []

    def transport(self, port: str, lines: frozenset[str]) -> Transport:
        s = self.settings
        # The build carries both lines, which covers a port that needs either one.
        board = EmulatedBoard(
            link_path=s.link_path or None,
            scene=s.scene,
            gripper=s.gripper,
            noise_kpa=s.noise_kpa,
            output=EMULATED_PORTS[port],
            seed=None if s.seed < 0 else s.seed,
            leak_per_s=s.leak_per_s,
        ).start()
        self.boards.append(board)
        return SerialTransport(port, self.baud, device=lambda: str(board.link_path))

    def close(self) -> None:
        for board in self.boards:
            board.stop()
        self.boards.clear()


def _factory(settings: object, baud: int) -> TransportFactory:
    assert isinstance(settings, SimSettings)
    return EmulatedBoards(settings, baud)


# The emulated firmware runs on the simulated rig the driver's `sim_*` parameters describe.
BOARD_PLUGIN = BoardPlugin(
    "emulated",
    frozenset(EMULATED_PORTS),
    sim_settings_from,
    _factory,
    parameters=SIM_PARAMETERS,
)
