"""Geometry of the paper's tapered arm (actuator geometry, suckers): radii along z, chamber,
suckers.

z is measured from the tip (0 < z < L). The chamber is an annular sector of angle beta between
R_m and R_i, centred on the +y side of the section (the side that lengthens, so the arm bends
toward -y, the sucker side). Every section is the same shape up to the scale R_o(z).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from octogripper_ros.model.errors import ModelError, require_finite
from octogripper_ros.model.material import GENT_MOLD_STAR_30, Material

ALPHA_MAX_DEG = 30.0  # beyond this the "slender arm" assumption is absurd (base radius > 57 mm)
K_MAX = 6.0  # skin wall thinner than R_o/6 is outside what was studied (1.75..3) and meshed
# What the paper studied: taper angles 3-13.5 deg in 1.5 deg steps (octopus arms measured
# 2.95-13.3 deg across 10 species), chamber placements K = 1.75-3. Outside, answers are
# extrapolated (answered, with a warning: study_warnings).
STUDY_ALPHA_DEG = (3.0, 13.5)
STUDY_K = (1.75, 3.0)


def unit_section(K: float, chamber_fraction: float, beta_deg: float) -> tuple[float, float]:
    """Chamber radii (R_m, R_i) of the section scaled to R_o = 1; raises if infeasible."""
    if not K > 1.0:
        raise ModelError("K", K, "chamber placement K = R_o/(R_o - R_i) must be > 1")
    r_i = (K - 1.0) / K
    beta = math.radians(beta_deg)
    # sector area (beta/2)(R_i^2 - R_m^2) = fraction * pi * R_o^2 fixes R_m
    r_m2 = r_i**2 - 2.0 * chamber_fraction * math.pi / beta
    if r_m2 <= 0.0:
        k_min = 1.0 / (1.0 - math.sqrt(2.0 * chamber_fraction * math.pi / beta))
        raise ModelError(
            "K",
            K,
            f"chamber does not fit inside R_i at this K; need K > {k_min:.3f} "
            f"for chamber_fraction={chamber_fraction}, beta_deg={beta_deg}",
        )
    return math.sqrt(r_m2), r_i


@dataclass(frozen=True)
class Design:
    """One arm design. ``tapered=False`` is the cylindrical counterpart (radius R_o(L))."""

    alpha_deg: float
    K: float = 2.0
    chamber_fraction: float = 0.05
    beta_deg: float = 120.0
    length_mm: float = 200.0
    tip_radius_mm: float = 4.2
    tapered: bool = True
    material: Material = field(default=GENT_MOLD_STAR_30)

    def __post_init__(self) -> None:
        a = require_finite("alpha_deg", self.alpha_deg)
        if not 0.0 <= a <= ALPHA_MAX_DEG:
            raise ModelError(
                "alpha_deg", self.alpha_deg, f"taper angle must be in [0, {ALPHA_MAX_DEG}] deg"
            )
        k = require_finite("K", self.K)
        if k > K_MAX:
            raise ModelError("K", self.K, f"chamber placement K must be <= {K_MAX}")
        f = require_finite("chamber_fraction", self.chamber_fraction)
        if not 0.0 < f < 0.5:
            raise ModelError("chamber_fraction", self.chamber_fraction, "must be in (0, 0.5)")
        b = require_finite("beta_deg", self.beta_deg)
        if not 0.0 < b < 360.0:
            raise ModelError("beta_deg", self.beta_deg, "chamber sweep must be in (0, 360) deg")
        if not 1.0 <= require_finite("length_mm", self.length_mm) <= 5000.0:
            raise ModelError("length_mm", self.length_mm, "must be in [1, 5000] mm")
        if not 0.1 <= require_finite("tip_radius_mm", self.tip_radius_mm) <= 500.0:
            raise ModelError("tip_radius_mm", self.tip_radius_mm, "must be in [0.1, 500] mm")
        unit_section(k, f, b)  # raises if the chamber does not fit (K too close to 1)

    # --- radii along the arm -------------------------------------------------------------
    @property
    def half_tan(self) -> float:
        return math.tan(math.radians(self.alpha_deg) / 2.0)

    @property
    def base_radius_mm(self) -> float:
        """R_o(L): the tapered arm's base radius, also the cylindrical counterpart's radius."""
        return self.tip_radius_mm + self.length_mm * self.half_tan

    def r_o(self, z_mm: np.ndarray | float) -> npt.NDArray[np.float64]:
        """Outer radius R_o(z) in mm (z from the tip)."""
        z = np.asarray(z_mm, dtype=np.float64)
        if not self.tapered:
            return np.full_like(z, self.base_radius_mm)
        return self.tip_radius_mm + z * self.half_tan

    def unit_chamber(self) -> tuple[float, float]:
        """(R_m, R_i) / R_o, the same at every z."""
        return unit_section(self.K, self.chamber_fraction, self.beta_deg)

    def r_i(self, z_mm: np.ndarray | float) -> npt.NDArray[np.float64]:
        return self.unit_chamber()[1] * self.r_o(z_mm)

    def r_m(self, z_mm: np.ndarray | float) -> npt.NDArray[np.float64]:
        return self.unit_chamber()[0] * self.r_o(z_mm)

    def outer_area_mm2(self, z_mm: np.ndarray | float) -> npt.NDArray[np.float64]:
        return math.pi * self.r_o(z_mm) ** 2

    def chamber_area_mm2(self, z_mm: np.ndarray | float) -> npt.NDArray[np.float64]:
        r_m, r_i = self.r_m(z_mm), self.r_i(z_mm)
        return 0.5 * math.radians(self.beta_deg) * (r_i**2 - r_m**2)

    def mean_inverse_radius_per_mm(self) -> float:
        """Mean of 1/R_o(z) over 0 < z < L (what an average of kappa = g/R_o comes to)."""
        t = self.half_tan if self.tapered else 0.0
        if t * self.length_mm < 1e-9 * self.tip_radius_mm:
            return 1.0 / float(self.r_o(0.0)) if self.tapered else 1.0 / self.base_radius_mm
        return math.log(self.base_radius_mm / self.tip_radius_mm) / (t * self.length_mm)


def study_warnings(design: Design) -> list[str]:
    """What about this design lies outside the paper's study (empty if nothing): the answer
    is then extrapolated, from a model validated only inside it."""
    out = []
    lo, hi = STUDY_ALPHA_DEG
    if design.tapered and not lo <= design.alpha_deg <= hi:
        out.append(
            f"alpha_deg={design.alpha_deg:g}: outside the paper's study ({lo:g}-{hi:g} deg; "
            "octopus arms measure 2.95-13.3 deg): the answer is extrapolated"
        )
    k_lo, k_hi = STUDY_K
    if not k_lo <= design.K <= k_hi:
        out.append(
            f"K={design.K:g}: outside the paper's study ({k_lo:g}-{k_hi:g}): the answer is "
            "extrapolated"
        )
    return out


def chamber_volume_mm3(design: Design) -> float:
    """Undeformed chamber volume of the whole arm, integral of S_i(z) over 0 < z < L (mm^3)."""
    f, L = design.chamber_fraction, design.length_mm
    if not design.tapered or design.half_tan == 0.0:
        return f * math.pi * float(design.r_o(0.0)) ** 2 * L
    t, r0 = design.half_tan, design.tip_radius_mm
    return f * math.pi * ((r0 + L * t) ** 3 - r0**3) / (3.0 * t)


@dataclass(frozen=True)
class SuckerLayout:
    """Sucker centres and sizes (mm). ``active`` marks those on the vacuum channel."""

    z_mm: np.ndarray
    x_mm: np.ndarray
    outer_diameter_mm: np.ndarray
    infundibulum_height_mm: np.ndarray
    inner_diameter_mm: np.ndarray
    active: np.ndarray


def sucker_layout(design: Design) -> SuckerLayout:
    """The paper's sucker layout (17 tapered, or 14 equal-area cylindrical ones)."""
    L, half = design.length_mm, math.radians(design.alpha_deg) / 2.0
    tapered = Design(**{**design.__dict__, "tapered": True})
    rl = tapered.base_radius_mm
    c = rl * math.cos(half)
    j = np.arange(1, 18, dtype=float)
    z = L + c * j**2 / 100.0 - 17.0 * c * j / 25.0 - 29.0 * c / 50.0
    z[0] = L - 5.0 * c / 4.0
    x = (
        design.tip_radius_mm
        + z * math.tan(half)
        + 9.0 * rl / (25.0 * math.cos(half))
        - 3.0 * rl * j / (200.0 * math.cos(half))
    )
    d = tapered.r_o(z)  # d_j = R_o(z_j), numerically in mm
    if design.tapered:
        active = np.arange(17) < 14  # the 14 largest (nearest the base) share the vacuum line
        return SuckerLayout(z, x, d, d / 4.0, d / 2.0, active)
    d_eq = math.sqrt(float(np.sum(d**2)) / 14.0)  # same total suction area
    jj = np.arange(1, 15, dtype=float)
    zc = z[:14] - 0.6 * rl * (jj - 1.0)
    zc[0] = z[0]
    dc = np.full(14, d_eq)
    return SuckerLayout(
        zc, np.full(14, 67.0 * rl / 50.0), dc, dc / 4.0, dc / 2.0, np.ones(14, dtype=bool)
    )
