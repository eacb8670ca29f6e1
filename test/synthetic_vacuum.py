"""Synthetic vacuum-line signals for tests and benchmarks of the contact detector.

The line follows a piecewise first-order response: 0 kPa with vacuum off, a pull-down to the
open-sucker level after vacuum-on, a fast fall to the sealed level when the suckers attach, a fast
rise back when the object slips off. Gaussian noise, a constant sensor offset and a slow leak
drift are added. The true change times are returned with the samples so latency can be measured.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Step:
    """From time `t` the line approaches `target_kpa` with time constant `tau_s`."""

    t: float
    target_kpa: float
    tau_s: float


def first_order_levels(t: np.ndarray, steps: Sequence[Step], start_kpa: float = 0.0) -> np.ndarray:
    """Noise-free level at times `t` (sorted) for a sequence of target steps (sorted by time)."""
    level = np.full(t.shape, start_kpa, dtype=float)
    x0 = start_kpa
    for i, s in enumerate(steps):
        end = steps[i + 1].t if i + 1 < len(steps) else np.inf
        seg = (t >= s.t) & (t < end)
        decay = np.exp(-(t[seg] - s.t) / s.tau_s) if s.tau_s > 0 else np.zeros(seg.sum())
        level[seg] = s.target_kpa + (x0 - s.target_kpa) * decay
        # Level at the next step time, where the next segment starts from.
        if np.isfinite(end):
            x0 = s.target_kpa + (x0 - s.target_kpa) * (
                np.exp(-(end - s.t) / s.tau_s) if s.tau_s > 0 else 0.0
            )
    return level


@dataclass(frozen=True)
class Trace:
    t: np.ndarray  # s
    kpa: np.ndarray  # gauge, as the sensor reports it
    vacuum_on_t: float | None
    seal_t: float | None  # true seal onset
    lost_t: float | None  # true detach onset


def vacuum_trace(
    rate_hz: float = 100.0,
    *,
    end_t: float = 6.0,
    t0: float = 0.0,
    vacuum_on_t: float | None = 2.0,
    seal_t: float | None = 4.0,
    lost_t: float | None = None,
    open_kpa: float = -60.0,
    sealed_kpa: float = -80.0,
    tau_pull_s: float = 0.3,
    tau_seal_s: float = 0.01,
    noise_kpa: float = 0.3,
    offset_kpa: float = 0.0,
    drift_kpa_s: float = 0.0,
    seed: int = 0,
) -> Trace:
    """One attach (and optional slip) on a line sampled at `rate_hz` from `t0` to `end_t`.

    `tau_seal_s` is the first-order time constant of both seal and detach transitions (the
    hardware moves within 10..50 ms, i.e. tau of a few ms up to ~15 ms). Drift starts at vacuum-on.
    """
    rng = np.random.default_rng(seed)
    n = round((end_t - t0) * rate_hz)
    t = t0 + np.arange(n) / rate_hz
    steps: list[Step] = []
    if vacuum_on_t is not None:
        steps.append(Step(vacuum_on_t, open_kpa, tau_pull_s))
        if seal_t is not None:
            steps.append(Step(seal_t, sealed_kpa, tau_seal_s))
            if lost_t is not None:
                steps.append(Step(lost_t, open_kpa, tau_seal_s))
    level = first_order_levels(t, steps)
    if vacuum_on_t is not None and drift_kpa_s:
        level += np.where(t >= vacuum_on_t, (t - vacuum_on_t) * drift_kpa_s, 0.0)
    kpa = level + offset_kpa + rng.normal(0.0, noise_kpa, size=n)
    return Trace(t, kpa, vacuum_on_t, seal_t if vacuum_on_t is not None else None, lost_t)


def noise_trace(
    rate_hz: float,
    n: int,
    *,
    level_kpa: float = -60.0,
    noise_kpa: float = 0.3,
    t0: float = 0.0,
    seed: int = 0,
) -> tuple[np.ndarray, np.ndarray]:
    """A settled open line: constant level plus noise, `n` samples (for false-alarm runs)."""
    rng = np.random.default_rng(seed)
    t = t0 + np.arange(n) / rate_hz
    return t, level_kpa + rng.normal(0.0, noise_kpa, size=n)
