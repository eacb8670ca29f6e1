"""Telemetry: rate, drops, latency and CPU of driver_node on the simulated board over a pty.

    python bench/telemetry.py [--rates 100 200 500 1000] [--seconds 5]

This process runs the simulated board (behind a real pty, recording when it sent each frame)
and a subscriber; driver_node runs as its own process, as `ros2 run` would start it. For each
rate: the achieved topic rate, frames dropped (sent by the board, never published), latency
from the board's sample to the message's arrival in the subscriber (p50/p99/max), and the
driver process's CPU per second. The serial wire-time limit at 115200 baud for the frame size
is printed beside it. Writes bench/out/telemetry.png.
"""

from __future__ import annotations

import argparse
import bisect
import os
import select
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
from _driver_process import ROOT, driver_process, spinning
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import FluidPressure

from octogripper_ros.link import wire as p
from octogripper_ros.sim.factory import SimSettings, board_runner

BAUD = 115200


def cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def wire_limit_hz() -> tuple[int, float]:
    frame = p.encode(
        p.Telemetry(12345, 1234567, 249.9, -79.9, p.Status(0x0B), p.Fault(0)).to_frame()
    )
    return len(frame), BAUD / (10 * len(frame))


def wakeup_jitter(seconds: float = 3.0) -> tuple[float, float]:
    """p99 and max (ms) of a bare 1 ms select() loop: the floor this machine's scheduler puts
    under any latency figure, whatever the driver does."""
    r, _w = os.pipe()
    stamps = []
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        select.select([r], [], [], 0.001)
        stamps.append(time.monotonic())
    gaps = np.diff(stamps) * 1e3 - 1.0
    return float(np.percentile(gaps, 99)), float(gaps.max())


class Subscriber(Node):
    def __init__(self) -> None:
        super().__init__("telemetry_bench")
        self.arrivals: list[tuple[float, float]] = []  # (stamp as monotonic, arrival monotonic)
        self.lock = threading.Lock()
        self.create_subscription(
            FluidPressure, "vacuum_pressure", self._on, qos_profile_sensor_data
        )

    def _on(self, msg: FluidPressure) -> None:
        arrival = time.monotonic()
        stamp_ros = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        # ROS time is the wall clock; map it onto this machine's monotonic clock.
        stamp = stamp_ros - (time.time() - time.monotonic())
        with self.lock:
            self.arrivals.append((stamp, arrival))


def measure(rate: float, seconds: float, sub: Subscriber, link: str) -> dict[str, float]:
    runner = board_runner(SimSettings(seed=1), link_path=link).start()
    params = {"port": link, "publish_rate_hz": rate}
    try:
        with driver_process(params, Path(f"{link}.log"), "--log-level", "warn") as driver:
            deadline = time.monotonic() + 15.0
            while time.monotonic() < deadline:  # wait until messages flow at this rate
                with sub.lock:
                    n = len(sub.arrivals)
                if n > rate:
                    break
                time.sleep(0.05)
            else:
                raise RuntimeError(
                    f"no messages at {rate:g} Hz; driver exit code {driver.process.poll()}, "
                    f"it said:\n{driver.said()}"
                )
            time.sleep(0.5)
            sent: list[float] = []
            runner.board.telemetry_times = sent
            with sub.lock:
                sub.arrivals.clear()
            cpu0, t0 = cpu_seconds(driver.process.pid), time.monotonic()
            time.sleep(seconds)
            cpu1, t1 = cpu_seconds(driver.process.pid), time.monotonic()
            runner.board.telemetry_times = None
            with sub.lock:
                got = list(sub.arrivals)
    finally:
        runner.stop()
    # Each message belongs to the latest frame the board sent before the driver stamped it.
    sent_arr = list(sent)
    latencies = []
    for stamp, arrival in got:
        i = bisect.bisect_right(sent_arr, stamp) - 1
        if i >= 0:
            latencies.append(arrival - sent_arr[i])
    lat = np.array(latencies) * 1e3
    window = [s for s in sent_arr if s < t1 - 0.05]
    return {
        "rate": rate,
        "board_hz": len(sent_arr) / (t1 - t0),
        "topic_hz": len(got) / (t1 - t0),
        "dropped": max(0, len(window) - len(got)),
        "sent": len(sent_arr),
        "p50_ms": float(np.percentile(lat, 50)) if lat.size else float("nan"),
        "p99_ms": float(np.percentile(lat, 99)) if lat.size else float("nan"),
        "max_ms": float(lat.max()) if lat.size else float("nan"),
        "cpu": (cpu1 - cpu0) / (t1 - t0),
    }


def plot(rows: list[dict[str, float]], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    rates = [r["rate"] for r in rows]
    a.plot(rates, [r["topic_hz"] for r in rows], "o-", label="topic rate")
    a.plot(rates, rates, "k:", label="asked")
    a.axvline(wire_limit_hz()[1], color="r", ls="--", label="115200 baud wire limit")
    a.set_xlabel("telemetry rate asked (Hz)")
    a.set_ylabel("achieved (Hz)")
    a.legend()
    for key, style in (("p50_ms", "o-"), ("p99_ms", "s-"), ("max_ms", "^:")):
        b.plot(rates, [r[key] for r in rows], style, label=key.replace("_ms", ""))
    b.axhline(2.0, color="r", ls="--", label="p99 goal 2 ms")
    b.set_yscale("log")
    b.set_xlabel("telemetry rate (Hz)")
    b.set_ylabel("board sample -> subscriber (ms)")
    b.legend()
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rates", type=float, nargs="+", default=[100, 200, 500, 1000])
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--out", default=str(ROOT / "bench" / "out" / "telemetry.png"))
    args = parser.parse_args()
    size, limit = wire_limit_hz()
    jitter = wakeup_jitter()
    # This process is the instrument (board thread + subscriber): keep its own GIL hand-offs
    # short, as the driver does, so it does not add milliseconds of its own to the figures.
    sys.setswitchinterval(0.0005)
    rows = []
    with spinning(Subscriber) as sub, tempfile.TemporaryDirectory() as tmp:
        for rate in args.rates:
            rows.append(measure(rate, args.seconds, sub, str(Path(tmp) / f"board{rate:g}")))
    print(
        f"TEL frame {size} bytes: wire limit at {BAUD} baud = {limit:.0f} frames/s "
        "(a pty or USB CDC has none)"
    )
    print(
        f"this machine's wake-up jitter (a bare 1 ms select loop, late by): p99 {jitter[0]:.2f} "
        f"ms, max {jitter[1]:.1f} ms: a floor under every latency figure below"
    )
    print(
        f"{'asked':>6} {'board':>7} {'topic':>7} {'dropped':>8} {'p50 ms':>7} {'p99 ms':>7} "
        f"{'max ms':>7} {'driver CPU':>10}"
    )
    for r in rows:
        print(
            f"{r['rate']:6.0f} {r['board_hz']:7.1f} {r['topic_hz']:7.1f} {r['dropped']:8d} "
            f"{r['p50_ms']:7.2f} {r['p99_ms']:7.2f} {r['max_ms']:7.2f} {100 * r['cpu']:9.1f}%"
        )
    plot(rows, Path(args.out))
    print(f"chart: {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
