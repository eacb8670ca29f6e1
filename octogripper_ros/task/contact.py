"""Contact detector: vacuum-line pressure in, `sealed` / `lost` events out. No ROS.

How it decides (all numbers in `ContactConfig`):

1. learning: after `start(t)` (vacuum switched on) the line pulls down. The signal is cut into
   windows of `settle_window_s`; when the mean changes across the last three windows at less
   than `settle_slope_kpa_s` (the slope term), and from each window to the next at less than
   twice that (a line that turned, vented and pulled down again, is not settled), the
   open-sucker level is taken as the last window's mean and the noise as the residual scatter
   about straight-line fits; a `ready` event says so.
   If the level falls clearly below `direct_seal_kpa` while learning, or settles below it, the
   suckers sealed during pull-down (or were on the surface at vacuum-on): `sealed` at once.
2. open: baseline tracks slow leak drift (first-order, `baseline_tau_s`), the noise estimate is
   refined (`noise_tau_s`). Seal when the level is
   at least `seal_drop_kpa` (or `noise_k` noise sigmas, if larger) below the baseline for at
   least `seal_debounce_samples` samples AND `seal_debounce_s` seconds.
3. sealed: lost when, for `lost_debounce_*`, the level is back within `lost_drop_kpa` of the open
   level (-> open), or has risen `lost_rise_kpa` (or `noise_k` sigmas) above the tracked sealed
   level (-> learning again: the line has not reached the known open level, so relearn it).
   Seal and lost thresholds are 2 kPa apart, so a level sitting at one of them cannot chatter.

Bad samples (NaN/inf, out of range, timestamps not increasing) are ignored and counted.
`ContactConfig` lives in `contact_config.py` and is re-exported here; the learning windows and
the debounce runs every decision goes through are `contact_evidence.py`.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

from octogripper_ros.task.contact_config import ContactConfig
from octogripper_ros.task.contact_evidence import EvidenceRun, FitWindow, at_least, longer_than

__all__ = [
    "ContactConfig",
    "ContactDetector",
    "ContactEvent",
    "ContactEventKind",
    "ContactRule",
    "ContactState",
    "DetectorStats",
]


class ContactState(StrEnum):
    OFF = "off"  # vacuum off, nothing to detect
    LEARNING = "learning"  # waiting for the pull-down to settle
    OPEN = "open"  # suckers open, baseline known
    SEALED = "sealed"  # attached


class ContactEventKind(StrEnum):
    READY = "ready"  # open-sucker level learned
    SEALED = "sealed"
    LOST = "lost"


class ContactRule(StrEnum):
    """Which of the detector's rules made a decision (one per path through it)."""

    SETTLED = "settled"  # ready: the pull-down settled
    LEARN_TIMEOUT = "learn_timeout"  # ready: not settled by learn_timeout_s, last window taken
    DROP = "drop"  # sealed: the level fell below the open level
    PULL_DOWN = "pull_down"  # sealed: clearly below the direct-seal level while learning
    VACUUM_ON = "vacuum_on"  # sealed: the pull-down settled below the direct-seal level
    BACK_OPEN = "back_open"  # lost: back at the open level (-> open)
    RISE = "rise"  # lost: risen above the sealed level, short of the open level (-> learning)


@dataclass(frozen=True)
class ContactEvent:
    """A decision of the detector and the evidence behind it."""

    kind: ContactEventKind
    t: float  # time of the decision (timestamp of the sample that completed the evidence)
    onset_t: float  # estimated time the change began
    baseline_kpa: float | None  # open-sucker level (None: sealed before it could be learned)
    level_kpa: float  # mean level over the evidence samples
    delta_kpa: float  # level - reference (open level, or sealed level for a rise)
    samples: int  # samples in the evidence
    evidence: str  # for humans and logs
    rule: ContactRule | None = None  # None: an event made outside the detector (tests, plants)

    @property
    def latency_s(self) -> float:
        return self.t - self.onset_t


@dataclass
class DetectorStats:
    accepted: int = 0
    rejected_nonfinite: int = 0  # NaN/inf value or timestamp
    rejected_range: int = 0  # outside [min_valid_kpa, max_valid_kpa]
    rejected_time: int = 0  # timestamp not after the previous accepted one
    ignored_off: int = 0  # samples while the detector is off

    @property
    def rejected(self) -> int:
        return self.rejected_nonfinite + self.rejected_range + self.rejected_time


