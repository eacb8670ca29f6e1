"""The shipped level-2 tables (data/section_tables.npz) and raw bilinear look-ups into them.

No input checks here beyond what the interpolation itself needs: callers go through
limits.check_pressure (the one input check every level shares) or tables (level 3).
The table holds, for the paper's section (chamber fraction 0.05, beta 120 deg, Mold Star 30
Gent) on a grid of K and P, the section answers of level 2 at the table mesh, computed by
scripts/build_model_tables.py up to where Gent locking ends each K's curve.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

import numpy as np

from octogripper_ros.model.errors import ModelError
from octogripper_ros.model.geometry import Design
from octogripper_ros.model.material import GENT_MOLD_STAR_30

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
    p_max: np.ndarray  # last pressure each K's level-2 curve reached (table building)
    h: float
    data: dict[str, np.ndarray]

    @property
    def p_end(self) -> float:
        return float(self.P[-1])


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


def check_covered(design: Design) -> None:
    """Raise ModelError naming the first design input the tables do not cover."""
    use_l2 = "use level 2 (section_fe.bend)"
    if design.material != GENT_MOLD_STAR_30:
        raise ModelError(
            "material", design.material.name, f"tables cover Mold Star 30 Gent only; {use_l2}"
        )
    if design.chamber_fraction != 0.05:
        raise ModelError(
            "chamber_fraction", design.chamber_fraction, f"tables cover 0.05 only; {use_l2}"
        )
    if design.beta_deg != 120.0:
        raise ModelError("beta_deg", design.beta_deg, f"tables cover 120 deg only; {use_l2}")
    t = load_table()
    if not t.K[0] <= design.K <= t.K[-1]:
        raise ModelError("K", design.K, f"tables cover K in [{t.K[0]}, {t.K[-1]}]")


def covers(design: Design) -> bool:
    try:
        check_covered(design)
    except ModelError:
        return False
    return True


def k_weights(K: float) -> tuple[int, float]:
    t = load_table()
    i = int(np.clip(np.searchsorted(t.K, K) - 1, 0, len(t.K) - 2))
    return i, (K - t.K[i]) / (t.K[i + 1] - t.K[i])


@lru_cache(maxsize=1)
def _row_peaks() -> tuple[np.ndarray, np.ndarray]:
    """Per K row: the pressure of the curvature peak g(P) (parabola through the three grid
    points around the largest g) and whether the row ends before its peak (table's end)."""
    t = load_table()
    peaks, at_end = np.zeros(len(t.K)), np.zeros(len(t.K), dtype=bool)
    for i in range(len(t.K)):
        n = int(np.searchsorted(t.P, t.p_max[i])) + 1
        g = t.data["g"][i, :n]
        j = int(np.argmax(g))
        if j == n - 1:  # still rising where the row ends
            peaks[i], at_end[i] = t.P[j], True
            continue
        p3, g3 = t.P[j - 1 : j + 2], g[j - 1 : j + 2]
        c = np.polyfit(p3 - p3[1], g3, 2)
        peaks[i] = p3[1] + float(np.clip(-c[1] / (2 * c[0]), -(p3[1] - p3[0]), p3[2] - p3[1]))
    return peaks, at_end


def locking_limit_kpa(K: float) -> tuple[float, bool]:
    """(pressure, ends_at_table_end): the curvature peak of the section at this K, linear in K
    between the table's rows; True when the limit is the table's end, not locking."""
    peaks, at_end = _row_peaks()
    i, wk = k_weights(K)
    p = float((1 - wk) * peaks[i] + wk * peaks[i + 1])
    end = bool(at_end[i] if wk < 0.5 else at_end[i + 1]) and p >= load_table().p_end - 1e-9
    return p, end


def section_raw(K: float, pressure_kpa: float) -> dict[str, float]:
    """Bilinear look-up of every field at (K, P); P must already be inside the table."""
    t = load_table()
    i, wk = k_weights(K)
    dp = t.P[1] - t.P[0]
    j = min(int(pressure_kpa / dp), len(t.P) - 2)
    wp = (pressure_kpa - t.P[j]) / dp
    out = {}
    for f in FIELDS:
        a = t.data[f]
        lo = a[i, j] + wp * (a[i, j + 1] - a[i, j])
        hi = a[i + 1, j] + wp * (a[i + 1, j + 1] - a[i + 1, j])
        out[f] = float(lo + wk * (hi - lo))
    return out
