"""Pressure/phase timeline chart: both lines against time, the task's phases shaded."""

from __future__ import annotations

import math
import statistics
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import pairwise
from pathlib import Path

MIN_GAP_S = 0.25  # samples further apart than this (and 10 intervals) are not joined

PHASE_COLOURS = {
    "idle": "#ffffff",
    "attach": "#dbe9f6",
    "lift": "#fde2c8",
    "wrap": "#f9d0d0",
    "transport": "#dcefd6",
    "deliver": "#efe0f5",
    "release": "#eeeeee",
    "hold": "#fff4c2",
    "fault": "#ffb3b3",
}


@dataclass(frozen=True)
class PhaseSpan:
    phase: str
    start: float
    end: float


def broken_at_gaps(data: Sequence[tuple[float, float]]) -> tuple[list[float], list[float]]:
    """(t, kPa) as two lists, with a NaN wherever the stream went quiet (a lost link, a stopped
    driver), so the chart breaks the line there instead of drawing a ramp nobody measured."""
    t = [x for x, _ in data]
    kpa = [y for _, y in data]
    if len(t) < 3:
        return t, kpa
    gap = max(MIN_GAP_S, 10 * statistics.median(b - a for a, b in pairwise(t)))
    out_t, out_kpa = [t[0]], [kpa[0]]
    for i in range(1, len(t)):
        if t[i] - t[i - 1] > gap:
            out_t.append((t[i] + t[i - 1]) / 2)
            out_kpa.append(math.nan)
        out_t.append(t[i])
        out_kpa.append(kpa[i])
    return out_t, out_kpa


def plot_timeline(
    samples: dict[str, list[tuple[float, float]]],
    spans: list[PhaseSpan],
    out: Path,
    title: str = "",
) -> Path:
    """samples: line -> [(t s, kPa gauge)]; writes a PNG and returns its path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(10, 5.5))
    units = {"inflation": "inflation (kPa)", "vacuum": "vacuum (kPa)"}
    for ax, line in zip(axes, ("inflation", "vacuum"), strict=True):
        for span in spans:
            ax.axvspan(span.start, span.end, color=PHASE_COLOURS.get(span.phase, "#f0f0f0"), lw=0)
        data = samples.get(line, [])
        if data:
            t, kpa = broken_at_gaps(data)
            ax.plot(t, kpa, lw=1.2, color="#b03030" if line == "inflation" else "#2050a0")
        ax.set_ylabel(units[line])
        ax.grid(alpha=0.3)
    for span in spans:
        if span.phase != "idle" and span.end - span.start > 0.05:
            axes[0].text(
                (span.start + span.end) / 2,
                1.02,
                span.phase,
                ha="center",
                va="bottom",
                fontsize=8,
                transform=axes[0].get_xaxis_transform(),
            )
    axes[1].set_xlabel("time (s)")
    fig.suptitle(f"pressures and task phases{': ' + title if title else ''}", y=0.99)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
