"""Level 3 of the suckers' hold: the level-4 flat pull-off (pulloff.pull_off) tabulated over the
taper angle, for the simulated board (one peel costs 10-60 s; a look-up, microseconds).

data/pulloff_tables.npz (scripts/build_model_tables.py --pulloff) holds the predicted peak
pull-off at -80 kPa on a flat smooth surface of the paper's tapered arm (K = 2) on a grid of
taper angles, with the constants it depends on (checked on load by the tests). Linear in alpha
between grid points; a design the table does not cover is computed (pulloff.pull_off) once.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

import numpy as np

from octogripper_ros.model.calibration import CURVATURE_GAIN
from octogripper_ros.model.geometry import Design
from octogripper_ros.model.pulloff import pull_off
from octogripper_ros.model.rod import N_SEG
from octogripper_ros.model.suckers import LINE_VACUUM_KPA, SUCKER_E_KPA

PULLOFF_TABLE_FILE = "pulloff_tables.npz"
PULLOFF_VERSION = 1  # bump when the peel changes in a way model_constants() does not show


def model_constants() -> dict[str, float]:
    """What the table depends on (stored with it)."""
    return {
        "sucker_e_kpa": SUCKER_E_KPA,
        "vacuum_kpa": LINE_VACUUM_KPA,
        "n_seg": float(N_SEG),
        "gain": CURVATURE_GAIN,
        "density_g_cm3": Design(0.0).material.density_g_cm3,
        "version": float(PULLOFF_VERSION),
    }


@dataclass(frozen=True)
class PullOffTable:
    alpha: np.ndarray
    force_n: np.ndarray  # peak pull-off beyond the arm's weight, flat smooth, -80 kPa
    constants: dict[str, float]


@lru_cache(maxsize=1)
def load_pulloff_table() -> PullOffTable:
    path = resources.files("octogripper_ros.model") / "data" / PULLOFF_TABLE_FILE
    with resources.as_file(path) as f, np.load(f) as z:
        keys = set(z.files) - {"alpha", "force_n"}
        return PullOffTable(
            np.asarray(z["alpha"], float),
            np.asarray(z["force_n"], float),
            {k: float(z[k]) for k in keys},
        )


def _covered(design: Design) -> bool:
    t = load_pulloff_table()
    return (
        design.tapered
        and design == Design(design.alpha_deg)
        and t.alpha[0] <= design.alpha_deg <= t.alpha[-1]
    )


def flat_pull_off_n(design: Design) -> float:
    """The predicted flat, smooth pull-off at -80 kPa (N): the table where it covers the
    design (the paper's tapered arm at K = 2), else level 4 itself (once per design)."""
    if _covered(design):
        t = load_pulloff_table()
        i = int(np.clip(np.searchsorted(t.alpha, design.alpha_deg) - 1, 0, len(t.alpha) - 2))
        if np.all(np.isfinite(t.force_n[i : i + 2])):  # NaN: level 4 had no answer there
            return float(np.interp(design.alpha_deg, t.alpha, t.force_n))
    return _computed(design)


@lru_cache(maxsize=16)
def _computed(design: Design) -> float:
    return pull_off(design).peak_n
