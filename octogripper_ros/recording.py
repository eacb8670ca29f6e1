"""Recording a run as a ROS 2 bag in MCAP (no ROS, no rosbag2): what and how.

A recording is one `.mcap` file laid out as `ros2 bag record -s mcap` lays out its own: profile
"ros2", one schema per message type in the "ros2msg" encoding (the type's .msg text followed by
every type it uses, the way rosbag2 concatenates them), one channel per topic with message
encoding "cdr" and its `offered_qos_profiles`, the messages' CDR bytes exactly as DDS delivered
them (log time = when they arrived, publish time = when they were sent). `ros2 bag info`,
`ros2 bag play`, Foxglove and the rosbags library open it; octogripper_ros.plot draws it.
"""

from __future__ import annotations

import importlib.util
import os
import re
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import IO

from mcap.writer import CompressionType, Writer

PRIMITIVES = {
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32",
    "uint32", "int64", "uint64", "string", "wstring",
}  # fmt: skip
# A field line's type (rosbag2's own rule): the first word of a line, less any array suffix.
_FIELD_TYPE = re.compile(r"(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+")
_DELIMITER = "=" * 80


class RecordingError(RuntimeError):
    """A recording cannot be made: a message definition is missing, the file cannot be written."""


@dataclass(frozen=True)
class Qos:
    """The QoS a topic's publishers offer, as rosbag2 stores it (so `ros2 bag play` offers the
    same: a latched topic is replayed latched)."""

    reliable: bool = True
    transient_local: bool = False
    depth: int = 10

    def rosbag2_yaml(self) -> str:
        zero = "{sec: 0, nsec: 0}"
        return (
            f"- history: 1\n  depth: {self.depth}\n"
            f"  reliability: {1 if self.reliable else 2}\n"
            f"  durability: {1 if self.transient_local else 2}\n"
            f"  deadline: {zero}\n  lifespan: {zero}\n  liveliness: 1\n"
            f"  liveliness_lease_duration: {zero}\n  avoid_ros_namespace_conventions: false\n"
        )


SENSOR_DATA = Qos(reliable=False, depth=5)
LATCHED = Qos(transient_local=True, depth=1)


@dataclass(frozen=True)
class Topic:
    """A recorded topic: its name (relative ones resolve in the gripper's namespace), its
    type as `pkg/msg/Type`, and the QoS to subscribe and record it with."""

    name: str
    type_name: str
    qos: Qos = Qos()


# Everything a run of one gripper says: both pressures, the setpoint, its joints, the task's
# phase, the driver's state and faults, the arm's shape, and the URDF when one is published.
GRIPPER_TOPICS = (
    Topic("inflation_pressure", "sensor_msgs/msg/FluidPressure", SENSOR_DATA),
    Topic("vacuum_pressure", "sensor_msgs/msg/FluidPressure", SENSOR_DATA),
    Topic("inflation_setpoint", "std_msgs/msg/Float64"),
    Topic("joint_states", "sensor_msgs/msg/JointState"),
    Topic("task_phase", "std_msgs/msg/String", LATCHED),
    Topic("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray"),
    Topic("driver_state", "diagnostic_msgs/msg/DiagnosticStatus", LATCHED),
    Topic("arm_shape", "visualization_msgs/msg/Marker", Qos(depth=1)),
    Topic("robot_description", "std_msgs/msg/String", LATCHED),  # the URDF, for Foxglove's 3D
)


def _split(type_name: str, context: str = "") -> tuple[str, str]:
    parts = type_name.split("/")
    if len(parts) == 1 and context:
        return context, parts[0]
    if len(parts) in (2, 3) and all(parts) and (len(parts) == 2 or parts[1] == "msg"):
        return parts[0], parts[-1]
    raise RecordingError(f"not a message type name: {type_name!r} (expected pkg/msg/Type)")


def share_dirs(package: str) -> list[Path]:
    """Where a message package's share/<package> may be: under every AMENT_PREFIX_PATH entry,
    and beside its Python module (<prefix>/lib/pythonX.Y/site-packages/<package>), which finds
    the wheels' share directory in a venv."""
    dirs = [Path(p, "share", package) for p in os.environ.get("AMENT_PREFIX_PATH", "").split(":")]
    spec = importlib.util.find_spec(package)
    if spec is not None and spec.origin is not None:
        dirs.append(Path(spec.origin).resolve().parents[4] / "share" / package)
    return [d for d in dirs if d.is_dir()]


def _msg_text(package: str, name: str) -> str:
    for share in share_dirs(package):
        path = share / "msg" / f"{name}.msg"
        if path.is_file():
            return path.read_text(encoding="utf-8")
    raise RecordingError(
        f"no definition of {package}/msg/{name}: {package}/msg/{name}.msg is in no share "
        "directory (is the package installed and its setup sourced?)"
    )


def message_definition(type_name: str) -> str:
    """The type's full ros2msg definition: its .msg text, then each type it uses (depth
    first, each once) after a line of 80 '=' and 'MSG: pkg/Type', as rosbag2 writes it."""
    seen: set[tuple[str, str]] = set()

    def text_of(package: str, name: str, depth: int) -> str:
        if depth > 50:
            raise RecordingError(f"{type_name}: definitions nest deeper than 50")
        text = _msg_text(package, name)
        out = text
        types = set(_FIELD_TYPE.findall(text)) - PRIMITIVES
        used = sorted({_split(t, package) for t in types})
        for dep in used:
            if dep not in seen:
                seen.add(dep)
                out += f"\n{_DELIMITER}\nMSG: {dep[0]}/{dep[1]}\n" + text_of(*dep, depth + 1)
        return out

    return text_of(*_split(type_name), 0)


class McapBag:
    """A recording being written: `add(topic)` once per topic, then `write` from any thread,
    then `close` (the summary ros2 bag info reads is written then; a file never closed still
    opens in readers that scan, but without counts)."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._file: IO[bytes] = self.path.open("wb")
        except OSError as exc:
            raise RecordingError(f"cannot write the recording {self.path}: {exc}") from None
        self._writer = Writer(self._file, compression=CompressionType.ZSTD)
        self._writer.start(profile="ros2", library="octogripper_ros")
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._sequence: dict[int, int] = {}
        self._lock = threading.Lock()
        self.count = 0
        self.closed = False

    def add(self, topic: str, type_name: str, qos: Qos) -> None:
        """A channel for a fully qualified topic name (its schema written once per type)."""
        with self._lock:
            if topic in self._channels:
                return
            if type_name not in self._schemas:
                data = message_definition(type_name).encode()
                self._schemas[type_name] = self._writer.register_schema(type_name, "ros2msg", data)
            metadata = {"offered_qos_profiles": qos.rosbag2_yaml()}
            channel = self._writer.register_channel(
                topic, "cdr", self._schemas[type_name], metadata
            )
            self._channels[topic] = channel
            self._sequence[channel] = 0

    def write(self, topic: str, cdr: bytes, log_time_ns: int, publish_time_ns: int) -> None:
        with self._lock:
            if self.closed:
                return  # a message that arrives while the recording is closed
            channel = self._channels[topic]
            self._sequence[channel] += 1
            self._writer.add_message(
                channel, log_time_ns, cdr, publish_time_ns, self._sequence[channel]
            )
            self.count += 1

    def close(self) -> None:
        with self._lock:
            if self.closed:
                return
            self.closed = True
            self._writer.finish()  # type: ignore[no-untyped-call]
            self._file.close()
