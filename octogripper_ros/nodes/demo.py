"""make demo: the paper's reference sheet task on the simulated gripper, end to end, via ROS.

Brings up driver_node on the simulated board (sheet scene, alpha 4.5 deg gripper) and task_node
in this process (real rclpy, DDS on localhost only), calls `start_task` at t = 2 s as the paper's
operator did, records the run as a ROS 2 bag in MCAP (out/sheet_task.mcap: both pressures, the
setpoint, joint_states, task_phase, /diagnostics, driver_state, arm_shape), then prints the
phase timeline beside the paper's and draws both pressures against time with the phases shaded
(out/sheet_task.png), both read back from that recording (docs/REFERENCES.md: the sheet task).
`--board firmware` (make demo BOARD=firmware) runs the same task on the reference firmware.
"""

from __future__ import annotations

import argparse
import threading
import time
from pathlib import Path

import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile
from std_msgs.msg import String
from std_srvs.srv import Trigger

from .. import plot
from ..description import urdf_xml
from ..settings import SettingsError
from ..sim.factory import sim_runners
from ..sim.scene import SceneError, load_scene
from ..timeline import plot_timeline
from ..yaml_file import shown
from .common import confine_dds_to_localhost, make_executor
from .driver_node import DriverNode
from .recorder_node import RecorderNode
from .task_node import TaskNode
from .task_params import named_profile

BOARD_PORTS = {"sim": "sim", "firmware": "emulated"}  # --board -> the driver's port


class Operator(Node):
    """The paper's operator: calls start_task and watches the phase until the task is over
    (the recording, not this node, is what the timeline and the chart are made from)."""

    def __init__(self) -> None:
        super().__init__("demo_operator")
        self.t0 = time.monotonic()
        self.lock = threading.Lock()
        self.phases: list[tuple[float, str]] = []
        latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.create_subscription(String, "task_phase", self._on_phase, latched)
        self.start_task = self.create_client(Trigger, "start_task")
        # What robot_state_publisher would publish: the recording carries the model too.
        self.description = self.create_publisher(String, "robot_description", latched)

    def elapsed(self) -> float:
        return time.monotonic() - self.t0

    def _on_phase(self, msg: String) -> None:
        with self.lock:
            if not self.phases or self.phases[-1][1] != msg.data:
                self.phases.append((self.elapsed(), msg.data))

    def phase(self) -> str:
        with self.lock:
            return self.phases[-1][1] if self.phases else ""


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--scene", default="sheet")
    parser.add_argument("--gripper", default="alpha_4_5", choices=["alpha_4_5", "alpha_9"])
    parser.add_argument(
        "--profile",
        help="task profile: a name in config/profiles or a YAML path (default: --gripper's own)",
    )
    parser.add_argument("--out", default="out/sheet_task.png", help="the chart")
    parser.add_argument(
        "--record", default="out/sheet_task.mcap", help="the recording (MCAP ROS 2 bag)"
    )
    parser.add_argument(
        "--board",
        default="sim",
        choices=sorted(BOARD_PORTS),
        help="the simulated board, or the reference firmware on an emulated MCU (docs/FIRMWARE.md)",
    )
    args = parser.parse_args(argv)
    profile = args.profile or args.gripper
    if problem := file_problem(args.scene, profile, Path(args.out)):
        parser.exit(2, f"{parser.prog}: error: {problem}\n")  # before anything starts

    confine_dds_to_localhost()
    rclpy.init()
    # The slow starts (the task node's effort curve, the URDF) before the driver: once its
    # link runs, the board's watchdog wants heartbeats, and the executor spins right after.
    task = TaskNode(parameter_overrides=[Parameter("profile", value=profile)])
    operator = Operator()
    operator.description.publish(String(data=urdf_xml(args.gripper)))
    recorder = RecorderNode(parameter_overrides=[Parameter("path", value=args.record)])
    driver = DriverNode(
        parameter_overrides=[
            Parameter("port", value=BOARD_PORTS[args.board]),
            Parameter("sim_scene", value=args.scene),
            Parameter("sim_gripper", value=args.gripper),
        ]
    )
    nodes = (recorder, driver, task, operator)
    executor = make_executor()
    for node in nodes:
        executor.add_node(node)
    operator.t0 = time.monotonic()  # the recording starts now: t = 0 of its timeline
    threading.Thread(target=executor.spin, daemon=True).start()
    try:
        code = run(operator, driver, args)
    finally:
        executor.shutdown(timeout_sec=2.0)
        driver.close()
        recorder.close()
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()
    return report(Path(args.record), Path(args.out), args) if code is None else code


