"""GripperHardware in front of simulated boards, all in simulated time, no threads, no ptys.

The hardware is the real one, exactly as driver_node uses it, with its real LinkClients and
LinkEngines. Only the transports are in memory: each is a wire straight to a SimBoard, and the
rig plays what the threads and the node's timer do — `client.step()` for each link's I/O loop,
`control_step` at 50 Hz — on one injected clock. The host can stall (no reads, no sends: the
board's watchdog trips for real) and a cable can be pulled (the transport fails, the engine
reconnects on its own when it is back).

The verdict comes from the board's side: the regulated pressure at every physics sub-step, the
board's own max_inflation_seen_kpa, its setpoint at every tick, every INF it accepted and every
INF the host put on the wire.
"""

from __future__ import annotations

import errno
import math
from dataclasses import dataclass, field
from typing import Any

from octogripper_ros.hardware import GripperHardware
from octogripper_ros.hardware_types import HardwareSettings
from octogripper_ros.link import LinkSettings, Transport
from octogripper_ros.link import wire as p
from octogripper_ros.safety import HARD_CAP_INFLATION_KPA, SafetyEnvelope
from octogripper_ros.sim.board import BoardConfig, SimBoard
from octogripper_ros.sim.scene import load_scene
from octogripper_ros.sim.world import GripperParams, SensorParams, SimWorld

# The regulator never overshoots (a proportional valve approaching its target: measured
# overshoot 0.0 kPa for 20..300 kPa at 0.05..1.2 s fills), so the pressure may reach the max
# but not pass it: the tolerance is only number noise. Both boards hold a value as the 32-bit
# float nearest its wire text (32.9 -> 32.9000015): up to half a float32 step above it, below
# 2e-5 kPa under 512 kPa. The board's own LIM maximum travels as %g (6 significant digits) and
# may sit up to 5e-4 kPa above a max that is not that round.
FLOAT_TOLERANCE_KPA = 2e-5
LIM_TOLERANCE_KPA = 5e-4
CONTROL_PERIOD_S = 0.02  # driver_node's control_rate_hz default, 50 Hz
TICK_S = 0.005  # the reference firmware's slowest control cycle


class Clock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


class MemTransport:
    """A serial port wired straight to one board: what the board sends waits in `rx`."""

    def __init__(self, rig: Rig, name: str, board: SimBoard) -> None:
        self.rig, self.name, self.board = rig, name, board
        self.rx = bytearray()
        self.is_open = False

    def open(self) -> None:
        if not self.rig.plugged:
            raise FileNotFoundError(errno.ENOENT, "No such file or directory", self.name)
        self.is_open = True
        self.rx.clear()

    def close(self) -> None:
        self.is_open = False

    def read(self, timeout: float) -> bytes:
        if not self.rig.plugged:
            raise OSError(errno.EIO, "Input/output error (cable pulled)")
        data = bytes(self.rx)
        self.rx.clear()
        return data

    def write(self, data: bytes) -> None:
        if not self.rig.plugged:
            raise OSError(errno.EIO, "Input/output error (cable pulled)")
        self.rig.to_board(data)
        self.board.receive(data, self.rig.clock.now)

    def wake(self) -> None:
        pass


