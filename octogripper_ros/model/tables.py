"""Level 3: precomputed level-2 section answers with interpolation, for real-time use.

The table (data/section_tables.npz, built by scripts/build_model_tables.py) holds, for the
paper's section (chamber fraction 0.05, beta 120 deg, Mold Star 30 Gent) on a grid of K and P,
the section curvature g = kappa R_o, the inner-line stretch, the chamber volume ratio and the
bending stiffness. Bilinear interpolation; kappa(z) = gain * g / R_o(z) for any taper angle.
``bend`` is the call the simulated board makes every control step (well under 1 ms).
"""

from __future__ import annotations

from octogripper_ros.model.calibration import CURVATURE_GAIN
from octogripper_ros.model.errors import require_finite
from octogripper_ros.model.geometry import Design, chamber_volume_mm3
from octogripper_ros.model.limits import check_pressure, pressure_limit
from octogripper_ros.model.shape import BendResult, bend_from_section
from octogripper_ros.model.table_data import (
    FIELDS,
    TABLE_FILE,
    SectionTable,
    check_covered,
    load_table,
    section_raw,
)

__all__ = ["FIELDS", "TABLE_FILE", "SectionTable", "load_table"]


def max_pressure_kpa(design: Design) -> float:
    """Highest pressure the model answers for this design (limits.pressure_limit: Gent
    locking, the tables' end, or the arm curling into itself, whichever comes first)."""
    check_covered(design)
    return pressure_limit(design).kpa


def section_at(design: Design, pressure_kpa: float) -> dict[str, float]:
    """Interpolated section answers (lengths in R_o, stiffness in mu R_o^4) at one pressure."""
    check_covered(design)
    p = check_pressure(design, pressure_kpa)
    return section_raw(design.K, p)


def bend(design: Design, pressure_kpa: float, clamp: bool = False) -> BendResult:
    """Level 3: the bent arm from the tables (kappa(z), min/avg/max, tip, gas volume ratio).

    ``clamp=True`` clips the pressure into [0, max_pressure_kpa] first (for a control loop fed
    by noisy sensors); otherwise a pressure outside raises ModelError naming it.
    """
    if clamp:
        p = require_finite("pressure_kpa", pressure_kpa)
        check_covered(design)
        pressure_kpa = min(max(p, 0.0), max_pressure_kpa(design))
    s = section_at(design, pressure_kpa)
    return bend_from_section(
        design,
        pressure_kpa,
        s["g"],
        s["lambda_inner"],
        s["cavity_volume_ratio"],
        level=3,
        gain=CURVATURE_GAIN,
    )


def chamber_gas_volume_mm3(design: Design, pressure_kpa: float) -> float:
    """The chamber's gas volume at this pressure: undeformed volume x the section's ratio
    (the same at every z, since the section shape only scales)."""
    ratio = section_at(design, pressure_kpa)["cavity_volume_ratio"]
    return chamber_volume_mm3(design) * ratio
