"""No sequence of user commands makes the simulated board exceed max_inflation or the hard cap.

GripperHardware (the driver's logic, exactly as driver_node uses it) runs in front of a SimBoard
in simulated time. Its DeviceClient is the real one, minus the thread: requests run through the
client's own `_transact` (send, read until answered, retry), the port is an in-memory link whose
writes go through `board.receive` and whose reads come from `board.tick`, and the I/O thread's
loop (reads, heartbeats, reconnects) and the node's 50 Hz control timer are played by `Rig`.

The verdict comes from the board's side: the regulated pressure at every physics sub-step, the
board's own max_inflation_seen_kpa, its setpoint at every tick, every INF it accepted and every
INF the host put on the wire.
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass, field

import serial
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from octogripper_ros import protocol as p
from octogripper_ros.device import DeviceClient, DeviceError, LinkState
from octogripper_ros.hardware import GripperHardware, HardwareSettings, Line
from octogripper_ros.safety import HARD_CAP_INFLATION_KPA, EnvelopeError, SafetyEnvelope
from octogripper_ros.sim.board import SimBoard
from octogripper_ros.sim.scene import load_scene
from octogripper_ros.sim.world import GripperParams, SensorParams, SimWorld

# The regulator never overshoots (a proportional valve approaching its target: measured
# overshoot 0.0 kPa for 20..300 kPa at 0.05..1.2 s fills), so the pressure may reach the max
# but not pass it: the tolerance is only float noise. The board's own LIM maximum travels as %g
# (6 significant digits) and may sit up to 5e-4 kPa above a max that is not that round.
FLOAT_TOLERANCE_KPA = 1e-9
LIM_TOLERANCE_KPA = 5e-4
CONTROL_PERIOD_S = 0.02  # driver_node's control_rate_hz default, 50 Hz
HEARTBEAT_S = 0.1
RECONNECT_S = 0.5
TICK_S = 0.005  # the reference firmware's slowest control cycle


class Clock:
    now = 0.0


class MemLink:
    """The serial port, wired straight to the board in simulated time."""

    def __init__(self, board: SimBoard, clock: Clock, rig: Rig) -> None:
        self.board, self.clock, self.rig = board, clock, rig
        self.rx = bytearray()
        self.open = True

    def _pull(self) -> None:
        if self.open:
            self.rx += self.rig.from_board(self.board.tick(self.clock.now))

    @property
    def in_waiting(self) -> int:
        self._pull()
        return len(self.rx)

    def read(self, n: int) -> bytes:
        self._pull()
        data = bytes(self.rx[:n])
        del self.rx[:n]
        return data

    def write(self, data: bytes) -> int:
        if not self.open:
            raise serial.SerialException("port closed")
        self.rig.to_board(data)
        self.board.receive(data, self.clock.now)
        return len(data)

    def close(self) -> None:
        self.open = False

    def cancel_read(self) -> None:
        pass


class SimTimeClient(DeviceClient):
    """The real client without its thread: a request runs to its end on the caller's thread."""

    rig: Rig

    def request(self, kind: str, *fields: str, timeout: float | None = None) -> p.Frame:
        if self.state is not LinkState.CONNECTED:
            return super().request(kind, *fields)  # raises LinkLost, as the real one does
        return self._transact(kind, tuple(fields))

    def _open_port(self) -> serial.Serial:
        return self.rig.open_port()  # type: ignore[return-value]


