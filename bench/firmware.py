"""The reference firmware on the emulated ATmega2560: wire rate, MCU load, setpoint latency.

    python bench/firmware.py [--seconds 2] [--trials 20]

Every figure is in emulated time (cycles at 16 MHz, from the harness's event trace), so the
machine's load does not enter it. For each scenario a fresh emulated board runs the firmware
(on-off valve build) on the simulated rig, and this process talks to it through its pty:

- telemetry: RATE 100 and RATE 2000 (more than the wire carries); frames/s against the wire
  limit at 115200 8N1 for 42-byte frames (274/s) and against simavr's own UART ceiling;
- MCU load: the share of cycles awake, and the control cycle's cost in cycles (the probe pin
  D12 is high while it runs, interrupts included), idle and while both loops are working;
- floods: 0.5 s of back-to-back HB (answers longer than requests) and of LIM frames whose four
  fields take the longest arithmetic, at wire speed while holding 100 kPa: the control cycle's
  period and cost while it lasts, the answers dropped (the firmware's own count) and sent, the
  telemetry rate;
- latency: from a setpoint frame's last byte arriving to the valve output changing;
- a chart (bench/out/firmware_boards.png): one command script on the simulated board and on
  both firmware builds, so the on-off valves' steps at low pressure can be seen.
"""

from __future__ import annotations

import argparse
import itertools
import statistics
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import serial

from octogripper_ros.emulated import EmulatedBoard
from octogripper_ros.link import wire as p
from octogripper_ros.sim.board import SimBoard
from octogripper_ros.sim.grippers import gripper_params
from octogripper_ros.sim.pty_runner import PtyBoardRunner
from octogripper_ros.sim.scene import load_scene
from octogripper_ros.sim.world import SensorParams, SimWorld

OUT = Path(__file__).resolve().parent / "out" / "firmware_boards.png"
SCRIPT = (  # (time s, request): the same commands for every board
    (0.2, ("LIM", "250", "2000", "120", "500")),
    (0.2, ("VAC", "-80.0")),
    (0.3, ("INF", "250.0")),
    (1.1, ("INF", "120.0")),
    (1.9, ("INF", "30.0")),
    (2.7, ("INF", "0.0")),
    (3.1, ("VAC", "0.0")),
)
SCRIPT_END_S = 3.6

F_CPU = 16_000_000
WIRE_BAUD = 115_200
WIRE_FRAME_BYTES = 42  # $12345,TEL,1234567,250.0,-80.0,0B,00*XXXX + LF
SIMAVR_BYTE_CYCLES = 17 * 8 * 11  # UBRR 16 with U2X; simavr counts 11 bits a byte
CONTROL_PERIOD_CYCLES = F_CPU // 1000
FILL, EXHAUST_CLOSED = 0x01, 0x02


@dataclass
class Trace:
    """The harness's events: probe edges, host LFs delivered, valve outputs, LFs sent."""

    probe: list[tuple[int, int]] = field(default_factory=list)
    host_lf: list[int] = field(default_factory=list)
    outputs: list[tuple[int, int]] = field(default_factory=list)
    board_lf: list[int] = field(default_factory=list)
    total: int = 0
    sleeping: int = 0

    @classmethod
    def read(cls, path: Path) -> Trace:
        t = cls()
        for line in path.read_text().splitlines():
            kind, *values = line.split()
            numbers = [int(v) for v in values]
            match kind:
                case "p":
                    t.probe.append((numbers[0], numbers[1]))
                case "r":
                    t.host_lf.append(numbers[0])
                case "o":
                    t.outputs.append((numbers[0], numbers[1]))
                case "t":
                    t.board_lf.append(numbers[0])
                case "s":
                    t.total, t.sleeping = numbers
        return t

    def cycle_starts(self, start: int, end: int) -> list[int]:
        """Cycles at which the probe pin rose (a control cycle began) within [start, end]."""
        return [c for c, level in self.probe if level and start <= c <= end]

    def control_cycles(self, start: int = 0) -> list[int]:
        """Cycles the probe pin stayed high, per control cycle after `start`."""
        out, rose = [], None
        for cycle, level in self.probe:
            if cycle < start:
                continue
            if level:
                rose = cycle
            elif rose is not None:
                out.append(cycle - rose)
                rose = None
        return out


