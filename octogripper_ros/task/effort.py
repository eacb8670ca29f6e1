"""The arm's effort, for the gripper action: the model's bending force at an inflation pressure.

control_msgs' `effort` is "the current effort exerted (in Newtons)". For this soft arm it is the
force the inflated arm presses on what it curls against, from the actuator model: the level-4
rod's tip force on a rigid surface 30 mm from the arm's inner (gripping) line, the arm hanging
from its base (model.force's default reading of the force rig), the headline setup of "Octopus
Arm-Inspired Tapered Soft Actuators with Suckers for Improved Grasping" (bending section: the
arm, fixed at its base, bends onto a force plate at d = 10..40 mm). The suckers'
vacuum hold is not part of it and is never capped: without full vacuum they would not seal.

The force rises with pressure (zero until the arm reaches the wall, about 100 kPa for the
alpha = 4.5 deg arm), so an effort cap maps to a wrap-pressure cap: the highest pressure whose
force stays within it. The curve is computed once per design and process (about 0.4 s).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from octogripper_ros.model import force
from octogripper_ros.model.geometry import Design
from octogripper_ros.model.tables import max_pressure_kpa

WALL_DISTANCE_MM = 30.0
STEP_KPA = 10.0
# Load steps per 100 kPa once the arm touches the wall: 10 is within 1 % of 50 (measured).
_STEPS_PER_100KPA = 10


@lru_cache(maxsize=8)
def _curve(alpha_deg: float, K: float) -> tuple[np.ndarray, np.ndarray]:
    design = Design(alpha_deg=alpha_deg, K=K)
    top = max_pressure_kpa(design)
    pressures = np.append(np.arange(0.0, top - 1e-9, STEP_KPA), top)
    results = force.tip_force(
        design, list(pressures), WALL_DISTANCE_MM, steps_per_100kpa=_STEPS_PER_100KPA
    )
    # Friction makes the path wobble by a hair; the effort is read as non-decreasing.
    forces = np.maximum.accumulate([r.force_n for r in results])
    return pressures, forces


class EffortModel:
    """Force (N) at an inflation pressure (kPa gauge), and the pressure an effort cap allows."""

    def __init__(self, design: Design) -> None:
        self.design = design
        self.pressures_kpa, self.forces_n = _curve(design.alpha_deg, design.K)

    def force_n(self, inflation_kpa: float | None) -> float:
        """Model force at a measured inflation (clamped to the model's range; 0 if unknown)."""
        if inflation_kpa is None or not math.isfinite(inflation_kpa):
            return 0.0
        return float(np.interp(inflation_kpa, self.pressures_kpa, self.forces_n))

    def capped_wrap_kpa(self, max_effort_n: float, wrap_kpa: float) -> float:
        """The wrap pressure (<= wrap_kpa) whose force stays within max_effort_n.

        0 means no limit (control_msgs' convention). A cap below the force the arm exerts as
        soon as it touches gives the pressure where it touches (the force is 0 below it).
        """
        if not math.isfinite(max_effort_n) or max_effort_n < 0:
            raise ValueError(f"max_effort must be finite and >= 0 (got {max_effort_n!r})")
        if max_effort_n == 0 or self.force_n(wrap_kpa) <= max_effort_n:
            return wrap_kpa
        p, f = self.pressures_kpa, self.forces_n
        i = int(np.searchsorted(f, max_effort_n, side="right")) - 1  # last point within the cap
        if f[i + 1] == f[i]:
            kpa = float(p[i])
        else:
            kpa = float(p[i] + (max_effort_n - f[i]) / (f[i + 1] - f[i]) * (p[i + 1] - p[i]))
        return min(max(kpa, 0.1), wrap_kpa)
