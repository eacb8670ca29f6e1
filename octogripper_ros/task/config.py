"""Task timings and pressures: `TaskConfig`. Defaults reproduce the reference sheet task.

The paper's reference sheet task (docs/REFERENCES.md): vacuum on at 2 s, seal at 4 s, the arm
lifts for 2 s, inflation to 250 kPa at 6.5 s, transport from 8 s, delivery at 12 s. With these
defaults the machine reproduces it from the seal on: 0.5 s seal settle, 2 s lift, 1.5 s wrap,
4 s transport, release.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from octogripper_ros.quote import quote
from octogripper_ros.settings import check, check_at_least, check_finite, from_mapping

# Failure reason codes after which the vacuum may stay on (see TaskConfig.hold_vacuum_on).
# Kept as strings here so the config does not import the machine's enums.
HOLDABLE_FAILURES = ("arm_failed", "arm_timeout", "wrap_timeout")


@dataclass(frozen=True)
class TaskConfig:
    """Grip-task parameters. Arm phases are timed unless a service name is given."""

    # attach
    attach_timeout_s: float = 10.0  # vacuum on -> no seal within this: attach_timeout
    seal_settle_s: float = 0.5  # stay attached this long before moving on (seal firms up)
    # arm motions: "" = wait the time; a service name = call it and wait for its answer
    lift_s: float = 2.0
    lift_service: str = ""
    transport_s: float = 4.0
    transport_service: str = ""
    deliver_s: float = 0.0  # the sheet task lets go right where transport ends
    deliver_service: str = ""
    arm_timeout_s: float = 30.0  # an arm service that has not answered by then: arm_timeout
    # wrap
    wrap_kpa: float = 250.0  # inflation setpoint while wrapping; the highest ever commanded
    wrap_s: float = 1.5  # minimum time in wrap (the paper's task: 6.5 s -> 8 s)
    wrap_require_pressure: bool = True  # also wait for the inflation reading to reach target
    wrap_reached_fraction: float = 0.95  # "reached" = reading >= fraction * wrap_kpa
    wrap_timeout_s: float = 3.0  # not reached by then: wrap_timeout (10x the 0.3 s bend)
    grip_wraps: bool = True  # a `grip` request wraps before it holds
    # release (vacuum off + vent)
    ambient_tol_kpa: float = 5.0  # both lines within this of 0: vented
    release_s: float = 1.0  # go idle after this even without readings near ambient
    # failures after which the vacuum stays on (object kept while the arm is stopped);
    # every other failure switches the vacuum off. Inflation is always vented.
    hold_vacuum_on: tuple[str, ...] = HOLDABLE_FAILURES
    max_inflation_kpa: float = 300.0  # sanity bound on wrap_kpa (the envelope lives in safety.py)
    # the arm this profile drives: the model's design for an object's wrap pressure and for a
    # gripper goal's max_effort
    arm_taper_deg: float = 4.5

    def __post_init__(self) -> None:
        c = "TaskConfig"
        check_finite(self)
        check_at_least(
            self, 0, "attach_timeout_s", "arm_timeout_s", "wrap_kpa", "wrap_timeout_s",
            "ambient_tol_kpa", "max_inflation_kpa", strict=True,
        )  # fmt: skip
        check_at_least(
            self, 0, "seal_settle_s", "lift_s", "transport_s", "deliver_s", "wrap_s", "release_s"
        )
        check(
            self.wrap_kpa <= self.max_inflation_kpa,
            f"{c}.wrap_kpa",
            f"must be <= max_inflation_kpa ({self.max_inflation_kpa}) (got {self.wrap_kpa})",
        )
        check(
            0 < self.wrap_reached_fraction <= 1,
            f"{c}.wrap_reached_fraction",
            f"must be in (0, 1] (got {self.wrap_reached_fraction})",
        )
        check(
            self.wrap_timeout_s > self.wrap_s,
            f"{c}.wrap_timeout_s",
            f"must be longer than wrap_s ({self.wrap_s})",
        )
        check(
            0.5 <= self.arm_taper_deg <= 20.0,
            f"{c}.arm_taper_deg",
            f"must be in [0.5, 20] degrees (got {self.arm_taper_deg})",
        )
        for motion in ("lift", "transport", "deliver"):
            name = getattr(self, f"{motion}_service")
            check(
                name == name.strip() and " " not in name,
                f"{c}.{motion}_service",
                f"not a service name: {quote(name)}",
            )
        for i, code in enumerate(self.hold_vacuum_on):
            check(
                code in HOLDABLE_FAILURES,
                f"{c}.hold_vacuum_on[{i}]",
                f"{quote(code)} is not one of {', '.join(HOLDABLE_FAILURES)}",
            )

    @classmethod
    def from_dict(cls, data: Mapping[str, Any] | None, where: str = "") -> TaskConfig:
        """Build from a plain mapping (ROS parameters, YAML); unknown keys are errors."""
        return from_mapping(cls, data, where)

    def arm(self, motion: str) -> tuple[float, str]:
        """(wait time, service name) for 'lift' / 'transport' / 'deliver'."""
        return getattr(self, f"{motion}_s"), getattr(self, f"{motion}_service")