@dataclass
class Rig:
    envelope: SafetyEnvelope
    fill_time_s: float
    clock: Clock = field(default_factory=Clock)
    plugged: bool = True
    host_inf: list[float] = field(default_factory=list)  # every INF value the host sent
    board_inf: list[float] = field(default_factory=list)  # every INF value the board accepted
    peak_kpa: float = 0.0
    peak_setpoint_kpa: float = 0.0
    faults_seen: p.Fault = field(default_factory=lambda: p.Fault(0))

    def __post_init__(self) -> None:
        world = SimWorld(
            GripperParams(fill_time_s=self.fill_time_s),
            load_scene("empty"),
            inflation_sensor=SensorParams(noise_kpa=0.3, seed=1),
            vacuum_sensor=SensorParams(noise_kpa=0.3, seed=2),
        )
        self.board = SimBoard(world)
        line = world.inflation
        step = line.step

        def traced_step(dt: float) -> None:  # the board's own pressure, every physics sub-step
            step(dt)
            self.peak_kpa = max(self.peak_kpa, line.pressure_kpa)

        line.step = traced_step  # type: ignore[method-assign]
        self.hw = GripperHardware(HardwareSettings(port="mem", envelope=self.envelope))
        old = self.hw.clients[Line.INFLATION]
        self.client = SimTimeClient(old.settings, old.on_telemetry, old.on_state)
        self.client.rig = self
        self.hw.clients = dict.fromkeys(self.hw.clients, self.client)
        self.link: MemLink | None = None
        self._host_dec, self._board_dec = p.FrameDecoder(), p.FrameDecoder()
        self.last_sent = -math.inf
        self.next_control = 0.0
        self.next_reconnect = 0.0
        self.board.tick(0.0)
        self.client._connect()
        assert self.client.state is LinkState.CONNECTED, self.client.state_message

    # --- the wire -----------------------------------------------------------------------------

    def open_port(self) -> MemLink:
        if not self.plugged:
            raise serial.SerialException("[Errno 2] No such file or directory: 'mem'")
        self.link = MemLink(self.board, self.clock, self)
        return self.link

    def to_board(self, data: bytes) -> None:
        self.last_sent = self.clock.now
        for frame in self._host_dec.feed(data):
            if frame.kind == p.Kind.SET_INFLATION:
                self.host_inf.append(float(frame.fields[0]))

    def from_board(self, data: bytes) -> bytes:
        for frame in self._board_dec.feed(data):
            if frame.kind == p.Kind.OK and frame.fields[0] == p.Kind.SET_INFLATION:
                self.board_inf.append(float(frame.fields[1]))
        return data

    # --- what a user can do (as driver_node's callbacks do it) --------------------------------

    def setpoint(self, kpa: float) -> None:
        inside = math.isfinite(kpa) and 0.0 <= kpa <= self.envelope.max_inflation_kpa
        try:
            self.hw.set_inflation_target(kpa)
        except EnvelopeError:
            assert not inside, f"{kpa} refused though inside the envelope"
            self.hw.refuse(f"{kpa}")
        except DeviceError:
            assert self.client.state is not LinkState.CONNECTED
        else:
            assert inside, f"setpoint {kpa} accepted"

    def set_vacuum(self, on: bool) -> None:
        # Refused (FAULT latched) or the link is down: the service reports the failure.
        with contextlib.suppress(DeviceError):
            self.hw.set_vacuum(on)

    def vent(self) -> None:
        with contextlib.suppress(DeviceError):
            self.hw.vent()

    def clear_faults(self) -> None:
        with contextlib.suppress(DeviceError):
            self.client.request(p.Kind.CLEAR_FAULTS)

    def unplug(self) -> None:
        self.plugged = False
        if self.client.state is not LinkState.DISCONNECTED:
            self.client._close("link to mem lost: cable pulled")  # what _run does on an OSError

    def plug(self) -> None:
        self.plugged = True

    def wait(self, seconds: float, host_alive: bool = True) -> None:
        """Let time pass; with host_alive False the host process stalls (no reads, no sends)."""
        end = self.clock.now + seconds
        while self.clock.now < end:
            self.clock.now = min(end, self.clock.now + TICK_S)
            now = self.clock.now
            link = self.link if self.client._serial is not None else None
            if link is None or not host_alive:
                out = self.board.tick(now)  # the board runs on, plugged in or not
                if link is not None:
                    link.rx += self.from_board(out)  # held in the port until the host reads
            else:
                self._io_thread(now)
            if host_alive:
                self.reconnect_if_due()
            if host_alive and now >= self.next_control:
                self.next_control = now + CONTROL_PERIOD_S
                self.hw.control_step(now)
            self._check_board()

    def _io_thread(self, now: float) -> None:
        client = self.client
        while client._serial is not None and client._serial.in_waiting:
            client._read_once()
        if client.state is LinkState.CONNECTED and now - self.last_sent >= HEARTBEAT_S:
            with contextlib.suppress(DeviceError):
                client.request(p.Kind.HEARTBEAT)

    def reconnect_if_due(self) -> None:
        if self.client._serial is None and self.clock.now >= self.next_reconnect:
            self.next_reconnect = self.clock.now + RECONNECT_S
            self.client._connect()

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


