"""Hyperelastic materials of the arm: incompressible Gent (the paper's fit) and neo-Hookean.

Energies are written in the isochoric invariant Ibar1 = J^(-2/3) I1 so the reference state is
stress-free; incompressibility is enforced separately (mean-dilatation penalty in section_fe).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from octogripper_ros.model.errors import ModelError, require_finite


@dataclass(frozen=True)
class Material:
    """Gent material W = -(mu Jm / 2) ln(1 - (I1 - 3)/Jm); ``jm=None`` means neo-Hookean."""

    mu_kpa: float = 195.0
    jm: float | None = 12.0
    name: str = "Mold Star 30 (Gent)"
    # A silicone's density. The paper bounds it: its alpha = 9 deg gripper lifted 27 N, "over
    # 24 times" its own weight, so the arm (99 cm^3 of silicone) weighs under 1.125 N, i.e.
    # under 1.15 g/cm^3; 1.1 makes it 1.07 N.
    density_g_cm3: float = 1.1

    def __post_init__(self) -> None:
        mu = require_finite("mu_kpa", self.mu_kpa)
        if not 1.0 <= mu <= 1.0e5:
            raise ModelError("mu_kpa", self.mu_kpa, "shear modulus must be in [1, 1e5] kPa")
        if not 0.1 <= require_finite("density_g_cm3", self.density_g_cm3) <= 20.0:
            raise ModelError("density_g_cm3", self.density_g_cm3, "must be in [0.1, 20] g/cm^3")
        if self.jm is not None:
            jm = require_finite("jm", self.jm)
            if not 0.5 <= jm <= 1.0e4:
                raise ModelError("jm", self.jm, "Gent locking parameter must be in [0.5, 1e4]")

    @property
    def density_kg_mm3(self) -> float:
        return self.density_g_cm3 * 1e-6

    @property
    def is_neo_hookean(self) -> bool:
        return self.jm is None

    @property
    def youngs_kpa(self) -> float:
        """Small-strain Young's modulus of an incompressible solid: E = 3 mu."""
        return 3.0 * self.mu_kpa

    def locking_stretch(self) -> float:
        """Uniaxial stretch at which I1 - 3 reaches Jm (infinite stress); inf for neo-Hookean."""
        if self.jm is None:
            return float("inf")
        # lambda^2 + 2/lambda - 3 = Jm; the largest root
        roots = np.roots([1.0, 0.0, -(3.0 + self.jm), 2.0])
        return float(np.max(roots.real))

    def uniaxial_nominal_stress_kpa(self, stretch: np.ndarray | float) -> npt.NDArray[np.float64]:
        """Uniaxial nominal stress s(lambda), the law the paper fitted (for checks and plots)."""
        lam = np.asarray(stretch, dtype=np.float64)
        if np.any(lam <= 0):
            raise ModelError("stretch", stretch, "must be positive")
        if self.jm is None:
            return self.mu_kpa * (lam - lam**-2)
        den = self.jm - lam**2 - 2.0 / lam + 3.0
        if np.any(den <= 0):
            raise ModelError("stretch", stretch, "beyond the Gent locking stretch")
        return self.mu_kpa * self.jm * (lam - lam**-2) / den

    def psi(self, ibar: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Energy psi(Ibar1)/mu and its first two derivatives (normalised by mu).

        Returns +inf energy where the Gent log argument is not positive (past locking), so a
        line search backs off instead of producing NaN.
        """
        x = ibar - 3.0
        if self.jm is None:
            return 0.5 * x, np.full_like(x, 0.5), np.zeros_like(x)
        jm = self.jm
        arg = 1.0 - x / jm
        ok = arg > 1e-12
        safe = np.where(ok, arg, 1.0)
        w = np.where(ok, -0.5 * jm * np.log(safe), np.inf)
        d1 = 0.5 / safe
        d2 = 0.5 / (jm * safe**2)
        return w, d1, d2


GENT_MOLD_STAR_30 = Material()
NEO_HOOKEAN_MOLD_STAR_30 = Material(jm=None, name="Mold Star 30 (neo-Hookean)")
