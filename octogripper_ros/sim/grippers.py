"""The grippers the simulated board can play, from the seed's published designs."""

from __future__ import annotations

from ..model.geometry import Design, chamber_volume_mm3
from .world import GripperParams

# Published fill times to 250 kPa with the seed's miniature compressor (PAPER_FACTS). The
# chamber volumes differ only 2.3x between the two arms while the times differ 4x, so one
# supply flow cannot explain both: each profile carries its own measured fill time.
FILL_TIME_S = {"alpha_4_5": (4.5, 0.3), "alpha_9": (9.0, 1.2)}


def gripper_params(name: str) -> GripperParams:
    if name not in FILL_TIME_S:
        raise ValueError(f"unknown gripper {name!r}; expected one of {sorted(FILL_TIME_S)}")
    alpha, fill = FILL_TIME_S[name]
    return GripperParams(
        alpha_deg=alpha,
        chamber_volume_mm3=chamber_volume_mm3(Design(alpha_deg=alpha)),
        fill_time_s=fill,
    )