class Host:
    """Minimal host: one request at a time, every frame kept with its arrival time."""

    def __init__(self, link: Path) -> None:
        self.port = serial.Serial(str(link), 115200, timeout=0.01)
        self.decoder = p.FrameDecoder()
        self.frames: list[p.Frame] = []
        self.seq = 0
        self._stop = threading.Event()
        self._lock = threading.Condition()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        while not self._stop.is_set():
            data = self.port.read(4096)
            if data:
                with self._lock:
                    self.frames += self.decoder.feed(data)
                    self._lock.notify_all()

    def close(self) -> None:
        self._stop.set()
        time.sleep(0.05)
        self.port.close()

    def request(self, kind: str, *fields: str) -> p.Frame:
        self.seq += 1
        seq = self.seq
        with self._lock:
            start = len(self.frames)
        self.port.write(p.encode(p.Frame(seq, kind, fields)))
        deadline = time.monotonic() + 2.0
        with self._lock:
            while time.monotonic() < deadline:
                for frame in self.frames[start:]:
                    if frame.kind in ("OK", "ERR") and frame.seq == seq:
                        return frame
                self._lock.wait(0.05)
        raise TimeoutError(f"no answer to {kind}")

    def heartbeat(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.request("HB")
            time.sleep(0.1)

    def board_time_ms(self) -> int:
        """The board clock of the newest TEL frame."""
        with self._lock:
            tel = next(f for f in reversed(self.frames) if f.kind == "TEL")
        return p.Telemetry.from_frame(tel).board_time_ms

    def wait_board_time(self, ms: float, timeout: float = 60.0) -> None:
        deadline = time.monotonic() + timeout
        while self.board_time_ms() < ms:
            if time.monotonic() > deadline:
                raise TimeoutError(f"the board's clock did not reach {ms:.0f} ms")
            time.sleep(0.02)

    def wait_streaming(self) -> None:
        deadline = time.monotonic() + 5.0
        while time.monotonic() < deadline:
            with self._lock:
                if any(f.kind == "TEL" for f in self.frames):
                    return
            time.sleep(0.02)
        raise TimeoutError("the board does not stream")


def run(scenario, seconds: float, board_out: list | None = None) -> tuple[Trace, list[p.Frame]]:
    with tempfile.TemporaryDirectory() as tmp:
        trace = Path(tmp) / "trace.txt"
        with EmulatedBoard(scene="empty", noise_kpa=0.3, seed=1, trace=trace) as board:
            host = Host(board.link_path)
            try:
                host.wait_streaming()
                scenario(host, seconds)
                if board_out is not None:
                    board_out.append(board.answers_dropped())
            finally:
                host.close()
        return Trace.read(trace), host.frames


def telemetry(seconds: float) -> None:
    print("== telemetry over the emulated UART")
    limit = WIRE_BAUD / 10 / WIRE_FRAME_BYTES
    simavr_bytes_s = F_CPU / SIMAVR_BYTE_CYCLES
    for rate in ("100", "2000"):

        def scenario(host: Host, s: float, rate: str = rate) -> None:
            host.request("RATE", rate)
            host.heartbeat(s)

        _, frames = run(scenario, seconds)
        tels = [p.Telemetry.from_frame(f) for f in frames if f.kind == "TEL"][5:]
        span_s = (tels[-1].board_time_ms - tels[0].board_time_ms) / 1000.0
        per_s = (len(tels) - 1) / span_s
        size = statistics.mean(len(p.encode(f)) for f in frames if f.kind == "TEL")
        busy = per_s * size / simavr_bytes_s
        print(
            f"  RATE {rate:>4}: {per_s:6.1f} TEL/s of {size:.1f} bytes: {per_s * size:6.0f} B/s, "
            f"{100 * busy:5.1f} % of simavr's UART ({simavr_bytes_s:.0f} B/s)"
        )
        if rate == "2000":
            print(
                f"  wire limit at 115200 8N1 for {WIRE_FRAME_BYTES}-byte frames: {limit:.0f}/s; "
                f"a line kept {100 * busy:.1f} % busy carries {busy * limit:.0f} of them "
                f"({100 * busy:.1f} % of the limit)"
            )


def load(seconds: float) -> None:
    print("== MCU load (cycles at 16 MHz; a control cycle every 16000)")
    for name, commands in (
        ("vented, TEL 100 Hz", ()),
        ("inflating to 200 kPa + vacuum -80, TEL 100 Hz", (("INF", "200.0"), ("VAC", "-80.0"))),
        (
            "holding 200 kPa + vacuum, TEL 2000 Hz",
            (("INF", "200.0"), ("VAC", "-80.0"), ("RATE", "2000")),
        ),
    ):

        def scenario(host: Host, s: float, commands=commands) -> None:
            for kind, *fields in commands:
                host.request(kind, *fields)
            host.heartbeat(s)

        trace, _ = run(scenario, seconds)
        cycles = trace.control_cycles(start=trace.total // 4)
        awake = 1.0 - trace.sleeping / trace.total
        share = sum(cycles) / (len(cycles) * CONTROL_PERIOD_CYCLES)
        print(
            f"  {name}: control cycle median {statistics.median(cycles):.0f}, "
            f"p99 {sorted(cycles)[int(0.99 * len(cycles))]}, max {max(cycles)} cycles "
            f"({100 * share:.1f} % of the MCU); awake {100 * awake:.1f} % of all cycles"
        )


HOSTILE = "1.234567890123456789e-38"  # 19 digits, far below 1: the longest arithmetic a field asks


def flood(kind: str = "HB", fields: tuple[str, ...] = (), seconds: float = 0.5) -> None:
    print(f"== a flood: {seconds} s of back-to-back {kind} {','.join(fields)} at wire speed")
    sent: list[int] = []

    def scenario(host: Host, _s: float) -> None:
        host.request("INF", "100.0")
        host.heartbeat(0.5)
        data = bytearray()
        while len(data) < seconds * WIRE_BAUD / 10:
            host.seq += 1
            sent.append(host.seq)
            data += p.encode(p.Frame(host.seq, kind, fields))
        before = host.board_time_ms()
        host.port.write(data)
        # The emulated UART delivers 10 695 bytes/s of emulated time; a loaded machine runs the
        # emulation slower than the wall: wait for the board's own clock.
        host.wait_board_time(before + 1000 * len(data) / (F_CPU / SIMAVR_BYTE_CYCLES) + 200)
        host.heartbeat(0.3)

    dropped: list[int] = []
    trace, frames = run(scenario, 0.0, dropped)
    # The flood: the longest run of host LFs that came back to back (a frame's byte time apart).
    runs: list[list[int]] = [[]]
    for lf in trace.host_lf:
        if runs[-1] and lf - runs[-1][-1] > 2 * p.MAX_FRAME_LEN * SIMAVR_BYTE_CYCLES:
            runs.append([])
        runs[-1].append(lf)
    flood_lfs = max(runs, key=len)
    start, end = flood_lfs[0], flood_lfs[-1]
    starts = trace.cycle_starts(start, end)
    periods = [b - a for a, b in itertools.pairwise(starts)]
    costs = trace.control_cycles(start)[: len(starts)]
    answered = sum(1 for f in frames if f.kind in ("OK", "ERR") and f.seq in set(sent))
    tels = [
        p.Telemetry.from_frame(f)
        for f in frames
        if f.kind == "TEL" and start <= int(f.fields[0]) * F_CPU // 1000 <= end
    ]
    span_s = (end - start) / F_CPU
    print(
        f"  {len(sent)} frames over {span_s:.2f} s of emulated UART: {answered} answered, "
        f"{dropped[0]} dropped (the firmware's count), {len(sent) - answered - dropped[0]} lost "
        f"(bytes past a full RX ring: the board was busy)"
    )
    print(
        f"  control cycle period median {statistics.median(periods) / F_CPU * 1e6:.0f} us, "
        f"max {max(periods) / F_CPU * 1e6:.0f} us; its cost median "
        f"{statistics.median(costs):.0f}, max {max(costs)} cycles; "
        f"{len(tels) / span_s:.0f} TEL/s meanwhile (RATE 100)"
    )


def latency(trials: int) -> None:
    print("== setpoint frame -> valve output (from the frame's last byte)")

    def scenario(host: Host, _s: float) -> None:
        host.request("LIM", "300", "5000", "120", "10000")  # no heartbeats needed between
        for _ in range(trials):
            host.request("INF", "100.0")
            time.sleep(0.15)
            host.request("INF", "0.0")
            time.sleep(0.15)

    trace, _ = run(scenario, 0.0)
    lfs = trace.host_lf[-2 * trials :]  # the INF frames, after ID-free start and LIM
    fills, vents = [], []
    for i, lf in enumerate(lfs):
        opening = i % 2 == 0
        for cycle, valves in trace.outputs:
            if cycle <= lf:
                continue
            if opening and valves & FILL:
                fills.append(cycle - lf)
                break
            if not opening and not valves & EXHAUST_CLOSED:
                vents.append(cycle - lf)
                break
    for name, values in (
        ("INF 100.0 -> fill valve opens", fills),
        ("INF 0.0 -> exhaust opens", vents),
    ):
        us = [v * 1e6 / F_CPU for v in values]
        print(
            f"  {name}: median {statistics.median(us):.0f} us, min {min(us):.0f}, "
            f"max {max(us):.0f} us over {len(us)} frames (control cycle 1000 us)"
        )


def play_script(host: Host) -> list[p.Telemetry]:
    start = time.monotonic()
    for at, (kind, *fields) in SCRIPT:
        while time.monotonic() - start < at:
            host.request("HB")
            time.sleep(0.05)
        host.request(kind, *fields)
    while time.monotonic() - start < SCRIPT_END_S:
        host.request("HB")
        time.sleep(0.05)
    tels = [p.Telemetry.from_frame(f) for f in host.frames if f.kind == "TEL"]
    t0 = tels[0].board_time_ms
    return [t for t in tels if t.board_time_ms - t0 <= SCRIPT_END_S * 1000 + 500]


def boards_chart() -> None:
    print(f"== one script on three boards: {OUT}")
    runs: dict[str, list[p.Telemetry]] = {}
    world = SimWorld(
        gripper_params("alpha_4_5"),
        load_scene("empty"),
        SensorParams(0.3, seed=1),
        SensorParams(0.3, seed=2),
    )
    with PtyBoardRunner(SimBoard(world)) as runner:
        host = Host(runner.link_path)
        host.wait_streaming()
        runs["simulated board"] = play_script(host)
        host.close()
    for output in ("valves", "proportional"):
        with EmulatedBoard(scene="empty", noise_kpa=0.3, seed=1, output=output) as board:
            host = Host(board.link_path)
            host.wait_streaming()
            runs[f"firmware, {output}"] = play_script(host)
            host.close()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (inf, vac) = plt.subplots(2, 1, sharex=True, figsize=(10, 6))
    for name, tels in runs.items():
        t0 = tels[0].board_time_ms
        t = [(x.board_time_ms - t0) / 1000.0 for x in tels]
        inf.plot(t, [x.inflation_kpa for x in tels], label=name, lw=1.2)
        vac.plot(t, [x.vacuum_kpa for x in tels], label=name, lw=1.2)
    inf.set_ylabel("inflation (kPa)")
    vac.set_ylabel("vacuum (kPa)")
    vac.set_xlabel("board time since the first frame (s; the script's times are host times)")
    inf.legend(loc="upper right")
    inf.set_title("INF 250 -> 120 -> 30 -> 0 kPa and VAC -80 -> 0 on each board (empty scene)")
    for ax in (inf, vac):
        ax.grid(alpha=0.3)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(OUT, dpi=110)
    for name, tels in runs.items():
        t0 = tels[0].board_time_ms
        for lo, hi, what in ((0.9, 1.1, 250), (1.7, 1.9, 120), (2.4, 2.6, 30)):
            held = [
                x.inflation_kpa
                for x in tels
                if x.inflation_kpa is not None and lo <= (x.board_time_ms - t0) / 1000 <= hi
            ]
            print(f"  {name}: holding {what} kPa: {min(held):.1f} .. {max(held):.1f} kPa")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seconds", type=float, default=2.0)
    parser.add_argument("--trials", type=int, default=20)
    args = parser.parse_args()
    telemetry(args.seconds)
    load(args.seconds)
    flood()
    flood("LIM", (HOSTILE,) * 4)
    latency(args.trials)
    boards_chart()


if __name__ == "__main__":
    main()
