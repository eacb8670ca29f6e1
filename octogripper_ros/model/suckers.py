"""The suckers as level 4 sees them: stations, standoffs, soft cups and their suction.

Layout from "Octopus Arm-Inspired Tapered Soft Actuators with Suckers for Improved Grasping"
(sucker section: geometry.sucker_layout). Each cup is Dragon Skin FX-Pro (E = 250 kPa, the
paper's flexible suckers): a spring of its cup, an annulus between its inner and outer
diameters as tall as its infundibulum (k = E A / e: a solid annulus, an upper bound on a real
cup's stiffness), with a stroke of that height. A sealed cup holds with the stress the paper's
flat pull-off tests imply.
"""

from __future__ import annotations

import math

import numpy as np

from octogripper_ros.model.geometry import Design, sucker_layout

SUCKER_E_KPA = 250.0  # Dragon Skin FX-Pro (the paper's flexible suckers)
# Flat, smooth pull-off at -80 kPa of the two published arms (the paper's attachment tests);
# over their suckers' inner areas it is the suction stress a sealed cup holds with
PUBLISHED_PULL_OFF_N = {4.5: 1.31, 9.0: 6.59}


def suction_stress_kpa(design: Design) -> float:
    """Holding stress of a sealed sucker over its inner area, from the published pull-off of
    the two arms (5.0 kPa at 4.5 deg, 15.0 kPa at 9 deg: far below the line's 80 kPa, as the
    cups peel one by one), linear in alpha between them and held outside."""
    stress = []
    for alpha, force_n in PUBLISHED_PULL_OFF_N.items():
        lay = sucker_layout(Design(alpha))
        area = float(np.sum(0.25 * math.pi * lay.inner_diameter_mm[lay.active] ** 2))
        stress.append(force_n / area * 1e3)
    return float(np.interp(design.alpha_deg, list(PUBLISHED_PULL_OFF_N), stress))


class Suckers:
    """Stations, standoffs and springs of the suckers along the rod."""

    def __init__(self, design: Design, dz: float, n: int) -> None:
        lay = sucker_layout(design)
        s_ref = design.length_mm - lay.z_mm  # reference arc length from the base
        self.seg = np.clip((s_ref / dz).astype(int), 0, n - 1)
        self.frac = s_ref - self.seg * dz  # reference length into the segment
        self.h = lay.x_mm - design.r_o(lay.z_mm)  # face standoff off the skin
        self.stroke = lay.infundibulum_height_mm
        area = 0.25 * math.pi * (lay.outer_diameter_mm**2 - lay.inner_diameter_mm**2)
        self.k = SUCKER_E_KPA * 1e-3 * area / self.stroke  # N/mm
        self.active = lay.active
        inner = 0.25 * math.pi * lay.inner_diameter_mm**2
        self.suction = np.where(self.active, suction_stress_kpa(design) * 1e-3 * inner, 0.0)
        self.m = len(self.h)
        self.mask = np.zeros((self.m, n))  # segments before the sucker's own
        for j, k in enumerate(self.seg):
            self.mask[j, :k] = 1.0
