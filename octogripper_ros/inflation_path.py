"""InflationPath: the inflation setpoint from its target to the wire (no ROS, no I/O, no lock).

    path = InflationPath(envelope)
    path.set_target(150.0)              # checked by the caller: envelope, link, faults
    value = path.step(now)              # what to send now, or None
    path.sent(request, value)           # the request now carries it (one at a time) ...
    path.answered(request, value, ok)   # ... until the board answers or the request fails
    path.forget()                       # a vent, a lost link, a board that vented by itself

It holds the host's envelope (lower_max only tightens it), the target, the ramp toward it, the
host's own dwell check, and what the board was told: acknowledged, or still on its way. A rise
waits for the board's answer to the one before; a fall goes at once (the safe direction). Its
owner (GripperHardware) sends what it decides and calls it only under its own lock.
"""

from __future__ import annotations

import math

from .safety import DwellMonitor, EnvelopeError, RampLimiter, SafetyEnvelope

SETPOINT_RESEND_KPA = 0.1  # the wire resolution: smaller changes are not worth a frame


def wire_max(max_inflation_kpa: float) -> float:
    """INF travels as %.1f: the largest value on that grid not above the max, so rounding can
    never send a setpoint past max_inflation (which the board's LIM would refuse)."""
    return math.floor(max_inflation_kpa * 10 + 1e-9) / 10


class InflationPath:
    def __init__(self, envelope: SafetyEnvelope) -> None:
        self._envelope = envelope
        self._target_kpa = 0.0
        # What the board last acknowledged; NaN = unknown, so the next step states 0 again.
        self._acknowledged_kpa = math.nan
        self._inflight: tuple[object, float] | None = None  # (its request, its value)
        self._ramp = RampLimiter(envelope.ramp_kpa_per_s)
        self._dwell = DwellMonitor(envelope)
        self._wire_max_kpa = wire_max(envelope.max_inflation_kpa)
        self.dwell_trips = 0  # times the host's own dwell check tripped

    @property
    def envelope(self) -> SafetyEnvelope:
        return self._envelope

    @property
    def target_kpa(self) -> float:
        """Where the ramp is heading (0 once forgotten)."""
        return self._target_kpa

    def set_target(self, kpa: float) -> None:
        self._target_kpa = kpa

    def forget(self) -> None:
        """Void the target, and what the board was told: the next step tells it 0 again."""
        self._target_kpa = 0.0
        self._acknowledged_kpa = math.nan
        # A setpoint still on its way is void too (a VENT overtakes it, a lost link fails
        # it): nothing may be judged against it any more.
        self._inflight = None
        self._ramp.reset()

    def handshake_vented(self) -> None:
        """The link's handshake vented the board: with no target it is known to be at 0."""
        if self._target_kpa == 0.0:
            self._acknowledged_kpa = 0.0

    def dwell_tripped(self, inflation_kpa: float | None, now: float) -> bool:
        """The host's own dwell check on the latest inflation sample (None: no sample yet).
        A trip counts once; the timer starts again if the arm stays inflated."""
        tripped = inflation_kpa is not None and self._dwell.exceeded(inflation_kpa, now)
        if tripped:
            self.dwell_trips += 1
            self._dwell.reset()
        return tripped

    def step(self, now: float) -> float | None:
        """Ramp toward the target: the setpoint to send now, or None (nothing worth a frame)."""
        goal = min(self._target_kpa, self._wire_max_kpa)
        value = min(self._ramp.step(self._target_kpa, now), self._wire_max_kpa)
        told = self._told()  # compared with what the board was last told
        # Small steps are not worth a frame, but a ramp's last one is: else a ramp ending
        # 0.05 kPa short (timer jitter) would leave the board 0.1 kPa off for good.
        if value == told or (abs(value - told) < SETPOINT_RESEND_KPA and value != goal):
            return None
        if self._inflight is not None and value > self._inflight[1]:
            return None  # a rise waits for the board's answer; a fall goes at once
        return value

    def sent(self, request: object, value: float) -> None:
        """`request` now carries `value` to the board."""
        self._inflight = (request, value)

    def answered(self, request: object, value: float, ok: bool) -> None:
        """`request` (carrying `value`) was answered (ok) or failed. In order: an answer from
        before a forget is followed by the 0 sent after it."""
        if self._inflight is not None and self._inflight[0] is request:
            self._inflight = None
        if ok:
            self._acknowledged_kpa = value

    def lower_max(self, kpa: float) -> float | None:
        """Tighten max inflation; the setpoint to send first, or None (the board is within).
        Never raises the setpoint: one the board was told above the new maximum comes down
        to it, one not known (after a forget) goes to 0.

        Raises EnvelopeError, changing nothing, for a value above the present maximum."""
        present = self._envelope
        if kpa > present.max_inflation_kpa:
            raise EnvelopeError(
                f"max_inflation_kpa can only be lowered while configured "
                f"({present.max_inflation_kpa!r} -> {kpa!r})"
            )
        self._envelope = self._dwell.envelope = present.lowered(kpa)
        self._wire_max_kpa = lowered = wire_max(kpa)
        self._target_kpa = min(self._target_kpa, kpa)
        told = self._told()
        if math.isnan(told):
            return 0.0  # what the next step would tell it anyway
        if told > lowered:
            return lowered
        return None

    def _told(self) -> float:
        """What the board was last told: still on its way, or acknowledged."""
        return self._inflight[1] if self._inflight is not None else self._acknowledged_kpa


__all__ = ["SETPOINT_RESEND_KPA", "InflationPath", "wire_max"]
