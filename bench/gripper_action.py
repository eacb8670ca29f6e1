"""The gripper action as MoveIt sees it: cancel -> VENT frame on the wire, goal -> feedback.

One process: driver_node on the simulated board (a pty, the real serial path), task_node with
its control_msgs/GripperCommand server, and a client node playing MoveIt, all on one executor
thread as the package runs them. Each run sends a grip goal, waits for its first feedback, lets
the attach run (vacuum on, no seal: the scene's suckers reach the sheet only after 60 s),
cancels, and times:

  goal -> accepted         the goal's answer at the client
  goal -> first feedback   the first GripperCommand feedback at the client
  cancel -> VENT on wire   the client's cancel request to the VENT frame's arrival at the board
  cancel -> result         the client's cancel request to the canceled result at the client
  feedback interval        between consecutive feedback messages (rate >= 10 Hz asked)

Goal: cancel -> VENT <= 50 ms at p99. Writes bench/out/gripper_action.png (the distributions).
Figures depend on the machine's load (2 shared cores here): run it alone, under nice if others
work.

    .venv/bin/python bench/gripper_action.py [--runs 100]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import TypedDict

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _driver_process import wait
from _graph import graph, profile_with, write_yaml

from octogripper_ros.nodes.common import confine_dds_to_localhost
from octogripper_ros.resources import config_dir

OUT = Path(__file__).resolve().parent / "out"
GOAL_MS = 50.0


class Run(TypedDict):
    accepted_ms: float
    first_feedback_ms: float
    vent_ms: float
    result_ms: float
    gaps_ms: list[float]
    status: int


def one_run(g, client, GripperCommand) -> Run:
    board = g.board
    marks: dict[str, float] = {}
    feedback: list[float] = []
    done = threading.Event()

    def on_feedback(_msg) -> None:
        feedback.append(time.monotonic())

    goal = GripperCommand.Goal()
    goal.command.position = 1.0
    t_goal = time.monotonic()
    sent = client.send_goal_async(goal, feedback_callback=on_feedback)
    sent.add_done_callback(lambda _f: marks.setdefault("accepted", time.monotonic()))
    wait(lambda: sent.done() and feedback, 5.0, "accept and first feedback", 0.001)
    handle = sent.result()
    wait(lambda: board.vacuum_setpoint_kpa < 0.0, 5.0, "vacuum on", 0.001)
    time.sleep(0.3)  # attach under way: the vacuum line pulling down, feedback flowing
    board.request_times = []
    t_cancel = time.monotonic()
    canceled = handle.cancel_goal_async()
    result = handle.get_result_async()

    def on_result(_f: object) -> None:
        marks.setdefault("result", time.monotonic())
        done.set()

    result.add_done_callback(on_result)
    if not done.wait(5.0):
        raise RuntimeError("no result after cancel")
    wait(lambda: canceled.done(), 5.0, "cancel answer", 0.001)
    wait(lambda: any(kind == "VENT" for _, kind in board.request_times), 5.0, "VENT frame", 0.001)
    t_vent = next(t for t, kind in board.request_times if kind == "VENT")
    board.request_times = None
    status = result.result().status
    wait(
        lambda: g.phase() == "idle" and board.vacuum_setpoint_kpa == 0.0,
        5.0,
        "idle, vacuum off",
        0.001,
    )
    gaps = np.diff([t for t in feedback if t < t_cancel])
    return {
        "accepted_ms": (marks["accepted"] - t_goal) * 1e3,
        "first_feedback_ms": (feedback[0] - t_goal) * 1e3,
        "vent_ms": (t_vent - t_cancel) * 1e3,
        "result_ms": (marks["result"] - t_cancel) * 1e3,
        "gaps_ms": list(gaps * 1e3),
        "status": status,
    }


def table(name: str, values_ms: list[float]) -> str:
    a = np.asarray(values_ms)
    p50, p99 = np.percentile(a, [50, 99])
    return f"{name:24s} {len(a):6d} {p50:9.1f} {p99:9.1f} {a.max():9.1f}"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=100)
    args = parser.parse_args()
    confine_dds_to_localhost()
    from action_msgs.msg import GoalStatus
    from control_msgs.action import GripperCommand

    with tempfile.TemporaryDirectory() as tmp:
        import yaml

        scene = yaml.safe_load((config_dir("scenes") / "sheet.yaml").read_text())
        scene["object"]["contact_delay_s"] = 60.0
        scene_path = write_yaml(Path(tmp) / "late_sheet.yaml", scene)
        profile = profile_with(Path(tmp), "long_attach", attach_timeout_s=120.0)
        with graph(scene_path, profile, noise_kpa=0.3, seed=1) as g:
            client = g.gripper_client
            if not client.wait_for_server(timeout_sec=10.0):
                raise RuntimeError("no gripper_cmd server")
            wait(lambda: g.task.not_ready() == "", 10.0, "task node ready", 0.001)
            runs = [one_run(g, client, GripperCommand) for _ in range(args.runs)]
    canceled = sum(r["status"] == GoalStatus.STATUS_CANCELED for r in runs)
    rows = {
        "goal -> accepted": [r["accepted_ms"] for r in runs],
        "goal -> first feedback": [r["first_feedback_ms"] for r in runs],
        "cancel -> VENT on wire": [r["vent_ms"] for r in runs],
        "cancel -> result": [r["result_ms"] for r in runs],
        "feedback interval": [gap for r in runs for gap in r["gaps_ms"]],
    }
    print(f"{args.runs} runs, {canceled} ended canceled")
    print(f"{'ms':24s} {'n':>6s} {'p50':>9s} {'p99':>9s} {'max':>9s}")
    for name, values in rows.items():
        print(table(name, values))
    vent_p99 = float(np.percentile(rows["cancel -> VENT on wire"], 99))
    verdict = "PASS" if vent_p99 <= GOAL_MS else "FAIL"
    print(f"cancel -> VENT p99 {vent_p99:.1f} ms vs goal {GOAL_MS:.0f} ms: {verdict}")
    rate = 1e3 / float(np.median(rows["feedback interval"]))
    print(f"feedback rate (median interval): {rate:.1f} Hz")
    plot(rows)
    return 0 if canceled == args.runs else 1


def plot(rows: dict[str, list[float]]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    OUT.mkdir(exist_ok=True)
    fig, ax = plt.subplots(figsize=(8, 4))
    names = list(rows)
    ax.boxplot([rows[n] for n in names], orientation="horizontal", whis=(1, 99), showfliers=True)
    ax.set_yticks(range(1, len(names) + 1), names)
    ax.axvline(
        GOAL_MS, color="tab:red", ls="--", lw=1, label=f"cancel -> VENT goal {GOAL_MS:.0f} ms"
    )
    ax.set_xscale("log")
    ax.set_xlabel("ms (whiskers: p1..p99)")
    ax.set_title("control_msgs/GripperCommand on the simulated gripper")
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(OUT / "gripper_action.png", dpi=120)
    print(f"wrote {OUT / 'gripper_action.png'}")


if __name__ == "__main__":
    raise SystemExit(main())
