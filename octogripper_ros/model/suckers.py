"""The suckers as level 4 sees them: stations, standoffs, soft cups and what a sealed one holds.

Layout from "Octopus Arm-Inspired Tapered Soft Actuators with Suckers for Improved Grasping"
(sucker section: geometry.sucker_layout). Each cup is Dragon Skin FX-Pro (E = 250 kPa, the
paper's flexible suckers): a spring of its cup, an annulus between its inner and outer
diameters f_j and d_j as tall as its infundibulum e_j (k = E A / e: a solid annulus, an upper
bound on a real cup's stiffness), with a stroke of that height.

What a sealed cup holds comes from its geometry and the vacuum, nothing fitted: the line's
vacuum over the cup's inner opening, pi f_j^2 / 4 (the cavity the vacuum acts in; the rim
annulus around it is what presses on the surface). At -80 kPa that is 2.1 N for the largest
sucker of the alpha = 4.5 deg arm and 5.1 N for alpha = 9 deg.
"""

from __future__ import annotations

import math

import numpy as np

from octogripper_ros.model.errors import ModelError, require_finite
from octogripper_ros.model.geometry import Design, sucker_layout

SUCKER_E_KPA = 250.0  # Dragon Skin FX-Pro (the paper's flexible suckers)
LINE_VACUUM_KPA = -80.0  # the vacuum line's level with the suckers sealed
VACUUM_RANGE_KPA = (-100.0, 0.0)  # gauge: no deeper than a perfect vacuum


def check_vacuum(vacuum_kpa: float) -> float:
    """The vacuum (gauge kPa, <= 0) as a float, or ModelError(vacuum_kpa) saying why not."""
    v = require_finite("vacuum_kpa", vacuum_kpa)
    lo, hi = VACUUM_RANGE_KPA
    if not lo <= v <= hi:
        raise ModelError("vacuum_kpa", vacuum_kpa, f"gauge vacuum must be in [{lo:g}, {hi:g}] kPa")
    return v


def hold_n(design: Design, vacuum_kpa: float = LINE_VACUUM_KPA) -> np.ndarray:
    """What each sealed sucker holds (N, layout order; 0 for the passive ones): the vacuum
    over its inner opening."""
    lay = sucker_layout(design)
    inner = 0.25 * math.pi * lay.inner_diameter_mm**2
    held: np.ndarray = np.where(lay.active, -check_vacuum(vacuum_kpa) * 1e-3 * inner, 0.0)
    return held


class Suckers:
    """Stations, standoffs, springs and holds of the suckers along the rod."""

    def __init__(
        self, design: Design, dz: float, n: int, vacuum_kpa: float = LINE_VACUUM_KPA
    ) -> None:
        lay = sucker_layout(design)
        s_ref = design.length_mm - lay.z_mm  # reference arc length from the base
        self.seg = np.clip((s_ref / dz).astype(int), 0, n - 1)
        self.frac = s_ref - self.seg * dz  # reference length into the segment
        self.h = lay.x_mm - design.r_o(lay.z_mm)  # face standoff off the skin
        self.stroke = lay.infundibulum_height_mm
        area = 0.25 * math.pi * (lay.outer_diameter_mm**2 - lay.inner_diameter_mm**2)
        self.k = SUCKER_E_KPA * 1e-3 * area / self.stroke  # N/mm
        self.active = lay.active
        self.hold = hold_n(design, vacuum_kpa)
        self.m = len(self.h)
        self.mask = np.zeros((self.m, n))  # segments before the sucker's own
        for j, k in enumerate(self.seg):
            self.mask[j, :k] = 1.0
