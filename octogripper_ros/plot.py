"""octogripper-plot: the pressure/phase timeline of any recording of a gripper.

    octogripper-plot RECORDING [-o FILE.png] [--namespace /left]

RECORDING is an MCAP file (make demo's, a launch file's record:=PATH) or the folder
`ros2 bag record -s mcap` writes. It reads <ns>/inflation_pressure and <ns>/vacuum_pressure
(sensor_msgs/FluidPressure, plotted at their stamps, in kPa gauge against the driver's default
ambient_pressure_pa) and <ns>/task_phase (std_msgs/String, shaded at arrival); t = 0 is
the recording's first message. A recording without the pressures is refused with the topics it
has; one without task_phase is drawn without phases, and says so. No ROS is needed.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from .timeline import PhaseSpan, plot_timeline

AMBIENT_PA = 101325.0  # the driver's default ambient_pressure_pa
LINES = ("inflation", "vacuum")


class PlotError(RuntimeError):
    """The recording cannot be plotted; the message says why."""


@dataclass
class Timeline:
    namespace: str
    samples: dict[str, list[tuple[float, float]]] = field(default_factory=dict)
    spans: list[PhaseSpan] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def mcap_files(recording: Path) -> list[Path]:
    """The MCAP file, or the .mcap files of a bag folder, in order."""
    if recording.is_dir():
        files = sorted(recording.glob("*.mcap"))
        if not files:
            found = ", ".join(sorted(p.name for p in recording.iterdir())) or "nothing"
            raise PlotError(
                f"{recording}: a folder with no .mcap file (it holds {found}); record with "
                "`ros2 bag record -s mcap`"
            )
        return files
    if not recording.is_file():
        raise PlotError(f"{recording}: no such file or folder")
    return [recording]


def _messages(files: list[Path], topics: set[str]) -> Iterator[tuple[str, int, Any]]:
    for path in files:
        try:
            with path.open("rb") as stream:
                reader = make_reader(stream, decoder_factories=[DecoderFactory()])
                for _s, channel, message, decoded in reader.iter_decoded_messages(
                    topics=sorted(topics)
                ):
                    yield channel.topic, message.log_time, decoded
        except (McapError, ValueError, EOFError) as exc:
            raise PlotError(f"{path}: not a readable MCAP recording ({exc})") from None


def topics_of(files: list[Path]) -> dict[str, str]:
    """topic -> type of every channel in the recording."""
    found: dict[str, str] = {}
    for path in files:
        try:
            with path.open("rb") as stream:
                summary = make_reader(stream).get_summary()
        except (McapError, ValueError, EOFError) as exc:
            raise PlotError(f"{path}: not a readable MCAP recording ({exc})") from None
        if summary is None:
            raise PlotError(f"{path}: the recording has no summary (was it closed?)")
        for channel in summary.channels.values():
            schema = summary.schemas.get(channel.schema_id)
            found[channel.topic] = schema.name if schema is not None else "?"
    return found


def _namespace(found: dict[str, str], wanted: str | None) -> str:
    spaces = sorted(
        {t.rsplit("/", 1)[0] for t in found if t.endswith("/inflation_pressure")}
        | {t.rsplit("/", 1)[0] for t in found if t.endswith("/vacuum_pressure")}
    )
    if wanted is not None:
        return "/" + wanted.strip("/") if wanted.strip("/") else ""
    if len(spaces) > 1:
        raise PlotError(
            f"the recording holds {len(spaces)} grippers ({', '.join(s or '/' for s in spaces)}): "
            "pick one with --namespace"
        )
    return spaces[0] if spaces else ""


def load(recording: Path, namespace: str | None = None) -> Timeline:
    files = mcap_files(recording)
    found = topics_of(files)
    ns = _namespace(found, namespace)
    names = {line: f"{ns}/{line}_pressure" for line in LINES}
    missing = [name for name in names.values() if name not in found]
    if missing:
        have = "\n  ".join(f"{t} ({found[t]})" for t in sorted(found)) or "no topics at all"
        raise PlotError(
            f"{recording}: no {' and no '.join(missing)} recorded, nothing to plot. "
            f"It has:\n  {have}"
        )
    phase_topic = f"{ns}/task_phase"
    timeline = Timeline(ns or "/", {line: [] for line in LINES})
    if phase_topic not in found:
        timeline.notes.append(f"no {phase_topic} recorded: the chart shows no phases")
    by_topic = {name: line for line, name in names.items()}
    raw: list[tuple[str, int, Any]] = list(_messages(files, {*names.values(), phase_topic}))
    if not raw:
        raise PlotError(f"{recording}: the pressure topics are there but hold no message")
    t0 = min(log for _t, log, _m in raw)
    t_end = max(log for _t, log, _m in raw)
    phases: list[tuple[float, str]] = []
    for topic, log_time, msg in sorted(raw, key=lambda r: r[1]):
        if topic == phase_topic:
            if not phases or phases[-1][1] != msg.data:
                phases.append(((log_time - t0) * 1e-9, msg.data))
            continue
        stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        kpa = (msg.fluid_pressure - AMBIENT_PA) / 1000.0
        timeline.samples[by_topic[topic]].append(((stamp - t0) * 1e-9, kpa))
    if phase_topic in found and not phases:
        timeline.notes.append(f"no message on {phase_topic}: the chart shows no phases")
    ends = [t for t, _p in phases[1:]] + [(t_end - t0) * 1e-9] if phases else []
    timeline.spans = [PhaseSpan(p, t, end) for (t, p), end in zip(phases, ends, strict=True)]
    for samples in timeline.samples.values():
        samples.sort()
    return timeline


def default_output(recording: Path) -> Path:
    return (
        recording.with_suffix(".png")
        if recording.is_file()
        else recording.parent / (recording.name + ".png")
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="octogripper-plot", description=__doc__.split("\n")[0])
    parser.add_argument("recording", type=Path, help="an .mcap file or a ros2 bag folder")
    parser.add_argument("-o", "--out", type=Path, help="the PNG to write (default: beside it)")
    parser.add_argument("--namespace", help="the gripper's namespace, if it holds several")
    args = parser.parse_args(argv)
    try:
        timeline = load(args.recording, args.namespace)
    except PlotError as exc:
        print(f"octogripper-plot: {exc}", file=sys.stderr)
        return 2
    for note in timeline.notes:
        print(f"octogripper-plot: {note}", file=sys.stderr)
    out = args.out or default_output(args.recording)
    counts = ", ".join(f"{len(v)} {k}" for k, v in timeline.samples.items())
    plot_timeline(timeline.samples, timeline.spans, out, title=f"{args.recording.name}")
    print(f"{counts} samples, {len(timeline.spans)} phases -> {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
