"""GripperHardware: the driver's logic without ROS.

It owns the link(s) to the board(s) — one board carrying both lines, or the regulator and the
vacuum generator on ports of their own — and, for `port: sim`, the simulated boards behind
pseudo-terminals. It enforces the host side of the envelope (limits, ramp, dwell), forgets every
setpoint when a link drops (nothing stale is ever replayed), and hands each pressure sample to a
callback. The ROS node only converts between this and messages.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from enum import StrEnum

from . import protocol as p
from .device import DeviceClient, DeviceError, LinkSettings, LinkState
from .safety import DwellMonitor, EnvelopeError, RampLimiter, SafetyEnvelope
from .sim.factory import board_runner, make_world
from .sim.pty_runner import PtyBoardRunner
from .sim.scene import Scene
from .sim.world import GripperParams, SimWorld

SIM_PORT = "sim"
SETPOINT_RESEND_KPA = 0.1  # the wire resolution: smaller changes are not worth a frame


class Line(StrEnum):
    INFLATION = "inflation"
    VACUUM = "vacuum"


WIRE_LINE = {Line.INFLATION: "INF", Line.VACUUM: "VAC"}


@dataclass(frozen=True)
class Sample:
    line: Line
    kpa: float  # gauge
    board_time_ms: int
    host_time: float  # time.monotonic() when the frame was decoded
    status: p.Status
    faults: p.Fault


@dataclass(frozen=True)
class SimSettings:
    scene: Scene
    gripper: GripperParams = field(default_factory=GripperParams)
    noise_kpa: float = 0.3
    link_path: str = ""  # where to expose the pty ('' = a temporary path)
    seed: int | None = None
    leak_per_s: float = 0.0


@dataclass(frozen=True)
class HardwareSettings:
    port: str = SIM_PORT
    vacuum_port: str = ""  # '' = the vacuum generator sits on the same board as the regulator
    link: LinkSettings = field(default_factory=lambda: LinkSettings(port=SIM_PORT))
    envelope: SafetyEnvelope = field(default_factory=SafetyEnvelope)
    vacuum_level_kpa: float = -80.0  # what "vacuum on" commands
    watchdog_ms: float = 500.0
    sim: SimSettings | None = None


SampleCallback = Callable[[Sample], None]
EventCallback = Callable[[str, str], None]  # (severity 'info'|'warn'|'error', message)
LinkCallback = Callable[[str, LinkState, str], None]  # (port, state, message) on each change


class GripperHardware:
    def __init__(
        self,
        settings: HardwareSettings,
        on_sample: SampleCallback | None = None,
        on_event: EventCallback | None = None,
        on_link: LinkCallback | None = None,
    ) -> None:
        settings.envelope.check_vacuum(settings.vacuum_level_kpa)
        self.settings = settings
        self.on_sample = on_sample
        self.on_event = on_event
        self.on_link = on_link  # if set, link changes go here instead of to on_event
        self.envelope = settings.envelope
        self._lock = threading.Lock()
        self.inflation_target_kpa = 0.0
        self.vacuum_on = False
        self._sent_inflation_kpa = 0.0
        self.ramp = RampLimiter(self.envelope.ramp_kpa_per_s)
        self.dwell = DwellMonitor(self.envelope)
        # INF travels as %.1f: the largest value on that grid not above the max, so rounding
        # can never send a setpoint past max_inflation (which the board's LIM would refuse).
        self._wire_max_kpa = math.floor(self.envelope.max_inflation_kpa * 10 + 1e-9) / 10
        self.last: dict[Line, Sample] = {}
        self.refused_setpoints = 0
        self.last_refusal = ""
        self.dwell_trips = 0
        self.runners: list[PtyBoardRunner] = []
        self.clients: dict[Line, DeviceClient] = {}
        self._stopping = False
        self._board_faults = p.Fault(0)  # as last reported by telemetry
        self._build_links()

    # --- construction -----------------------------------------------------------------------

    def _build_links(self) -> None:
        s = self.settings
        split = bool(s.vacuum_port)
        ports = {Line.INFLATION: s.port, Line.VACUUM: s.vacuum_port if split else s.port}
        world: SimWorld | None = None
        by_port: dict[str, DeviceClient] = {}
        for line, port in ports.items():
            lines = frozenset({WIRE_LINE[line]}) if split else frozenset(WIRE_LINE.values())
            if not split and port in by_port:  # one board carries both lines
                self.clients[line] = by_port[port]
                continue
            if port == SIM_PORT:
                world = world or self._sim_world()
                port = self._start_sim_board(world, lines, line if split else None)
            limits = (
                self.envelope.max_inflation_kpa,
                self.envelope.ramp_kpa_per_s,
                self.envelope.max_dwell_s,
                s.watchdog_ms,
            )
            link = LinkSettings(
                port=port,
                baud=s.link.baud,
                ack_timeout_s=s.link.ack_timeout_s,
                retries=s.link.retries,
                heartbeat_period_s=s.link.heartbeat_period_s,
                reconnect_period_s=s.link.reconnect_period_s,
                telemetry_hz=s.link.telemetry_hz,
                required_lines=lines,
                expected_model_prefix=s.link.expected_model_prefix,
                board_limits=limits,
            )
            client = DeviceClient(
                link,
                on_telemetry=self._on_telemetry,
                on_state=lambda state, msg, port=port: self._on_link_state(port, state, msg),
            )
            by_port[ports[line]] = client
            self.clients[line] = client

    def _sim_world(self) -> SimWorld:
        sim = self.settings.sim
        if sim is None:
            raise ValueError("port 'sim' needs simulation settings (scene, gripper)")
        return make_world(sim.gripper, sim.scene, sim.noise_kpa, sim.seed, sim.leak_per_s)

    def _start_sim_board(self, world: SimWorld, lines: frozenset[str], line: Line | None) -> str:
        sim = self.settings.sim
        assert sim is not None
        path = sim.link_path or None
        if path and line is not None:
            path = f"{path}_{line.value}"  # two boards: one pty each
        runner = board_runner(world, lines, path).start()
        self.runners.append(runner)
        return str(runner.link_path)

    # --- lifecycle ---------------------------------------------------------------------------

    @property
    def unique_clients(self) -> list[DeviceClient]:
        return list({id(c): c for c in self.clients.values()}.values())

    def start(self) -> None:
        for client in self.unique_clients:
            client.start()

    def wait_connected(self, timeout: float) -> bool:
        return all(c.wait_connected(timeout) for c in self.unique_clients)

    def stop(self) -> None:
        self._stopping = True
        self.forget_setpoints()
        for client in self.unique_clients:
            client.stop(vent=True)
        for runner in self.runners:
            runner.stop()

    @property
    def connected(self) -> bool:
        return all(c.state is LinkState.CONNECTED for c in self.unique_clients)

    # --- commands (validated; nothing outside the envelope is ever sent) --------------------

    def set_inflation_target(self, kpa: float) -> None:
        """Accept a new inflation target or raise EnvelopeError, changing nothing."""
        self.envelope.check_inflation(kpa)
        if self.clients[Line.INFLATION].state is not LinkState.CONNECTED:
            raise DeviceError(f"inflation line is not connected: {self._link_text(Line.INFLATION)}")
        with self._lock:
            self.inflation_target_kpa = kpa

    def refuse(self, message: str) -> None:
        """Count a refused setpoint (the caller tells the user: it knows how loudly)."""
        self.refused_setpoints += 1
        self.last_refusal = message

    def lower_max_inflation(self, kpa: float) -> None:
        """Tighten max inflation now (loosening it takes a new configure); raise EnvelopeError."""
        if kpa > self.envelope.max_inflation_kpa:
            raise EnvelopeError(
                f"max_inflation_kpa can only be lowered while configured "
                f"({self.envelope.max_inflation_kpa!r} -> {kpa!r})"
            )
        envelope = replace(self.envelope, max_inflation_kpa=kpa)
        with self._lock:
            self.envelope = self.dwell.envelope = envelope
            self._wire_max_kpa = wire_max = math.floor(kpa * 10 + 1e-9) / 10
            self.inflation_target_kpa = min(self.inflation_target_kpa, kpa)
            resend = self._sent_inflation_kpa > wire_max
        client = self.clients[Line.INFLATION]
        limits = (kpa, *client.settings.board_limits[1:])
        client.settings = replace(client.settings, board_limits=limits)  # for a reconnect
        try:  # the board enforces it too from now on (it refuses a LIM below its setpoint)
            if resend:
                client.set_inflation(wire_max)
                with self._lock:
                    self._sent_inflation_kpa = wire_max
            client.request(p.Kind.SET_LIMITS, *(f"{v:g}" for v in limits))
        except DeviceError as exc:
            self._event("warn", f"board keeps its old limit until it reconnects: {exc}")

    def set_vacuum(self, on: bool) -> None:
        level = self.settings.vacuum_level_kpa if on else 0.0
        self.clients[Line.VACUUM].set_vacuum(level)
        self.vacuum_on = on

    def vent(self) -> None:
        """Both lines to zero now: targets first, so the ramp cannot re-inflate."""
        self.forget_setpoints()
        errors = []
        for client in self.unique_clients:
            try:
                client.vent()
            except DeviceError as exc:
                errors.append(str(exc))
        if errors:
            raise DeviceError("; ".join(errors))

    def clear_faults(self) -> str:
        """Clear every board's latched faults; say which were set."""
        names = []
        for client in self.unique_clients:
            answer = client.request(p.Kind.CLEAR_FAULTS)
            try:
                names.append(p.flag_names(p.Fault(int(answer.fields[1], 16))))
            except (IndexError, ValueError) as exc:
                raise DeviceError(f"{client.settings.port}: malformed CLR answer") from exc
        return ", ".join(names)

    def forget_setpoints(self) -> None:
        with self._lock:
            self.inflation_target_kpa = 0.0
            self._sent_inflation_kpa = 0.0
            self.ramp.reset(0.0)
        self.vacuum_on = False

    def control_step(self, now: float) -> None:
        """Ramp the inflation setpoint toward its target and watch the dwell; call at ~50 Hz."""
        sample = self.last.get(Line.INFLATION)
        if sample is not None and self.dwell.exceeded(sample.kpa, now):
            self.dwell_trips += 1
            self.forget_setpoints()
            self._event("error", f"inflation held over {self.envelope.max_dwell_s:.0f} s: vented")
        with self._lock:
            goal = min(self.inflation_target_kpa, self._wire_max_kpa)
            value = min(self.ramp.step(self.inflation_target_kpa, now), self._wire_max_kpa)
            # Small steps are not worth a frame, but a ramp's last one is: else a ramp ending
            # 0.05 kPa short (timer jitter) would leave the board 0.1 kPa off for good.
            if value == self._sent_inflation_kpa or (
                abs(value - self._sent_inflation_kpa) < SETPOINT_RESEND_KPA and value != goal
            ):
                return
        client = self.clients[Line.INFLATION]
        if client.state is not LinkState.CONNECTED:
            return
        try:
            client.set_inflation(value)
        except DeviceError as exc:
            self._event("warn", f"inflation setpoint not sent: {exc}")
            return
        with self._lock:
            self._sent_inflation_kpa = value

    # --- callbacks from the I/O threads -----------------------------------------------------

    def _on_telemetry(self, tel: p.Telemetry, host_time: float) -> None:
        new_faults = tel.faults & ~self._board_faults
        self._board_faults = tel.faults
        if new_faults & (p.Fault.WATCHDOG | p.Fault.OVERPRESSURE | p.Fault.DWELL):
            # The board vented by itself: whatever the host asked before is void here too.
            self.forget_setpoints()
            self._event(
                "error",
                f"board vented on its own: {p.flag_names(new_faults)} latched; "
                "call clear_faults to command it again",
            )
        for line, value in ((Line.INFLATION, tel.inflation_kpa), (Line.VACUUM, tel.vacuum_kpa)):
            if value is None:
                continue
            sample = Sample(line, value, tel.board_time_ms, host_time, tel.status, tel.faults)
            self.last[line] = sample
            if self.on_sample is not None:
                self.on_sample(sample)

    def _on_link_state(self, port: str, state: LinkState, message: str) -> None:
        if self._stopping:
            return
        if state is LinkState.DISCONNECTED:
            self.forget_setpoints()  # whatever was asked before the loss is void
            self.last.clear()
        if self.on_link is not None:
            self.on_link(port, state, message)
        elif state is LinkState.DISCONNECTED:
            self._event("error", message)
        elif state is LinkState.CONNECTED:
            self._event("info", message)

    def _event(self, severity: str, message: str) -> None:
        if self.on_event is not None:
            self.on_event(severity, message)

    def _link_text(self, line: Line) -> str:
        client = self.clients[line]
        return f"{client.state.value}: {client.state_message}"

    def link_report(self) -> list[dict[str, str]]:
        """Per-link key/values for diagnostics."""
        report = []
        for client in self.unique_clients:
            st, dec = client.stats, client.decoder.stats
            lines = [line.value for line, c in self.clients.items() if c is client]
            report.append(
                {
                    "port": client.settings.port,
                    "lines": "+".join(lines),
                    "state": client.state.value,
                    "message": client.state_message,
                    "frames_ok": str(dec.frames_ok),
                    "frames_rejected": str(dec.rejected),
                    "rejected_checksum": str(dec.rejected_checksum),
                    "rejected_malformed": str(dec.rejected_malformed),
                    "stale_frames": str(st.stale_frames),
                    "telemetry_frames": str(st.telemetry_frames),
                    "telemetry_dropped": str(st.telemetry_dropped),
                    "timeouts": str(st.timeouts),
                    "retries": str(st.retries),
                    "reconnects": str(max(0, st.connects - 1)),
                    "last_error": st.last_error,
                    "board": client.identity.model if client.identity else "",
                }
            )
        return report


__all__ = ["EnvelopeError", "GripperHardware", "HardwareSettings", "Line", "Sample", "SimSettings"]
