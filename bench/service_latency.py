"""Service latency, vent-to-wire time and telemetry gaps with slow and frozen boards.

    python bench/service_latency.py [--rounds 10]

driver_node runs as its own process (as `ros2 run` would start it) on simulated boards served
from this process behind real ptys; a client node here calls its services and subscribes to its
pressures. Three boards:

- healthy: one board, answers at once;
- late: one board that answers every request 150 ms late (telemetry on time);
- frozen: regulator and vacuum generator on two ports; the vacuum board freezes (no answers,
  no telemetry) while set_vacuum is outstanding to it.

Each round calls a service that waits on the board (clear_faults, or set_vacuum for the frozen
one) and 50 ms later `vent`. Measured: each service's latency (call -> answer, in this process),
how long after the vent call its VENT frame arrived at each board's pty (the board's wire log:
bytes as they arrived, even at a frozen board), and the gaps between inflation_pressure messages
over the whole run (a blocked executor or I/O thread would show as a gap). Writes
bench/out/service_latency.png.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
from _driver_process import ROOT, driver_process, spinning, wait
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import FluidPressure
from std_srvs.srv import SetBool, Trigger
from telemetry import wakeup_jitter

from octogripper_ros.link import wire as p
from octogripper_ros.sim.factory import LINE_CHOICES, SimSettings, board_runner
from octogripper_ros.sim.pty_runner import PtyBoardRunner

LATE_S = 0.15
VENT_AFTER_S = 0.05


class Client(Node):
    def __init__(self) -> None:
        super().__init__("service_latency_bench")
        self.arrivals: list[float] = []
        self.lock = threading.Lock()
        self.create_subscription(
            FluidPressure, "inflation_pressure", self._on_pressure, qos_profile_sensor_data
        )
        self.calls = {
            "vent": self.create_client(Trigger, "vent"),
            "clear_faults": self.create_client(Trigger, "clear_faults"),
            "set_vacuum": self.create_client(SetBool, "set_vacuum"),
        }

    def _on_pressure(self, _msg: FluidPressure) -> None:
        with self.lock:
            self.arrivals.append(time.monotonic())

    def call(self, name: str) -> tuple[float, threading.Event, list]:
        """Call now; returns (call time, done event, [latency, success, message])."""
        client = self.calls[name]
        request = SetBool.Request(data=True) if name == "set_vacuum" else Trigger.Request()
        done, result = threading.Event(), []
        t0 = time.monotonic()

        def finished(future) -> None:
            answer = future.result()
            result.extend([time.monotonic() - t0, answer.success, answer.message])
            done.set()

        client.call_async(request).add_done_callback(finished)
        return t0, done, result


def vent_arrival(runner: PtyBoardRunner, after: float) -> float:
    """When the first VENT written after `after` arrived at this board's pty."""
    decoder = p.FrameDecoder()
    for t, data in list(runner.wire_log or []):
        for frame in decoder.feed(data):
            if frame.kind == p.Kind.VENT and t >= after:
                return t
    return float("nan")


def handshakes(runner: PtyBoardRunner) -> int:
    """RATE requests the board has handled: one per completed handshake (cheap to ask, so the
    waiting loop does not starve the board threads of this process)."""
    return sum(kind == p.Kind.SET_RATE for _t, kind in list(runner.board.request_times or []))


