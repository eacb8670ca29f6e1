"""The one input check every level and command shares: which pressures the model answers.

Every entry point (levels 1-4, the wall and wrap scenes, the command line) passes its pressure
through ``check_pressure`` or ``check_pressure_path``, so the same input fails the same way,
with the same reason, whichever level is asked:

* not a finite number: refused;
* below 0 kPa (gauge): refused; the chamber is an inflation chamber, no model here answers a
  vacuum in it;
* above ``pressure_limit(design)``: the lower of
  - the curvature peak of the section, where the chamber wall reaches Gent locking and g(P)
    starts to fall (taken from level 2 on the table mesh, h = 0.05 R_o, mesh-converged to a
    few kPa; levels 2 and 3 share it, so level 2 on a coarser mesh that locks earlier says
    its mesh is too coarse instead of giving a different range), or the tables' end (300 kPa,
    the inflation line's range) where the peak lies beyond;
  - the pressure where the free arm first curls into itself (its body overlaps itself; no
    level models self-contact), found on the level-3 shape.
  For designs the tables do not cover (another silicone, chamber), the limit is not known in
  advance: level 2 finds it on its way up (limit point or locking) and level 1 stops at
  P = 1.5 mu, past which no section of these silicones inflates stably.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from octogripper_ros.model.calibration import CURVATURE_GAIN
from octogripper_ros.model.errors import ModelError, require_finite
from octogripper_ros.model.geometry import Design
from octogripper_ros.model.shape import self_contact_clearance_mm, trace_inner_line
from octogripper_ros.model.table_data import covers, load_table, locking_limit_kpa, section_raw

if TYPE_CHECKING:
    from _typeshed import ConvertibleToFloat

UNTABULATED_LIMIT_MU = 1.5  # P / mu: upper bound for designs the tables do not cover


@dataclass(frozen=True)
class PressureLimit:
    kpa: float
    reason: str  # why the model gives no answer above kpa


@lru_cache(maxsize=256)
def pressure_limit(design: Design) -> PressureLimit:
    """Highest pressure the model answers for this design, and why it stops there."""
    if not covers(design):
        p = UNTABULATED_LIMIT_MU * design.material.mu_kpa
        return PressureLimit(
            p,
            f"no section of this silicone inflates stably past {UNTABULATED_LIMIT_MU} mu "
            f"({p:.0f} kPa); level 2 finds this design's own limit on its way up",
        )
    p_lock, at_end = locking_limit_kpa(design.K)
    if at_end:
        lock = PressureLimit(p_lock, f"the tables end at {p_lock:.0f} kPa (the inflation line)")
    else:
        lock = PressureLimit(
            p_lock,
            f"past {p_lock:.1f} kPa the chamber wall is at Gent locking (Jm = "
            f"{design.material.jm:g}): the curvature peaks there and falls after it "
            f"(level 2, mesh h = {load_table().h:g} R_o); no answer past the peak (the section "
            "model has no clamped base or tip cap holding the thin wall back, so it locks "
            "before a whole arm would)",
        )
    p_self = _self_contact_kpa(design, p_lock)
    if p_self < lock.kpa:
        return PressureLimit(
            p_self,
            f"past {p_self:.1f} kPa the arm curls into itself (its body overlaps itself; "
            "self-contact is not modelled)",
        )
    return lock


def _clearance(design: Design, p: float) -> float:
    s = section_raw(design.K, p)
    _, _, xy = trace_inner_line(design, s["g"], s["lambda_inner"], CURVATURE_GAIN)
    return self_contact_clearance_mm(design, xy)


def _self_contact_kpa(design: Design, p_top: float) -> float:
    """Lowest pressure (to 0.1 kPa) at which the level-3 free shape overlaps itself; inf if
    it never does up to p_top."""
    grid = np.linspace(0.0, p_top, 31)
    bad = [p for p in grid if _clearance(design, float(p)) < 0.0]
    if not bad:
        return math.inf
    hi = float(bad[0])
    lo = float(grid[grid < hi][-1])
    while hi - lo > 0.1:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if _clearance(design, mid) < 0.0 else (mid, hi)
    return lo


def check_pressure(
    design: Design, pressure_kpa: ConvertibleToFloat, name: str = "pressure_kpa"
) -> float:
    """The pressure as a float, or ModelError(name) saying why the model gives no answer."""
    try:
        p = require_finite(name, pressure_kpa)
    except (TypeError, ValueError) as exc:
        if isinstance(exc, ModelError):
            raise
        raise ModelError(name, pressure_kpa, "must be a number (kPa)") from None
    if p < 0.0:
        raise ModelError(
            name,
            pressure_kpa,
            "inflation pressure must be >= 0 kPa (gauge): the model has no answer for a "
            "chamber under vacuum",
        )
    lim = pressure_limit(design)
    if p > lim.kpa + 1e-9:
        raise ModelError(name, pressure_kpa, f"must be <= {lim.kpa:.1f} kPa: {lim.reason}")
    return p


def check_pressure_path(design: Design, pressures_kpa: object) -> np.ndarray:
    """A loading path: each pressure checked as above, and ascending (levels 4's scenes are
    solved along it from 0, since friction and contact make them path-dependent)."""
    try:
        arr = np.atleast_1d(np.asarray(pressures_kpa, dtype=float))
    except (TypeError, ValueError):
        raise ModelError("pressure_kpa", pressures_kpa, "must be numbers (kPa)") from None
    if arr.ndim != 1 or arr.size == 0:
        raise ModelError("pressure_kpa", pressures_kpa, "need one or more pressures")
    for p in arr:
        check_pressure(design, float(p))
    if np.any(np.diff(arr) < 0):
        raise ModelError("pressure_kpa", pressures_kpa, "a loading path must be ascending")
    return arr
