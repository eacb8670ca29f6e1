"""Level 3 answers to the wrap need: the wrap pressure for a round object without the rod.

Two cheap candidates that model.levels weighs against level 4 (wrap.py, the rod with its suckers
on the object):

* ``wrap_table_pressure_kpa``: level 4's answer tabulated over taper angle and object radius
  (data/wrap_tables.npz, scripts/build_model_tables.py --wrap), interpolated;
* ``curvature_fit_pressure_kpa``: the pressure whose free level-3 arm best fits the object's
  curvature (it ignores where the suckers are).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

import numpy as np

from octogripper_ros.model.calibration import CURVATURE_GAIN
from octogripper_ros.model.errors import ModelError, require_finite
from octogripper_ros.model.geometry import Design
from octogripper_ros.model.table_data import check_covered, k_weights, load_table
from octogripper_ros.model.tables import max_pressure_kpa

WRAP_TABLE_FILE = "wrap_tables.npz"


@dataclass(frozen=True)
class WrapTable:
    alpha: np.ndarray
    radius: np.ndarray
    best: np.ndarray  # (alpha, radius) level-4 wrap pressure, NaN where it cannot be held
    constants: dict[str, float]


@lru_cache(maxsize=1)
def load_wrap_table() -> WrapTable:
    path = resources.files("octogripper_ros.model") / "data" / WRAP_TABLE_FILE
    with resources.as_file(path) as f, np.load(f) as z:
        keys = set(z.files) - {"alpha", "radius", "best", "low", "high", "top"}
        return WrapTable(
            np.asarray(z["alpha"], float),
            np.asarray(z["radius"], float),
            np.asarray(z["best"], float),
            {k: float(z[k]) for k in keys},
        )


def wrap_table_pressure_kpa(design: Design, object_radius_mm: float) -> float:
    """Level 4's wrap pressure tabulated over taper angle and radius (data/wrap_tables.npz),
    interpolated bilinearly in alpha and log r: microseconds, but off by up to tens of kPa
    between grid points where the best window jumps (bench/model_levels.py).
    ModelError(object_radius_mm) where level 4 found too few suckers touch it."""
    r = require_finite("object_radius_mm", object_radius_mm)
    if r <= 0:
        raise ModelError("object_radius_mm", object_radius_mm, "must be positive")
    check_covered(design)
    t = load_wrap_table()
    if design.K != 2.0 or not design.tapered or design.length_mm != 200.0:
        raise ModelError(
            "K" if design.K != 2.0 else "tapered",
            design.K if design.K != 2.0 else design.tapered,
            "the wrap table covers the paper's tapered arm at K = 2; use wrap.wrap_pressure_kpa",
        )
    a = design.alpha_deg
    if not t.alpha[0] <= a <= t.alpha[-1]:
        raise ModelError("alpha_deg", a, f"the wrap table covers [{t.alpha[0]}, {t.alpha[-1]}]")
    if not t.radius[0] <= r <= t.radius[-1]:
        raise ModelError(
            "object_radius_mm",
            object_radius_mm,
            f"the wrap table covers radii in [{t.radius[0]:g}, {t.radius[-1]:g}] mm",
        )
    i = int(np.clip(np.searchsorted(t.alpha, a) - 1, 0, len(t.alpha) - 2))
    j = int(np.clip(np.searchsorted(t.radius, r) - 1, 0, len(t.radius) - 2))
    wa = (a - t.alpha[i]) / (t.alpha[i + 1] - t.alpha[i])
    lr = np.log(t.radius)
    wr = (math.log(r) - lr[j]) / (lr[j + 1] - lr[j])
    cell = t.best[i : i + 2, j : j + 2]
    w = np.array([[(1 - wa) * (1 - wr), (1 - wa) * wr], [wa * (1 - wr), wa * wr]])
    used = w > 1e-12
    if np.any(np.isnan(cell[used])):
        row = t.best[i + int(wa >= 0.5)]
        ok = t.radius[~np.isnan(row)]
        smallest = f"objects of radius >= {ok.min():.0f} mm" if ok.size else "no object"
        raise ModelError(
            "object_radius_mm",
            object_radius_mm,
            f"cannot be held: too few suckers touch it at any pressure (level 4); this arm "
            f"holds {smallest}",
        )
    p = float(np.sum(np.where(used, cell, 0.0) * w))
    return min(p, max_pressure_kpa(design))


def curvature_fit_pressure_kpa(design: Design, object_radius_mm: float) -> float:
    """Pressure whose curvature best matches an object of this radius (least squares over the
    paper's 40 segments of the inner line: kappa_i = gain g(P) / R_o(z_i), target 1/r): the
    cheap estimate the wrap pressure once came from; it ignores where the suckers are."""
    r = require_finite("object_radius_mm", object_radius_mm)
    if r <= 0:
        raise ModelError("object_radius_mm", object_radius_mm, "must be positive")
    check_covered(design)
    t = load_table()
    i, wk = k_weights(design.K)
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
