"""The contact detector's evidence: learning windows and debounce runs. No ROS."""

from __future__ import annotations

import math

# Spans of time are compared to the microsecond: a board stamps its samples in whole ms, a host
# in float seconds, where k/1000 - (k-1)/1000 often rounds just below 0.001. Both then make the
# same decision at a limit (firmware/src/core/contact.c compares whole ms the same way).
TIME_SLACK_S = 1e-6


def at_least(span_s: float, limit_s: float) -> bool:
    """`span_s` has reached `limit_s`, to the microsecond."""
    return span_s >= limit_s - TIME_SLACK_S


def longer_than(span_s: float, limit_s: float) -> bool:
    """`span_s` exceeds `limit_s` by more than a microsecond."""
    return span_s > limit_s + TIME_SLACK_S


class FitWindow:
    """Running sums for a straight-line fit of level against time; O(1) per sample."""

    __slots__ = ("n", "st", "stt", "stv", "sv", "svv", "t0", "t_last")

    def __init__(self, t0: float) -> None:
        self.t0 = t0  # times are kept relative to t0 for numerical sanity
        self.n = 0
        self.st = self.stt = self.sv = self.svv = self.stv = 0.0
        self.t_last = t0

    def add(self, t: float, v: float) -> None:
        x = t - self.t0
        self.n += 1
        self.st += x
        self.stt += x * x
        self.sv += v
        self.svv += v * v
        self.stv += x * v
        self.t_last = t

    @property
    def mean(self) -> float:
        return self.sv / self.n

    @property
    def t_mid(self) -> float:
        return self.t0 + self.st / self.n

    def residual_sigma(self) -> float:
        """Scatter about the fitted line (so a residual pull-down slope is not taken as noise)."""
        n = self.n
        if n < 3:
            return 0.0
        ctt = self.stt - self.st * self.st / n
        cvv = self.svv - self.sv * self.sv / n
        ctv = self.stv - self.st * self.sv / n
        ssr = cvv - (ctv * ctv / ctt if ctt > 0 else 0.0)
        return math.sqrt(max(ssr, 0.0) / (n - 2))


class EvidenceRun:
    """The current run of consecutive samples meeting a decision's condition: the debounce."""

    def __init__(self) -> None:
        self._samples: list[tuple[float, float]] = []

    def clear(self) -> None:
        self._samples.clear()

    def extend(self, t: float, v: float, condition: bool, samples: int, span_s: float) -> bool:
        """Add (t, v) if it meets `condition`, else start over; True once the run holds at least
        `samples` samples over at least `span_s` seconds."""
        if not condition:
            self._samples.clear()
            return False
        self._samples.append((t, v))
        return len(self._samples) >= samples and at_least(t - self._samples[0][0], span_s)

    @property
    def count(self) -> int:
        return len(self._samples)

    @property
    def onset_t(self) -> float:
        """Time of the run's first sample."""
        return self._samples[0][0]

    @property
    def mean_kpa(self) -> float:
        return sum(v for _, v in self._samples) / len(self._samples)
