"""The pressure envelope: one definition used by the driver (host side) and the board (sim).

Pressures are gauge kPa on the wire and here; the ROS interface converts to pascals.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

HARD_CAP_INFLATION_KPA = 300.0  # the regulator's and the actuator's absolute ceiling
HARD_FLOOR_VACUUM_KPA = -90.0  # deeper than the vacuum generator can reach
DWELL_THRESHOLD_KPA = 20.0  # inflation above this counts as dwelling (a low maximum: see below)


def dwell_threshold_for(max_inflation_kpa: float) -> float:
    """The dwell threshold that goes with a maximum: 20 kPa, or half the maximum if that is
    lower (a maximum of 15 kPa dwells above 7.5 kPa), as the board sets it at LIM."""
    return min(DWELL_THRESHOLD_KPA, max_inflation_kpa / 2)


class EnvelopeError(ValueError):
    """A setpoint or limit outside the safety envelope. Nothing was changed."""


def shown(kpa: float) -> str:
    """A value as received, without float noise: -0.04 stays '-0.04' (not '-0.0'), 250.04
    stays '250.04' (not '250.0'), 1e308 stays '1e+308' (not 309 digits)."""
    return repr(round(kpa, 9))  # round() leaves inf and nan as they are


@dataclass(frozen=True)
class SafetyEnvelope:
    max_inflation_kpa: float = 250.0
    min_vacuum_kpa: float = -80.0  # deepest vacuum that may be commanded
    ramp_kpa_per_s: float = 2000.0  # fastest allowed change of the inflation setpoint
    max_dwell_s: float = 120.0  # longest the arm may stay inflated before it is vented
    dwell_threshold_kpa: float = DWELL_THRESHOLD_KPA  # inflation above this counts as dwelling

    def __post_init__(self) -> None:
        checks = {
            "max_inflation_kpa": 0.0 < self.max_inflation_kpa <= HARD_CAP_INFLATION_KPA,
            "min_vacuum_kpa": HARD_FLOOR_VACUUM_KPA <= self.min_vacuum_kpa < 0.0,
            "ramp_kpa_per_s": 0.0 < self.ramp_kpa_per_s <= 1e5,
            "max_dwell_s": 0.0 < self.max_dwell_s <= 3600.0,
            "dwell_threshold_kpa": 0.0 <= self.dwell_threshold_kpa < self.max_inflation_kpa,
        }
        for name, ok in checks.items():
            value = getattr(self, name)
            if not ok or not math.isfinite(value):
                raise EnvelopeError(f"{name}={value!r} is outside its allowed range")

    def lowered(self, max_inflation_kpa: float) -> SafetyEnvelope:
        """This envelope with a lower maximum, its dwell threshold following (never raised)."""
        threshold = min(self.dwell_threshold_kpa, dwell_threshold_for(max_inflation_kpa))
        return replace(self, max_inflation_kpa=max_inflation_kpa, dwell_threshold_kpa=threshold)

    def check_inflation(self, kpa: float) -> float:
        """Return the setpoint if it is inside the envelope, else raise EnvelopeError.

        Messages show the value as received, never rounded into looking legal."""
        if not math.isfinite(kpa):
            raise EnvelopeError(f"inflation setpoint {kpa!r} is not a finite number")
        if kpa < 0.0:
            raise EnvelopeError(f"inflation setpoint {shown(kpa)} kPa is below 0 (gauge)")
        if kpa > HARD_CAP_INFLATION_KPA:
            raise EnvelopeError(
                f"inflation setpoint {shown(kpa)} kPa exceeds the hard cap "
                f"{HARD_CAP_INFLATION_KPA:.0f} kPa"
            )
        if kpa > self.max_inflation_kpa:
            raise EnvelopeError(
                f"inflation setpoint {shown(kpa)} kPa exceeds max_inflation "
                f"{shown(self.max_inflation_kpa)} kPa"
            )
        return kpa

    def check_vacuum(self, kpa: float) -> float:
        if not math.isfinite(kpa):
            raise EnvelopeError(f"vacuum setpoint {kpa!r} is not a finite number")
        if kpa > 0.0:
            raise EnvelopeError(f"vacuum setpoint {shown(kpa)} kPa is above 0 (gauge)")
        if kpa < self.min_vacuum_kpa:
            raise EnvelopeError(
                f"vacuum setpoint {shown(kpa)} kPa is below the floor "
                f"{shown(self.min_vacuum_kpa)} kPa"
            )
        return kpa


class RampLimiter:
    """Slews a setpoint toward its target no faster than the envelope's ramp rate.

    Going down (venting) is never slowed: less pressure is always the safe direction.
    """

    def __init__(self, ramp_kpa_per_s: float, value: float = 0.0) -> None:
        self.ramp_kpa_per_s = ramp_kpa_per_s
        self.value = value
        self._last_t: float | None = None

    def reset(self, value: float = 0.0) -> None:
        self.value = value
        self._last_t = None

    def step(self, target: float, now: float) -> float:
        dt = 0.0 if self._last_t is None else max(0.0, now - self._last_t)
        self._last_t = now
        if target <= self.value:
            self.value = target
        else:
            self.value = min(target, self.value + self.ramp_kpa_per_s * dt)
        return self.value


class DwellMonitor:
    """Tells when inflation has stayed above the dwell threshold for longer than allowed."""

    def __init__(self, envelope: SafetyEnvelope) -> None:
        self.envelope = envelope
        self._since: float | None = None

    def reset(self) -> None:
        self._since = None

    def exceeded(self, inflation_kpa: float, now: float) -> bool:
        if inflation_kpa <= self.envelope.dwell_threshold_kpa:
            self._since = None
            return False
        if self._since is None:
            self._since = now
        return now - self._since > self.envelope.max_dwell_s
