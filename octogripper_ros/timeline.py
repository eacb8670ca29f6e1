"""Pressure/phase timeline chart: both lines against time, the task's phases shaded."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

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
            t, kpa = zip(*data, strict=True)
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