kpa = st.one_of(
    st.floats(-50.0, 350.0),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([math.nan, math.inf, -math.inf, -0.0, 300.0, 300.05, 300.1, 1e9]),
)
commands = st.one_of(
    st.tuples(st.just("setpoint"), kpa),
    st.tuples(st.just("setpoint_max"), st.floats(-0.2, 0.2)),  # at and just around the max
    st.tuples(st.just("setpoint_share"), st.floats(0.0, 1.3)),  # mostly inside the envelope
    st.tuples(st.just("hold"), st.floats(0.8, 1.0), st.floats(0.3, 1.0)),  # inflate, wait
    st.tuples(st.just("hold"), st.just(1.0), st.floats(0.3, 1.0)),
    st.tuples(st.just("vacuum"), st.booleans()),
    st.tuples(st.just("vent")),
    st.tuples(st.just("clear_faults")),
    st.tuples(st.just("wait"), st.floats(0.0, 1.0)),
    st.tuples(st.just("stall"), st.floats(0.3, 0.9)),  # the host stops: the board's watchdog
    st.tuples(st.just("unplug")),
    st.tuples(st.just("plug")),
)
envelopes = st.builds(
    SafetyEnvelope,
    max_inflation_kpa=st.one_of(
        st.sampled_from([250.0, 300.0, 100.0, 40.0]), st.floats(25.0, 300.0)
    ),
    ramp_kpa_per_s=st.sampled_from([1000.0, 400.0, 100.0]),
    max_dwell_s=st.sampled_from([120.0, 1.0, 0.4]),
)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(envelopes, st.sampled_from([0.3, 1.2]), st.lists(commands, min_size=4, max_size=14))
def test_no_command_sequence_drives_the_board_past_its_limits(
    envelope: SafetyEnvelope, fill_time_s: float, sequence: list[tuple]
) -> None:
    rig = Rig(envelope, fill_time_s)
    for name, *args in sequence:
        match name:
            case "setpoint":
                rig.setpoint(args[0])
            case "setpoint_max":
                rig.setpoint(envelope.max_inflation_kpa + args[0])
            case "setpoint_share":
                rig.setpoint(envelope.max_inflation_kpa * args[0])
            case "hold":
                rig.setpoint(envelope.max_inflation_kpa * args[0])
                rig.wait(args[1])
            case "vacuum":
                rig.set_vacuum(args[0])
            case "vent":
                rig.vent()
            case "clear_faults":
                rig.clear_faults()
            case "wait":
                rig.wait(args[0])
            case "stall":
                rig.wait(args[0], host_alive=False)
            case "unplug":
                rig.unplug()
            case "plug":
                rig.plug()
        rig.reconnect_if_due()
        rig.check()
    rig.wait(0.5)  # whatever was commanded last has time to act
    rig.check()
    # What the examples reached, for --hypothesis-show-statistics.
    share = rig.peak_kpa / envelope.max_inflation_kpa
    event(f"peak {'> 99' if share > 0.99 else '> 80' if share > 0.8 else '<= 80'} % of max")
    for fault in rig.faults_seen:
        event(f"board latched {fault.name}")
    event(f"connects {rig.client.stats.connects}")


def test_rig_reaches_the_max_and_the_board_trace_sees_it() -> None:
    # The rig must be able to fail: a held setpoint at the max really gets there.
    rig = Rig(SafetyEnvelope(max_inflation_kpa=120.0), 0.3)
    rig.setpoint(120.0)
    rig.wait(1.0)
    assert rig.peak_kpa > 119.0 and rig.board_inf[-1] == 120.0
    assert rig.board.envelope.max_inflation_kpa == 120.0  # the handshake's LIM
    rig.check()


def test_a_max_off_the_wire_grid_is_reached_not_refused() -> None:
    # INF travels as %.1f: a target of 100.06 went out as 100.1, above the board's LIM 100.06,
    # and was refused at every control step: stuck at the last ramp step, warning at 50 Hz.
    rig = Rig(SafetyEnvelope(max_inflation_kpa=100.06), 0.3)
    events: list[tuple[str, str]] = []
    rig.hw.on_event = lambda severity, message: events.append((severity, message))
    rig.setpoint(100.06)
    rig.wait(1.0)
    assert rig.board_inf[-1] == 100.0 and rig.peak_kpa > 99.9
    assert not [e for e in events if "refused" in e[1]]
    rig.check()