def scenario(name: str, client: Client, tmp: Path, rounds: int) -> dict:
    split = name == "frozen"
    settings = SimSettings(noise_kpa=0.3, seed=1)
    if split:
        runners = [
            board_runner(settings, LINE_CHOICES["INF"], str(tmp / f"{name}_inf")).start(),
            board_runner(settings, LINE_CHOICES["VAC"], str(tmp / f"{name}_vac")).start(),
        ]
        ports = {"port": str(runners[0].link_path), "vacuum_port": str(runners[1].link_path)}
    else:
        runners = [board_runner(settings, link_path=str(tmp / name)).start()]
        ports = {"port": str(runners[0].link_path)}
    for runner in runners:
        runner.wire_log = []
        runner.board.request_times = []
    target = runners[-1]  # the board the waiting service talks to
    rows: list[dict] = []
    try:
        with driver_process(ports, tmp / f"{name}.log") as driver:
            for service in client.calls.values():
                if not service.wait_for_service(timeout_sec=20.0):
                    raise RuntimeError(f"driver services did not appear: {driver.log_path}")
            wait(lambda: all(handshakes(r) for r in runners), 20.0, "the handshakes", 0.01)
            time.sleep(0.5)
            with client.lock:
                client.arrivals.clear()
            waiting = "set_vacuum" if split else "clear_faults"
            for _ in range(rounds):
                if split:
                    connects = handshakes(target)
                    target.board.faults_injected.frozen = True
                elif name == "late":
                    target.board.faults_injected.response_delay_s = LATE_S
                _, wait_done, wait_result = client.call(waiting)
                time.sleep(VENT_AFTER_S)
                t_vent, vent_done, vent_result = client.call("vent")
                if not (vent_done.wait(10.0) and wait_done.wait(10.0)):
                    raise RuntimeError(
                        f"{name}: a service did not answer within 10 s; driver:\n"
                        f"{driver.said(3000)}"
                    )
                rows.append(
                    {
                        "waiting_s": wait_result[0],
                        "waiting_ok": wait_result[1],
                        "vent_s": vent_result[0],
                        "vent_ok": vent_result[1],
                        "vent_wire_s": [vent_arrival(r, t_vent) - t_vent for r in runners],
                    }
                )
                target.board.faults_injected.frozen = False
                target.board.faults_injected.response_delay_s = 0.0
                if split:  # the frozen link was lost: let it reconnect before the next round
                    wait(lambda c=connects: handshakes(target) > c, 10.0, "the reconnect", 0.01)
                time.sleep(0.3)
            with client.lock:
                arrivals = list(client.arrivals)
    finally:
        for runner in runners:
            runner.stop()
    gaps = np.diff(arrivals) * 1e3 if len(arrivals) > 1 else np.array([np.nan])
    return {"name": name, "waiting": waiting, "rows": rows, "gaps_ms": gaps, "t": arrivals}


def summary(result: dict) -> list[str]:
    rows = result["rows"]
    wait_ms = np.array([r["waiting_s"] for r in rows]) * 1e3
    vent_ms = np.array([r["vent_s"] for r in rows]) * 1e3
    wire_ms = np.array([r["vent_wire_s"][-1] for r in rows]) * 1e3  # the busy board
    gaps = result["gaps_ms"]
    ok = sum(r["vent_ok"] for r in rows)
    return [
        f"{result['name']:>8} {result['waiting'] + ' latency':>22} p50 {np.median(wait_ms):7.1f}"
        f" max {wait_ms.max():7.1f} ms ({sum(r['waiting_ok'] for r in rows)}/{len(rows)} ok)",
        f"{'':>8} {'vent latency':>22} p50 {np.median(vent_ms):7.1f} max {vent_ms.max():7.1f} ms"
        f" ({ok}/{len(rows)} ok)",
        f"{'':>8} {'vent call -> on wire':>22} p50 {np.median(wire_ms):7.2f} p95"
        f" {np.percentile(wire_ms, 95):7.2f} max {wire_ms.max():7.2f} ms"
        f" (at the board the other request waits on; {np.mean(wire_ms <= 20):.0%} within 20 ms)",
        f"{'':>8} {'inflation msg gaps':>22} p50 {np.median(gaps):7.1f} p99"
        f" {np.percentile(gaps, 99):7.1f} max {gaps.max():7.1f} ms",
    ]


def plot(results: list[dict], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(results), figsize=(4.2 * len(results), 3.6), sharey=True)
    for ax, result in zip(np.atleast_1d(axes), results, strict=True):
        t = np.array(result["t"])
        if len(t) > 1:
            ax.plot(t[1:] - t[0], result["gaps_ms"], lw=0.7)
        ax.set_title(f"{result['name']} board")
        ax.set_xlabel("time (s)")
    np.atleast_1d(axes)[0].set_ylabel("gap between inflation_pressure messages (ms)")
    fig.suptitle("telemetry while services wait on the board (100 Hz: 10 ms expected)")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rounds", type=int, default=10)
    parser.add_argument("--out", default=str(ROOT / "bench" / "out" / "service_latency.png"))
    args = parser.parse_args()
    jitter = wakeup_jitter()
    sys.setswitchinterval(0.0005)  # this process serves the boards: keep its hand-offs short
    results = []
    with spinning(Client) as client, tempfile.TemporaryDirectory() as tmp:
        for name in ("healthy", "late", "frozen"):
            results.append(scenario(name, client, Path(tmp), args.rounds))
    print(
        f"this machine's wake-up jitter (a bare 1 ms select loop, late by): p99 {jitter[0]:.2f} "
        f"ms, max {jitter[1]:.1f} ms: a floor under every figure below (load average "
        f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores)"
    )
    print(
        f"{args.rounds} rounds each; vent called {VENT_AFTER_S * 1e3:.0f} ms after the wait began"
    )
    for result in results:
        print("\n".join(summary(result)))
    plot(results, Path(args.out))
    print(f"chart: {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
