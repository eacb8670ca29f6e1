"""Level 3: precomputed level-2 section answers with interpolation, for real-time use.

The table (data/section_tables.npz, built by scripts/build_model_tables.py) holds, for the
seed's section (chamber fraction 0.05, beta 120 deg, Mold Star 30 Gent) on a grid of K and P,
the section curvature g = kappa R_o, the inner-line stretch, the chamber volume ratio and the
bending stiffness. Bilinear interpolation; kappa(z) = gain * g / R_o(z) for any taper angle.
``bend`` is the call the simulated board makes every control step (well under 1 ms).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

import numpy as np

from octogripper_ros.model.calibration import CURVATURE_GAIN
from octogripper_ros.model.errors import ModelError, require_finite
from octogripper_ros.model.geometry import Design, chamber_volume_mm3
from octogripper_ros.model.material import GENT_MOLD_STAR_30
from octogripper_ros.model.shape import BendResult, bend_from_section

TABLE_FILE = "section_tables.npz"
FIELDS = (
    "g",
    "lambda_inner",
    "cavity_volume_ratio",
    "bending_stiffness",
    "y_inner",
    "rotation_rate",
)


@dataclass(frozen=True)
class SectionTable:
    K: np.ndarray
    P: np.ndarray
    p_max: np.ndarray
    h: float
    data: dict[str, np.ndarray]


@lru_cache(maxsize=1)
def load_table() -> SectionTable:
    path = resources.files("octogripper_ros.model") / "data" / TABLE_FILE
    with resources.as_file(path) as f, np.load(f) as z:
        data = {k: np.asarray(z[k], dtype=float) for k in FIELDS}
        return SectionTable(
            np.asarray(z["K"], float),
            np.asarray(z["P"], float),
            np.asarray(z["p_max"], float),
            float(z["h"]),
            data,
        )


def _check_design(design: Design) -> None:
    if design.material != GENT_MOLD_STAR_30:
        raise ModelError(
            "material",
            design.material.name,
            "tables cover Mold Star 30 Gent only; use level 2 (section_fe.bend)",
        )
    if design.chamber_fraction != 0.05:
        raise ModelError(
            "chamber_fraction",
            design.chamber_fraction,
            "tables cover 0.05 only; use level 2 (section_fe.bend)",
        )
    if design.beta_deg != 120.0:
        raise ModelError(
            "beta_deg", design.beta_deg, "tables cover 120 deg only; use level 2 (section_fe.bend)"
        )
    t = load_table()
    if not t.K[0] <= design.K <= t.K[-1]:
        raise ModelError("K", design.K, f"tables cover K in [{t.K[0]}, {t.K[-1]}]")


def _k_weights(K: float) -> tuple[int, float]:
    t = load_table()
    i = int(np.clip(np.searchsorted(t.K, K) - 1, 0, len(t.K) - 2))
    return i, (K - t.K[i]) / (t.K[i + 1] - t.K[i])


def max_pressure_kpa(design: Design) -> float:
    """Highest pressure the model answers for this design (where Gent locking ends it)."""
    _check_design(design)
    i, _ = _k_weights(design.K)
    return float(min(load_table().p_max[i], load_table().p_max[i + 1]))


def section_at(design: Design, pressure_kpa: float) -> dict[str, float]:
    """Interpolated section answers (lengths in R_o, stiffness in mu R_o^4) at one pressure."""
    _check_design(design)
    p = require_finite("pressure_kpa", pressure_kpa)
    t = load_table()
    i, wk = _k_weights(design.K)
    pmax = min(t.p_max[i], t.p_max[i + 1])
    if not 0.0 <= p <= pmax:
        raise ModelError(
            "pressure_kpa",
            pressure_kpa,
            f"must be in [0, {pmax:.0f}] kPa for K={design.K}: beyond it the "
            "chamber wall is past Gent locking and the model gives no answer",
        )
    dp = t.P[1] - t.P[0]
    j = min(int(p / dp), len(t.P) - 2)
    wp = (p - t.P[j]) / dp
    out = {}
    for f in FIELDS:
        a = t.data[f]
        lo = a[i, j] + wp * (a[i, j + 1] - a[i, j])
        hi = a[i + 1, j] + wp * (a[i + 1, j + 1] - a[i + 1, j])
        out[f] = float(lo + wk * (hi - lo))
    return out


def bend(design: Design, pressure_kpa: float, clamp: bool = False) -> BendResult:
    """Level 3: the bent arm from the tables (kappa(z), min/avg/max, tip, gas volume ratio).

    ``clamp=True`` clips the pressure into [0, max_pressure_kpa] first (for a control loop fed
    by noisy sensors); otherwise a pressure outside raises ModelError naming it.
    """
    if clamp:
        p = require_finite("pressure_kpa", pressure_kpa)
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


def wrap_pressure_kpa(design: Design, object_radius_mm: float) -> float:
    """Pressure whose curvature best matches an object of this radius (least squares over the
    seed's 40 segments of the inner line: kappa_i = gain g(P) / R_o(z_i), target 1/r)."""
    r = require_finite("object_radius_mm", object_radius_mm)
    if r <= 0:
        raise ModelError("object_radius_mm", object_radius_mm, "must be positive")
    _check_design(design)
    t = load_table()
    i, wk = _k_weights(design.K)
    z = (np.arange(40) + 0.5) * design.length_mm / 40
    f = 1.0 / design.r_o(z)
    g_star = (1.0 / r) * float(np.sum(f) / np.sum(f * f)) / CURVATURE_GAIN
    g_row = (1 - wk) * t.data["g"][i] + wk * t.data["g"][i + 1]
    pmax = max_pressure_kpa(design)
    ok = np.less_equal(t.P, pmax)
    g_ok, p_ok = g_row[ok], t.P[ok]
    top = int(np.argmax(g_ok))  # the table may run just past the (flat) curvature peak
    g_ok, p_ok = g_ok[: top + 1], p_ok[: top + 1]
    if g_star > g_ok[-1]:
        r_min = r * g_star / g_ok[-1]
        raise ModelError(
            "object_radius_mm",
            object_radius_mm,
            f"too tight to wrap: this arm's curvature at its peak ({p_ok[-1]:.0f} kPa) "
            f"best fits objects of radius >= {r_min:.1f} mm",
        )
    p = float(np.interp(g_star, g_ok, p_ok))  # g(P) rises monotonically up to its peak
    if not math.isfinite(p):
        raise ModelError("object_radius_mm", object_radius_mm, "no finite wrap pressure")
    return p


def chamber_gas_volume_mm3(design: Design, pressure_kpa: float) -> float:
    """The chamber's gas volume at this pressure: undeformed volume x the section's ratio
    (the same at every z, since the section shape only scales)."""
    ratio = section_at(design, pressure_kpa)["cavity_volume_ratio"]
    return chamber_volume_mm3(design) * ratio