class ContactDetector:
    """Feed `update(t, kpa)` with every vacuum sample between `start(t)` and `stop()`."""

    HISTORY = 256  # recent samples kept for the onset estimate (contact.h: CONTACT_HISTORY)

    # Set by _reset() (and start()): the detector's whole state between start() and stop().
    _state: ContactState
    _t_start: float | None
    _last_t: float | None
    _baseline: float | None
    _noise: float | None
    _sealed_level: float
    _window: FitWindow | None
    _closed: deque[FitWindow]
    _run: EvidenceRun
    _history: deque[tuple[float, float]]

    def __init__(self, config: ContactConfig | None = None) -> None:
        self.config = config or ContactConfig()
        self.stats = DetectorStats()
        self._reset()

    # -- public -------------------------------------------------------------------------
    @property
    def state(self) -> ContactState:
        return self._state

    @property
    def baseline_kpa(self) -> float | None:
        """Learned (and drift-tracked) open-sucker level; None before it is known."""
        return self._baseline

    @property
    def noise_kpa(self) -> float | None:
        """Noise sigma estimated while learning."""
        return self._noise

    @property
    def sealed_level_kpa(self) -> float | None:
        return self._sealed_level if self._state is ContactState.SEALED else None

    @property
    def seal_threshold_kpa(self) -> float:
        """Effective seal drop (config floor, raised on noisy lines)."""
        return max(self.config.seal_drop_kpa, self.config.noise_k * (self._noise or 0.0))

    @property
    def lost_rise_threshold_kpa(self) -> float:
        return max(self.config.lost_rise_kpa, self.config.noise_k * (self._noise or 0.0))

    def start(self, t: float) -> None:
        """Vacuum switched on at `t`: forget everything and learn the open level afresh."""
        self._reset()
        self._state = ContactState.LEARNING
        self._t_start = t

    def stop(self) -> None:
        """Vacuum switched off."""
        self._reset()

    def update(self, t: float, vacuum_kpa: float) -> ContactEvent | None:
        """Process one sample; returns an event when a decision is made. Never raises."""
        cfg = self.config
        try:
            t = float(t)
            v = float(vacuum_kpa)
        except (TypeError, ValueError):
            self.stats.rejected_nonfinite += 1
            return None
        if not (math.isfinite(t) and math.isfinite(v)):
            self.stats.rejected_nonfinite += 1
            return None
        if self._state is ContactState.OFF:
            self.stats.ignored_off += 1
            return None
        assert self._t_start is not None  # start() set it with the state
        if not cfg.min_valid_kpa <= v <= cfg.max_valid_kpa:
            self.stats.rejected_range += 1
            return None
        if (self._last_t is not None and t <= self._last_t) or t < self._t_start:
            self.stats.rejected_time += 1  # stale, repeated or out-of-order timestamp
            return None
        if self._last_t is not None and longer_than(t - self._last_t, cfg.max_gap_s):
            self._run.clear()  # evidence across a hole in the data is no evidence
        self._last_t = t
        self.stats.accepted += 1
        self._history.append((t, v))
        if self._state is ContactState.LEARNING:
            return self._learn(t, v)
        if self._state is ContactState.OPEN:
            return self._open(t, v)
        return self._sealed(t, v)

    # -- internals ----------------------------------------------------------------------
    def _reset(self) -> None:
        self._state = ContactState.OFF
        self._t_start = None
        self._last_t = None
        self._baseline = None
        self._noise = None
        self._sealed_level = 0.0
        self._window = None
        self._closed = deque(maxlen=3)  # last closed learning windows
        self._run = EvidenceRun()  # samples currently meeting the condition
        self._history = deque(maxlen=self.HISTORY)

    def _learn(self, t: float, v: float) -> ContactEvent | None:
        cfg = self.config
        assert self._t_start is not None
        early = self._early_direct_seal(t, v)
        if early is not None:
            return early
        if self._window is None:
            self._window = FitWindow(t)
        w = self._window
        w.add(t, v)
        if not at_least(w.t_last - w.t0, cfg.settle_window_s) or w.n < 3:
            return None
        self._window = None
        self._closed.append(w)
        elapsed = t - self._t_start
        if len(self._closed) < 3 or w.mean > cfg.open_max_kpa:
            return None
        first, middle = self._closed[0], self._closed[1]
        # Slope across two window lengths: half the noise of adjacent windows, same cadence.
        slope = _slope(first, w)
        # A line that turned (still venting from the last seal when the vacuum came back on)
        # can end where it began: each step must be flat too, within the same noise margin.
        step = max(abs(_slope(first, middle)), abs(_slope(middle, w)))
        steady = step <= 2 * cfg.settle_slope_kpa_s
        settled = (
            abs(slope) <= cfg.settle_slope_kpa_s and steady and at_least(elapsed, cfg.min_learn_s)
        )
        timed_out = at_least(elapsed, cfg.learn_timeout_s)
        if not (settled or timed_out):
            return None
        noise = math.sqrt(sum(x.residual_sigma() ** 2 for x in self._closed) / 3)
        self._noise = noise
        how = (
            f"settled (slope over three windows {slope:+.2f} kPa/s, limit {cfg.settle_slope_kpa_s})"
            if settled
            else f"NOT settled after {elapsed:.2f} s (slope {slope:+.2f} kPa/s); used last window"
        )
        if cfg.direct_seal and w.mean <= cfg.direct_seal_kpa:
            # Sealed during pull-down: no open level was ever seen.
            self._enter_sealed(w.mean)
            return ContactEvent(
                ContactEventKind.SEALED, t, w.t0, None, w.mean, w.mean - cfg.direct_seal_kpa,
                w.n,
                f"sealed at vacuum-on: line {how} at {w.mean:.2f} kPa, below the direct-seal "
                f"level {cfg.direct_seal_kpa:.1f} kPa; noise {noise:.2f} kPa; onset unknown "
                f"(reported as the start of the last window, {t - w.t0:.3f} s before)",
                ContactRule.VACUUM_ON,
            )  # fmt: skip
        self._baseline = w.mean
        self._state = ContactState.OPEN
        return ContactEvent(
            ContactEventKind.READY, t, w.t0, w.mean, w.mean, 0.0, w.n,
            f"open-sucker level {w.mean:.2f} kPa learned {elapsed:.2f} s after vacuum-on: {how}; "
            f"noise {noise:.2f} kPa; seal threshold {self.seal_threshold_kpa:.2f} kPa below it",
            ContactRule.SETTLED if settled else ContactRule.LEARN_TIMEOUT,
        )  # fmt: skip

    def _early_direct_seal(self, t: float, v: float) -> ContactEvent | None:
        """While still learning, a level clearly below any open-sucker level is a seal already.

        Saves waiting for the pull-down to settle when the suckers reach the surface early
        (or were on it at vacuum-on). Needs one closed window for a noise estimate.
        """
        cfg = self.config
        if not (cfg.direct_seal and self._closed):
            return None
        noise = min(x.residual_sigma() for x in self._closed)  # least disturbed window
        thr = cfg.direct_seal_kpa - cfg.noise_k * noise
        run = self._run
        if not run.extend(t, v, v <= thr, cfg.seal_debounce_samples, cfg.seal_debounce_s):
            return None
        level, n, onset = run.mean_kpa, run.count, run.onset_t
        self._noise = noise
        self._enter_sealed(level)
        return ContactEvent(
            ContactEventKind.SEALED, t, onset, None, level, level - cfg.direct_seal_kpa, n,
            f"sealed during pull-down: vacuum {level:.2f} kPa is below the direct-seal level "
            f"{cfg.direct_seal_kpa:.1f} kPa less {cfg.noise_k:g} x noise {noise:.2f} kPa for "
            f"{n} samples / {(t - onset) * 1e3:.1f} ms; open level not learned (onset reported "
            f"as the first sample below)",
            ContactRule.PULL_DOWN,
        )  # fmt: skip

    def _open(self, t: float, v: float) -> ContactEvent | None:
        cfg = self.config
        assert self._baseline is not None
        delta = v - self._baseline
        drop = self.seal_threshold_kpa
        below = delta <= -drop
        if not below:
            # Follow leak drift, and refine the noise estimate (a few windows at 100 Hz give a
            # rough one; the thresholds scale with it).
            dt = t - self._history[-2][0] if len(self._history) > 1 else 0.0
            self._baseline += (v - self._baseline) * (1.0 - math.exp(-dt / cfg.baseline_tau_s))
            var = (self._noise or 0.0) ** 2
            var += (delta * delta - var) * (1.0 - math.exp(-dt / cfg.noise_tau_s))
            self._noise = math.sqrt(var)
        run = self._run
        if not run.extend(t, v, below, cfg.seal_debounce_samples, cfg.seal_debounce_s):
            return None
        level, n, span = run.mean_kpa, run.count, t - run.onset_t
        onset = self._onset(lambda x: x - self._baseline <= -self._onset_kpa(drop))
        self._run.clear()
        base = self._baseline
        self._enter_sealed(level)
        return ContactEvent(
            ContactEventKind.SEALED, t, onset, base, level, level - base, n,
            f"vacuum {level:.2f} kPa is {base - level:.2f} kPa below the open level "
            f"{base:.2f} kPa (threshold {drop:.2f}) for {n} samples / {span * 1e3:.1f} ms; "
            f"onset ~{(t - onset) * 1e3:.1f} ms before the decision",
            ContactRule.DROP,
        )  # fmt: skip

    def _sealed(self, t: float, v: float) -> ContactEvent | None:
        cfg = self.config
        rise_thr = self.lost_rise_threshold_kpa
        rise = v - self._sealed_level
        back_open = self._baseline is not None and v - self._baseline >= -cfg.lost_drop_kpa
        lost = back_open or rise >= rise_thr
        if rise < rise_thr / 2:
            # Track a seal that deepens or drifts, but not the rise we may be about to call.
            dt = t - self._history[-2][0] if len(self._history) > 1 else 0.0
            self._sealed_level += (v - self._sealed_level) * (
                1.0 - math.exp(-dt / cfg.sealed_tau_s)
            )
        run = self._run
        if not run.extend(t, v, lost, cfg.lost_debounce_samples, cfg.lost_debounce_s):
            return None
        level, n, span = run.mean_kpa, run.count, t - run.onset_t
        ref = self._sealed_level
        onset = self._onset(lambda x: x - ref >= self._onset_kpa(rise_thr))
        self._run.clear()
        base = self._baseline
        if base is not None and level - base >= -cfg.lost_drop_kpa:
            why = f"back within {cfg.lost_drop_kpa:.2f} kPa of the open level {base:.2f} kPa"
            rule = ContactRule.BACK_OPEN
            self._state = ContactState.OPEN
        else:
            why = f"risen {level - ref:.2f} kPa above the sealed level (threshold {rise_thr:.2f})"
            rule = ContactRule.RISE
            # Not (yet) at the known open level: learn where the line settles now. Staying open
            # on the old baseline could call a seal on the way up, or never re-arm if the open
            # level has moved.
            self._state = ContactState.LEARNING
            self._window = None
            self._closed.clear()
            self._t_start = t
        return ContactEvent(
            ContactEventKind.LOST, t, onset, base, level, level - ref, n,
            f"vacuum {level:.2f} kPa, sealed level was {ref:.2f} kPa: {why}, for {n} samples / "
            f"{span * 1e3:.1f} ms; onset ~{(t - onset) * 1e3:.1f} ms before the decision",
            rule,
        )  # fmt: skip

    def _enter_sealed(self, level: float) -> None:
        self._state = ContactState.SEALED
        self._sealed_level = level
        self._run.clear()

    def _onset_kpa(self, threshold: float) -> float:
        # A quarter of the decision threshold, but above the noise, marks where the change began.
        return max(0.25 * threshold, 3.0 * (self._noise or 0.0))

    def _onset(self, departed: Any) -> float:
        """Walk back through recent samples while they are departed; the first one is the onset."""
        onset = self._history[-1][0]
        for t, v in reversed(self._history):
            if not departed(v):
                break
            onset = t
        return onset


def _slope(a: FitWindow, b: FitWindow) -> float:
    """Mean level change per second from window `a` to the later window `b`."""
    return (b.mean - a.mean) / max(b.t_mid - a.t_mid, 1e-9)