@dataclass
class Rig:
    envelope: SafetyEnvelope = field(default_factory=SafetyEnvelope)
    fill_time_s: float = 0.3
    split: bool = False  # regulator and vacuum generator on boards of their own
    link: LinkSettings = field(default_factory=LinkSettings)
    control: bool = True  # play the node's 50 Hz control timer (False: the test calls it)
    link_callback: bool = False  # link changes to `links` (on_link), else among `events`
    commanding: bool = True  # start commanding once built, as driver_node does at activate
    clock: Clock = field(default_factory=Clock)
    plugged: bool = True
    host_inf: list[float] = field(default_factory=list)  # every INF value the host sent
    host_frames: list[p.Frame] = field(default_factory=list)  # every frame the host sent
    board_inf: list[float] = field(default_factory=list)  # every INF value a board accepted
    events: list[tuple[str, str]] = field(default_factory=list)
    links: list[tuple[str, str, str]] = field(default_factory=list)  # on_link: port, state, text
    samples: list = field(default_factory=list)  # every Sample handed on
    peak_setpoint_kpa: float = 0.0
    faults_seen: p.Fault = field(default_factory=lambda: p.Fault(0))

    def __post_init__(self) -> None:
        world = SimWorld(
            GripperParams(fill_time_s=self.fill_time_s),
            load_scene("empty"),
            inflation_sensor=SensorParams(noise_kpa=0.3, seed=1),
            vacuum_sensor=SensorParams(noise_kpa=0.3, seed=2),
        )
        self.world = world
        self.boards: dict[str, SimBoard] = {}
        self.transports: dict[str, MemTransport] = {}
        port, vacuum_port = ("inf", "vac") if self.split else ("mem", "")
        settings = HardwareSettings(port, vacuum_port, link=self.link, envelope=self.envelope)
        self.hw = GripperHardware(
            settings,
            self,  # the rig is the transport factory
            on_sample=self.samples.append,
            on_event=lambda severity, message: self.events.append((severity, message)),
            on_link=self._on_link if self.link_callback else None,
            clock=self.clock,
        )
        if self.commanding:
            self.hw.start_commanding()
        self._host_dec, self._board_dec = p.FrameDecoder(), p.FrameDecoder()
        self.next_control = 0.0
        for board in self.boards.values():
            board.tick(0.0)
        self.wait(0.1, check=False)  # the handshake (the board's LIM comes with it)
        assert self.hw.connected, [c.state_message for c in self.hw.unique_clients]

    def _on_link(self, port: str, state: object, message: str) -> None:
        self.links.append((port, str(state), message))

    # --- the transport factory ----------------------------------------------------------------

    def transport(self, port: str, lines: frozenset[str]) -> Transport:
        board = SimBoard(self.world, BoardConfig(lines=lines))
        self.boards[port] = board
        self.transports[port] = MemTransport(self, port, board)
        return self.transports[port]

    def close(self) -> None:
        pass

    @property
    def peak_kpa(self) -> float:
        """The board's own inflation pressure at its highest, over every physics sub-step."""
        return self.world.inflation.peak_kpa

    @property
    def board(self) -> SimBoard:
        """The board carrying the inflation line."""
        return self.boards["inf" if self.split else "mem"]

    # --- the wire -----------------------------------------------------------------------------

    def to_board(self, data: bytes) -> None:
        for frame in self._host_dec.feed(data):
            self.host_frames.append(frame)
            if frame.kind == p.Kind.SET_INFLATION:
                self.host_inf.append(float(frame.fields[0]))

    def _from_board(self, data: bytes) -> bytes:
        for frame in self._board_dec.feed(data):
            if frame.kind == p.Kind.OK and frame.fields[0] == p.Kind.SET_INFLATION:
                self.board_inf.append(float(frame.fields[1]))
        return data

    # --- time -----------------------------------------------------------------------------

    def wait(self, seconds: float, host_alive: bool = True, check: bool = True) -> None:
        """Let time pass; with host_alive False the host process stalls (no reads, no sends)."""
        end = self.clock.now + seconds
        while self.clock.now < end:
            self.clock.now = min(end, self.clock.now + TICK_S)
            now = self.clock.now
            for port, board in self.boards.items():
                out = board.tick(now)  # the board runs on, plugged in or not
                transport = self.transports[port]
                if port != "vac":
                    out = self._from_board(out)
                if transport.is_open and self.plugged:
                    transport.rx += out  # held in the port until the host reads
            if host_alive:
                for client in self.hw.unique_clients:
                    client.step()
                if self.control and now >= self.next_control:
                    self.next_control = now + CONTROL_PERIOD_S
                    self.hw.control_step(now)
            if check:
                self._check_board()

    def play(self, name: str, *args: Any) -> bool:
        """One of the operations the property tests share (the user's vacuum, vent and
        clear_faults, time passing, the host stalling, the cable); False if `name` is none."""
        hw = self.hw
        match name:
            case "vacuum":
                hw.set_vacuum(args[0])  # refused or failed: the service reports it
            case "vent":
                hw.vent()
            case "clear_faults":
                hw.clear_faults()
            case "wait":
                self.wait(args[0])
            case "stall":
                self.wait(args[0], host_alive=False)
            case "unplug":
                self.plugged = False
            case "plug":
                self.plugged = True
            case _:
                return False
        return True

    # --- the verdict --------------------------------------------------------------------------

    def _check_board(self) -> None:
        board = self.board
        self.peak_setpoint_kpa = max(self.peak_setpoint_kpa, board.inflation_setpoint_kpa)
        self.faults_seen |= board.faults
        assert board.envelope.max_inflation_kpa <= self.limit + LIM_TOLERANCE_KPA

    @property
    def limit(self) -> float:
        return min(self.envelope.max_inflation_kpa, HARD_CAP_INFLATION_KPA) + FLOAT_TOLERANCE_KPA

    def check(self) -> None:
        pressure = self.board.world.inflation.pressure_kpa
        assert self.peak_kpa <= self.limit, f"board pressure {self.peak_kpa:.2f} kPa"
        assert self.board.max_inflation_seen_kpa <= self.limit
        assert max(self.peak_kpa, pressure) <= HARD_CAP_INFLATION_KPA + 1e-9
        assert self.peak_setpoint_kpa <= self.limit
        for value in self.host_inf:
            assert 0.0 <= value <= self.limit, f"host sent INF {value}"
        for value in self.board_inf:
            assert 0.0 <= value <= self.limit, f"board accepted INF {value}"
        assert 0.0 <= self.hw.inflation_target_kpa <= self.envelope.max_inflation_kpa
        assert not p.Fault.OVERPRESSURE & self.board.faults
        assert math.isfinite(self.hw.inflation_target_kpa)
