"""octogripper-plot on recordings it did not write: folders as `ros2 bag record -s mcap` makes
them (written here by the independent rosbags library), with topics missing, several grippers,
or no MCAP at all; and McapBag's own files read back by rosbags."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from octogripper_ros import plot
from octogripper_ros.recording import GRIPPER_TOPICS, McapBag, RecordingError, message_definition
from octogripper_ros.timeline import broken_at_gaps

STORE = get_typestore(Stores.ROS2_JAZZY)
FluidPressure = STORE.types["sensor_msgs/msg/FluidPressure"]
Header = STORE.types["std_msgs/msg/Header"]
Time = STORE.types["builtin_interfaces/msg/Time"]
String = STORE.types["std_msgs/msg/String"]
T0 = 1_700_000_000 * 10**9


def cdr(message: object) -> bytes:
    return bytes(STORE.serialize_cdr(message, message.__msgtype__))  # type: ignore[attr-defined]


def pressure(t_ns: int, kpa: float) -> object:
    stamp = Time(sec=t_ns // 10**9, nanosec=t_ns % 10**9)
    return FluidPressure(
        header=Header(stamp=stamp, frame_id="octogripper"),
        fluid_pressure=101325.0 + kpa * 1000.0,
        variance=0.0,
    )


def ros2_bag(path: Path, namespaces: tuple[str, ...] = ("",), phases: bool = True) -> Path:
    """A bag folder (metadata.yaml + .mcap) as `ros2 bag record -s mcap` writes one."""
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as bag:
        for ns in namespaces:
            lines = {
                line: bag.add_connection(f"{ns}/{line}_pressure", FluidPressure.__msgtype__,
                                         typestore=STORE)
                for line in ("inflation", "vacuum")
            }  # fmt: skip
            phase = bag.add_connection(f"{ns}/task_phase", String.__msgtype__, typestore=STORE)
            for i in range(100):  # 1 s at 100 Hz: inflation ramps to 250 kPa
                t = T0 + i * 10_000_000
                for line, kpa in (("inflation", 2.5 * i), ("vacuum", -0.8 * i)):
                    data = STORE.serialize_cdr(pressure(t, kpa), FluidPressure.__msgtype__)
                    bag.write(lines[line], t, data)
                if phases and i in (0, 50):
                    text = String(data="attach" if i == 0 else "wrap")
                    bag.write(phase, t, STORE.serialize_cdr(text, String.__msgtype__))
    return path


def test_a_ros2_bag_folder_is_plotted(tmp_path: Path) -> None:
    bag = ros2_bag(tmp_path / "run")
    timeline = plot.load(bag)
    assert [(s.phase, round(s.start, 2), round(s.end, 2)) for s in timeline.spans] == [
        ("attach", 0.0, 0.5),
        ("wrap", 0.5, 0.99),
    ]
    assert len(timeline.samples["inflation"]) == 100
    assert timeline.samples["inflation"][-1] == pytest.approx((0.99, 247.5))
    assert plot.main([str(bag), "-o", str(tmp_path / "run.png")]) == 0
    assert (tmp_path / "run.png").read_bytes()[:4] == b"\x89PNG"


def test_without_task_phase_it_plots_and_says_so(tmp_path: Path, capsys) -> None:
    bag = ros2_bag(tmp_path / "run", phases=False)
    assert plot.main([str(bag), "-o", str(tmp_path / "x.png")]) == 0
    assert "no message on /task_phase: the chart shows no phases" in capsys.readouterr().err
    only = tmp_path / "pressures.mcap"
    mine = McapBag(only)
    mine.add("/inflation_pressure", "sensor_msgs/msg/FluidPressure", GRIPPER_TOPICS[0].qos)
    mine.add("/vacuum_pressure", "sensor_msgs/msg/FluidPressure", GRIPPER_TOPICS[0].qos)
    mine.write("/inflation_pressure", cdr(pressure(T0, 1.0)), T0, T0)
    mine.close()
    assert plot.main([str(only), "-o", str(tmp_path / "y.png")]) == 0
    assert "no /task_phase recorded: the chart shows no phases" in capsys.readouterr().err


def test_two_grippers_need_a_namespace(tmp_path: Path, capsys) -> None:
    bag = ros2_bag(tmp_path / "run", namespaces=("/left", "/right"))
    assert plot.main([str(bag)]) == 2
    assert "2 grippers (/left, /right): pick one with --namespace" in capsys.readouterr().err
    assert plot.main([str(bag), "--namespace", "right", "-o", str(tmp_path / "r.png")]) == 0


@pytest.mark.parametrize(
    "make, says",
    [
        (lambda p: p.write_bytes(b"not mcap at all"), "not a readable MCAP recording"),
        (lambda p: p.mkdir(), "a folder with no .mcap file"),
        (lambda p: None, "no such file or folder"),
    ],
)
def test_what_is_not_a_recording_is_refused_in_one_line(tmp_path: Path, capsys, make, says) -> None:
    path = tmp_path / "thing.mcap"
    make(path)
    assert plot.main([str(path)]) == 2
    err = capsys.readouterr().err
    assert says in err and err.count("\n") == 1


def test_a_recording_without_pressures_names_what_it_has(tmp_path: Path, capsys) -> None:
    path = tmp_path / "only_phase.mcap"
    bag = McapBag(path)
    bag.add("/task_phase", "std_msgs/msg/String", GRIPPER_TOPICS[4].qos)
    bag.write("/task_phase", cdr(String(data="idle")), T0, T0)
    bag.close()
    assert plot.main([str(path)]) == 2
    err = capsys.readouterr().err
    assert "no /inflation_pressure and no /vacuum_pressure recorded" in err
    assert "/task_phase (std_msgs/msg/String)" in err


def test_mcap_bag_files_open_in_rosbags_with_their_qos_and_definitions(tmp_path: Path) -> None:
    path = tmp_path / "ours.mcap"
    bag = McapBag(path)
    for topic in GRIPPER_TOPICS:
        name = topic.name if topic.name.startswith("/") else f"/{topic.name}"
        bag.add(name, topic.type_name, topic.qos)
    bag.write("/inflation_pressure", cdr(pressure(T0, 12.5)), T0 + 5, T0)
    bag.close()
    with AnyReader([path]) as reader:
        connections = {c.topic: c for c in reader.connections}
        assert {c.msgtype for c in connections.values()} == {t.type_name for t in GRIPPER_TOPICS}
        (item,) = list(reader.messages())
        msg: Any = reader.deserialize(item[2], item[0].msgtype)
    assert msg.fluid_pressure == 101325.0 + 12500.0 and item[1] == T0 + 5
    ext: Any = connections["/task_phase"].ext
    task_phase = ext.offered_qos_profiles
    assert len(task_phase) == 1 and task_phase[0].durability.name == "TRANSIENT_LOCAL"


def test_a_message_definition_carries_every_type_it_uses() -> None:
    text = message_definition("visualization_msgs/msg/Marker")
    nested = [line[5:] for line in text.splitlines() if line.startswith("MSG: ")]
    assert len(nested) == len(set(nested))
    assert {"std_msgs/Header", "geometry_msgs/Pose", "builtin_interfaces/Time"} <= set(nested)
    with pytest.raises(RecordingError, match="no definition of nopkg/msg/Nope"):
        message_definition("nopkg/msg/Nope")
    with pytest.raises(RecordingError, match="not a message type name"):
        message_definition("just-a-name/x/y/z")


def test_mcap_bag_files_have_what_rosbag2s_mcap_reader_reads(tmp_path: Path) -> None:
    """rosbag2_storage_mcap (ros2 bag info, ros2 bag play) reads a file's summary: the
    Statistics record (counts, start, duration), each channel's schema by name, and
    `offered_qos_profiles`; the header says profile ros2."""
    from mcap.reader import make_reader

    path = tmp_path / "ours.mcap"
    bag = McapBag(path)
    bag.add("/inflation_pressure", "sensor_msgs/msg/FluidPressure", GRIPPER_TOPICS[0].qos)
    for i in range(3):
        bag.write("/inflation_pressure", cdr(pressure(T0 + i, 1.0)), T0 + i * 10, T0 + i)
    bag.close()
    with path.open("rb") as stream:
        reader = make_reader(stream)
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
    assert summary is not None and summary.statistics is not None
    stats = summary.statistics
    assert (stats.message_count, stats.message_start_time, stats.message_end_time) == (
        3,
        T0,
        T0 + 20,
    )
    (channel,) = summary.channels.values()
    schema = summary.schemas[channel.schema_id]
    assert (schema.name, schema.encoding, channel.message_encoding) == (
        "sensor_msgs/msg/FluidPressure",
        "ros2msg",
        "cdr",
    )
    assert stats.channel_message_counts[channel.id] == 3
    assert "reliability: 2" in channel.metadata["offered_qos_profiles"]  # best effort


def test_the_chart_breaks_the_line_where_the_stream_went_quiet() -> None:
    # 100 Hz, then 11 s without a reading (a lost link), then 100 Hz again.
    data = [(i / 100, 250.0) for i in range(100)] + [(12.0 + i / 100, 0.0) for i in range(100)]
    t, kpa = broken_at_gaps(data)
    gaps = [i for i, v in enumerate(kpa) if math.isnan(v)]
    assert len(gaps) == 1 and t[gaps[0] - 1] == 0.99 and t[gaps[0] + 1] == 12.0
    assert [v for v in kpa if not math.isnan(v)] == [v for _, v in data]
    # A slow but steady stream is never broken.
    steady = [(i * 0.5, 1.0) for i in range(20)]
    assert broken_at_gaps(steady) == ([x for x, _ in steady], [y for _, y in steady])
