"""The README's main command: the sheet task end to end, its timeline and its chart.

It runs the demo's own command with the sheet scene and the shipped alpha 4.5 profile, their
times shortened (the suckers reach the sheet after 0.5 s, shorter arm motions) through the
demo's --scene and --profile: the same nodes, wrap pressure and chart in a third of the time.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
from helpers import checkout_env
from rosbags.highlevel import AnyReader
from task_graph import fast_profile, scene_file
from urdf_helpers import moving_joints, robot

from octogripper_ros.description import joint_names

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def test_demo_runs_the_sheet_task_records_it_and_draws_the_chart(tmp_path: Path) -> None:
    out, bag = tmp_path / "sheet.png", tmp_path / "sheet.mcap"
    scene = scene_file(tmp_path, "sheet", contact_delay_s=0.5)
    demo = ["--scene", scene, "--profile", fast_profile(tmp_path), "--out", str(out)]
    demo += ["--record", str(bag)]
    result = subprocess.run(
        [sys.executable, "-m", "octogripper_ros.nodes.demo", *demo],
        env=checkout_env(),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    timeline = result.stdout[result.stdout.index("phase timeline") :]
    order = [line.split()[-1] for line in timeline.splitlines()[1:] if " - " in line]
    assert order[order.index("attach") : order.index("transport") + 1] == [
        "attach",
        "lift",
        "wrap",
        "transport",
    ]
    assert order[-1] == "idle"
    found = re.search(r"peak inflation ([\d.]+) kPa", result.stdout)
    assert found is not None, result.stdout
    peak = float(found.group(1))
    assert 240.0 <= peak <= 250.0  # it wrapped at 250 kPa and never passed the envelope
    assert out.read_bytes()[:4] == b"\x89PNG"
    check_recording(bag, order)


def check_recording(bag: Path, phases: list[str]) -> None:
    """The recording, through the independent rosbags reader: every topic of the run, the
    phases the demo printed, and joint_states as the URDF and the pressures say."""
    with AnyReader([bag]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        types = {c.topic: c.msgtype for c in reader.connections}
        messages: dict[str, list] = {topic: [] for topic in counts}
        for connection, _t, raw in reader.messages():
            messages[connection.topic].append(reader.deserialize(raw, connection.msgtype))
    assert types == {
        "/inflation_pressure": "sensor_msgs/msg/FluidPressure",
        "/vacuum_pressure": "sensor_msgs/msg/FluidPressure",
        "/inflation_setpoint": "std_msgs/msg/Float64",
        "/joint_states": "sensor_msgs/msg/JointState",
        "/task_phase": "std_msgs/msg/String",
        "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
        "/driver_state": "diagnostic_msgs/msg/DiagnosticStatus",
        "/arm_shape": "visualization_msgs/msg/Marker",
        "/robot_description": "std_msgs/msg/String",
    }
    assert all(counts.values()), counts
    (description,) = messages["/robot_description"]
    assert "octogripper_joint" in description.data and "<robot" in description.data
    recorded = [m.data for m in messages["/task_phase"]]
    assert [p for i, p in enumerate(recorded) if i == 0 or recorded[i - 1] != p] == phases
    stamp = lambda m: m.header.stamp.sec * 10**9 + m.header.stamp.nanosec  # noqa: E731
    pressures = {stamp(m): m for m in messages["/inflation_pressure"]}
    limits = moving_joints(robot())
    joints = messages["/joint_states"]
    seconds = (stamp(joints[-1]) - stamp(joints[0])) * 1e-9
    assert len(joints) / seconds >= 10.0
    wrap_seen, matched = 0.0, 0
    for m in joints:
        assert list(m.name) == list(limits) == joint_names()
        assert m.header.frame_id == "octogripper"
        for name, value in zip(m.name, m.position, strict=True):
            assert limits[name][0] <= value <= limits[name][1], (name, value)
        wrap_seen = max(wrap_seen, m.position[0])
        # Stamped like the pressure it comes from. The pressures are best-effort (sensor-data
        # QoS): on a loaded machine DDS drops some before the recorder sees them.
        inflation = pressures.get(stamp(m))
        if inflation is not None:
            matched += 1
            gauge_kpa = (inflation.fluid_pressure - 101325.0) / 1000.0
            assert m.position[0] == pytest.approx(min(max(gauge_kpa / 250.0, 0.0), 1.0))
    assert matched >= 0.25 * len(joints), (matched, len(joints))
    assert wrap_seen > 0.95  # the arm curled: octogripper_joint reached its wrap
