"""Level 1: small-strain beam, kappa = P * S_i * e / (E * I). The cheap, wrong baseline.

It ignores that for an incompressible solid the cavity pressure on the side walls cancels the
end-cap load at linear order, and that the bending here is a finite-strain ballooning effect;
it comes out several-fold too small with the wrong pressure dependence (linear in P).
"""

from __future__ import annotations

import math

import numpy as np

from octogripper_ros.model.geometry import Design, unit_section
from octogripper_ros.model.limits import check_pressure
from octogripper_ros.model.shape import BendResult, SectionResult, bend_from_section


def section_properties(
    K: float, chamber_fraction: float = 0.05, beta_deg: float = 120.0
) -> dict[str, float]:
    """Area, centroid, second moment (R_o = 1) of the holed section and chamber eccentricity."""
    r_m, r_i = unit_section(K, chamber_fraction, beta_deg)
    hb = math.radians(beta_deg) / 2.0
    a_h = hb * (r_i**2 - r_m**2)
    s_h = 2.0 * math.sin(hb) * (r_i**3 - r_m**3) / 3.0  # first moment about the axis
    i_h = (r_i**4 - r_m**4) / 4.0 * (hb + 0.5 * math.sin(2 * hb))
    a_s = math.pi - a_h
    y_s = -s_h / a_s
    i_s = math.pi / 4.0 - i_h - a_s * y_s**2
    return {
        "area": a_s,
        "centroid_y": y_s,
        "inertia": i_s,
        "chamber_area": a_h,
        "eccentricity": s_h / a_h - y_s,
    }


def beam_section(pressures_kpa: np.ndarray | list[float], design: Design) -> SectionResult:
    """Level-1 answers in the same form as level 2 (g = kappa R_o is linear in P)."""
    p = np.asarray(pressures_kpa, dtype=float) / design.material.youngs_kpa
    sp = section_properties(design.K, design.chamber_fraction, design.beta_deg)
    g = p * sp["chamber_area"] * sp["eccentricity"] / sp["inertia"]
    eps0 = p * sp["chamber_area"] / sp["area"]  # end-cap force over axial stiffness
    lam_in = 1.0 + eps0 - g * (1.0 + sp["centroid_y"])
    ones = np.ones_like(p)
    return SectionResult(
        pressure_kpa=p * design.material.youngs_kpa,
        g=g / lam_in,
        lambda_inner=lam_in,
        rotation_rate=g,
        y_inner=-ones,
        cavity_volume_ratio=1.0 + eps0,
        locking_fraction=0 * ones,
        bending_stiffness=3.0 * sp["inertia"] * ones,
    )


def bend(design: Design, pressure_kpa: float) -> BendResult:
    """Level 1 on the same pressure range as every other level (limits.check_pressure)."""
    p = check_pressure(design, pressure_kpa)
    r = beam_section([p], design)
    return bend_from_section(
        design,
        p,
        float(r.g[0]),
        float(r.lambda_inner[0]),
        float(r.cavity_volume_ratio[0]),
        level=1,
    )
