"""make demo: the paper's reference sheet task on the simulated gripper, end to end, via ROS.

Brings up driver_node on the simulated board (sheet scene, alpha 4.5 deg gripper) and task_node
in this process (real rclpy, DDS on localhost only), calls `start_task` at t = 2 s as the paper's
operator did, prints the phase timeline beside the paper's, and draws both pressures against
time with the phases shaded to out/sheet_task.png (docs/REFERENCES.md: the sheet task). `--board
firmware` (make demo BOARD=firmware) runs the same task on the reference firmware, emulated.
"""

from __future__ import annotations

import argparse
import threading
import time
from pathlib import Path

import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, qos_profile_sensor_data
from sensor_msgs.msg import FluidPressure
from std_msgs.msg import String
from std_srvs.srv import Trigger

from ..sim.scene import SceneError, load_scene
from ..task import ProfileError
from ..timeline import PhaseSpan, plot_timeline
from ..yaml_file import shown
from .common import confine_dds_to_localhost, make_executor
from .driver_node import DriverNode
from .task_node import TaskNode
from .task_params import named_profile

AMBIENT_PA = 101325.0
BOARD_PORTS = {"sim": "sim", "firmware": "emulated"}  # --board -> the driver's port


class Recorder(Node):
    """What `ros2 topic echo` would show: both pressures and the phase, with arrival times."""

    def __init__(self, t0: float) -> None:
        super().__init__("demo_recorder")
        self.t0 = t0
        self.ros_t0 = self.get_clock().now().nanoseconds * 1e-9 - (time.monotonic() - t0)
        self.lock = threading.Lock()
        self.samples: dict[str, list[tuple[float, float]]] = {"inflation": [], "vacuum": []}
        self.phases: list[tuple[float, str]] = []
        for line in self.samples:
            self.create_subscription(
                FluidPressure,
                f"{line}_pressure",
                lambda m, line=line: self._on_pressure(line, m),
                qos_profile_sensor_data,
            )
        latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.create_subscription(String, "task_phase", self._on_phase, latched)
        self.start_task = self.create_client(Trigger, "start_task")

    def elapsed(self) -> float:
        return time.monotonic() - self.t0

    def _on_pressure(self, line: str, msg: FluidPressure) -> None:
        # Plot at the driver's stamp (when the board's sample was published), not at arrival.
        stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        t = stamp - self.ros_t0
        with self.lock:
            self.samples[line].append((t, (msg.fluid_pressure - AMBIENT_PA) / 1e3))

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
    parser.add_argument("--out", default="out/sheet_task.png")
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
    t0 = time.monotonic()
    driver = DriverNode(
        parameter_overrides=[
            Parameter("port", value=BOARD_PORTS[args.board]),
            Parameter("sim_scene", value=args.scene),
            Parameter("sim_gripper", value=args.gripper),
        ]
    )
    task = TaskNode(parameter_overrides=[Parameter("profile", value=profile)])
    recorder = Recorder(t0)
    executor = make_executor()
    for node in (driver, task, recorder):
        executor.add_node(node)
    threading.Thread(target=executor.spin, daemon=True).start()
    try:
        return run(recorder, driver, args)
    finally:
        executor.shutdown(timeout_sec=2.0)
        driver.close()
        for node in (driver, task, recorder):
            node.destroy_node()
        rclpy.try_shutdown()


def file_problem(scene: str, profile: str, out: Path) -> str:
    """Why the demo cannot use these files, in one line ('' if it can)."""
    try:
        load_scene(scene)
        named_profile(profile)
    except (SceneError, ProfileError) as exc:
        return str(exc)
    if out.is_dir():
        return f"--out {shown(out)} is a directory, not a file to write the chart to"
    return ""


def run(recorder: Recorder, driver: DriverNode, args: argparse.Namespace) -> int:
    if driver.hardware is None or not driver.hardware.wait_connected(5.0):
        print(f"the driver did not connect to the {args.board} board")
        return 1
    board = "simulated board" if args.board == "sim" else "reference firmware on an emulated MCU"
    print(f"{board}: {args.gripper} gripper, scene '{args.scene}'; start_task at t = 2 s")
    while recorder.elapsed() < 2.0:
        time.sleep(0.01)
    if not recorder.start_task.wait_for_service(timeout_sec=5.0):
        print("start_task service did not appear")
        return 1
    answer = recorder.start_task.call_async(Trigger.Request())
    deadline = recorder.elapsed() + 40.0
    while recorder.elapsed() < deadline and not (
        answer.done() and recorder.phase() in ("idle", "fault") and len(recorder.phases) > 2
    ):
        time.sleep(0.05)
    end = recorder.elapsed() + 0.5
    while recorder.elapsed() < end:  # record the lines settling at ambient
        time.sleep(0.05)
    result = answer.result()
    print(f"start_task -> success={result.success} '{result.message}'")
    with recorder.lock:
        phases = list(recorder.phases)
        samples = {k: list(v) for k, v in recorder.samples.items()}
    print("\nphase timeline (s):")
    for (t, phase), nxt in zip(phases, [*phases[1:], (recorder.elapsed(), "")], strict=True):
        print(f"  {t:6.2f} - {nxt[0]:6.2f}  {phase}")
    print(
        "  the paper's sheet task: vacuum 2 s, seal 4 s, lift 4-6.5 s, wrap 6.5 s, transport 8 s, "
        "deliver 12 s"
    )
    outcome = task_outcome(driver, samples)
    print(f"outcome: {outcome}")
    spans = [
        PhaseSpan(p, t, nxt[0])
        for (t, p), nxt in zip(phases, [*phases[1:], (recorder.elapsed(), "")], strict=True)
    ]
    out = Path(args.out)
    plot_timeline(samples, spans, out, title=f"{args.gripper}, scene '{args.scene}'")
    print(f"chart: {out.resolve()}")
    return 0 if phases and phases[-1][1] == "idle" and "transport" in [p for _, p in phases] else 1


def task_outcome(driver: DriverNode, samples: dict[str, list[tuple[float, float]]]) -> str:
    hw, boards = driver.hardware, driver.sim_boards
    cap = hw.envelope.max_inflation_kpa if hw else float("nan")
    if boards:  # the simulated board knows its true pressure
        peak = boards[0].board.max_inflation_seen_kpa
        return f"peak inflation {peak:.1f} kPa (cap {cap:.0f} kPa)"
    peak = max((kpa for _t, kpa in samples["inflation"]), default=float("nan"))
    return f"peak inflation {peak:.1f} kPa measured (cap {cap:.0f} kPa)"


if __name__ == "__main__":
    raise SystemExit(main())
