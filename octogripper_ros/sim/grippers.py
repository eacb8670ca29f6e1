"""The grippers the simulated board can play: the paper's two published arms (alpha 4.5, 9).

The chamber's gas volume comes from the actuator model (level 3 tables): the thin wall between
chamber and skin balloons with pressure, so the gas a full bend takes is many times the
undeformed volume. That compliance, not a fitted time constant, shapes the pressure rise; the
supply's flow limit is then set by each profile's published fill time.
"""

from __future__ import annotations

import bisect
from functools import lru_cache

import numpy as np

from ..model.geometry import Design, chamber_volume_mm3
from ..model.tables import chamber_gas_volume_mm3, max_pressure_kpa
from .pneumatics import VolumeRatio
from .world import GripperParams

# Published fill times to 250 kPa with the paper's miniature compressor (pneumatics). The
# chamber volumes differ only 2.3x between the two arms while the times differ 4x, so one
# supply flow cannot explain both: each profile carries its own measured fill time.
FILL_TIME_S = {"alpha_4_5": (4.5, 0.3), "alpha_9": (9.0, 1.2)}


@lru_cache(maxsize=8)
def model_volume_ratio(alpha_deg: float) -> VolumeRatio:
    """Gas volume ratio by pressure, tabulated once from the model so each call is cheap
    enough for the board's 0.5 ms physics step."""
    design = Design(alpha_deg=alpha_deg)
    top = max_pressure_kpa(design)
    grid = np.linspace(0.0, top, 141)
    v0 = chamber_volume_mm3(design)
    ratio = [chamber_gas_volume_mm3(design, float(p)) / v0 for p in grid]
    pressures: list[float] = grid.tolist()

    def volume_ratio(kpa: float) -> float:
        # Past the table's end the wall is at Gent locking: it stretches no further.
        if kpa <= 0.0:
            return ratio[0]
        if kpa >= top:
            return ratio[-1]
        i = bisect.bisect_right(pressures, kpa) - 1
        w = (kpa - pressures[i]) / (pressures[i + 1] - pressures[i])
        return ratio[i] + w * (ratio[i + 1] - ratio[i])

    return volume_ratio


def gripper_params(name: str) -> GripperParams:
    if name not in FILL_TIME_S:
        raise ValueError(f"unknown gripper {name!r}; expected one of {sorted(FILL_TIME_S)}")
    alpha, fill = FILL_TIME_S[name]
    return GripperParams(
        alpha_deg=alpha,
        chamber_volume_mm3=chamber_volume_mm3(Design(alpha_deg=alpha)),
        fill_time_s=fill,
        volume_ratio=model_volume_ratio(alpha),
    )