def file_problem(scene: str, profile: str, out: Path) -> str:
    """Why the demo cannot use these files, in one line ('' if it can)."""
    try:
        load_scene(scene)
        named_profile(profile)
    except (SceneError, SettingsError) as exc:
        return str(exc)
    if out.is_dir():
        return f"--out {shown(out)} is a directory, not a file to write the chart to"
    return ""


def run(operator: Operator, driver: DriverNode, args: argparse.Namespace) -> int | None:
    """The task, from start_task at t = 2 s to both lines back at ambient; None when it ran."""
    if driver.hardware is None or not driver.hardware.wait_connected(5.0):
        print(f"the driver did not connect to the {args.board} board")
        return 1
    board = "simulated board" if args.board == "sim" else "reference firmware on an emulated MCU"
    print(f"{board}: {args.gripper} gripper, scene '{args.scene}'; start_task at t = 2 s")
    while operator.elapsed() < 2.0:
        time.sleep(0.01)
    if not operator.start_task.wait_for_service(timeout_sec=5.0):
        print("start_task service did not appear")
        return 1
    answer = operator.start_task.call_async(Trigger.Request())
    deadline = operator.elapsed() + 40.0
    while operator.elapsed() < deadline and not (
        answer.done() and operator.phase() in ("idle", "fault") and len(operator.phases) > 2
    ):
        time.sleep(0.05)
    end = operator.elapsed() + 0.5
    while operator.elapsed() < end:  # record the lines settling at ambient
        time.sleep(0.05)
    result = answer.result()
    print(f"start_task -> success={result.success} '{result.message}'")
    hw = driver.hardware
    boards = sim_runners(hw.transports if hw else None)
    cap = hw.envelope.max_inflation_kpa if hw else float("nan")
    if boards:  # the simulated board knows its true pressure
        peak = boards[0].board.max_inflation_seen_kpa
        print(f"outcome: peak inflation {peak:.1f} kPa (cap {cap:.0f} kPa)")
    return None


def report(recording: Path, out: Path, args: argparse.Namespace) -> int:
    """The timeline and the chart, both read back from the recording."""
    try:
        timeline = plot.load(recording)
    except plot.PlotError as exc:
        print(f"the recording cannot be read back: {exc}")
        return 1
    print(f"\nrecording: {recording.resolve()} ({recording.stat().st_size / 1e6:.1f} MB)")
    print("phase timeline (s), from the recording:")
    for span in timeline.spans:
        print(f"  {span.start:6.2f} - {span.end:6.2f}  {span.phase}")
    print(
        "  the paper's sheet task: vacuum 2 s, seal 4 s, lift 4-6.5 s, wrap 6.5 s, transport 8 s, "
        "deliver 12 s"
    )
    if args.board != "sim":
        peak = max((kpa for _t, kpa in timeline.samples["inflation"]), default=float("nan"))
        print(f"outcome: peak inflation {peak:.1f} kPa measured")
    plot_timeline(
        timeline.samples, timeline.spans, out, title=f"{args.gripper}, scene '{args.scene}'"
    )
    print(f"chart: {out.resolve()}")
    phases = [span.phase for span in timeline.spans]
    return 0 if phases and phases[-1] == "idle" and "transport" in phases else 1


if __name__ == "__main__":
    raise SystemExit(main())
