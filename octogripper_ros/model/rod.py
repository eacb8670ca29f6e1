"""Level 4: planar rod with the level-2 law, quasi-static, with contact along the body.

The rod line is the arm's inner (sucker) side, the side that meets walls and objects. Its
constitutive law comes from the section model (through the level-3 tables): at pressure P the
rest rotation rate is k0(z) = gain * g * lambda_in / R_o(z) (per reference length) and the
bending stiffness B(z) = mu * s(P) * R_o(z)^4 (s = dM/db of the section at fixed P); each
segment stretches by lambda_in. Free of contact it reproduces level 3 exactly.

Wall scene (the seed's blocked-force setup): base clamped, a rigid wall parallel to the unbent
axis at distance d from it, on the sucker side, Coulomb friction 0.5. Contact is a stiff
penalty at every node of the body; friction is a smoothed Coulomb law on each load step's slip
with the normal force lagged and iterated (incremental-potential style); pressure is applied in
steps because friction makes the answer path-dependent.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from octogripper_ros.model.calibration import CURVATURE_GAIN
from octogripper_ros.model.errors import ConvergenceError, ModelError, require_finite
from octogripper_ros.model.geometry import Design
from octogripper_ros.model.shape import (
    _SEG_IDX,
    N_SEGMENTS,
    SUB,
    BendResult,
    bend_from_section,
    fit_circle_curvatures,
)
from octogripper_ros.model.tables import section_at

N_SEG = 60
K_N = 2.0e3  # contact penalty (N/mm per node): wall penetration ~1e-3 mm at 1 N
FRICTION = 0.5
EPS_SLIP = 1e-3  # mm: slip below this is treated as sticking (smoothed Coulomb law)
_Fric = tuple[np.ndarray, np.ndarray]  # (node x at the step's start, mu * lagged normal force)


@dataclass(frozen=True)
class RodResult:
    pressure_kpa: float
    force_n: float  # total normal force on the wall
    friction_n: float  # total tangential force on the wall (indicative, see wall_force)
    xy_mm: np.ndarray  # (N_SEG + 1, 2) inner line, base to tip (frame of shape.py)
    contact: np.ndarray  # bool per node: touching the wall
    tip_xy_mm: tuple[float, float]


class _Rod:
    def __init__(self, design: Design, n: int) -> None:
        self.d, self.n = design, n
        L = design.length_mm
        self.dz = L / n
        self.zj = L - self.dz * np.arange(n)  # joint j at the start (base side) of segment j
        self.r = design.r_o(self.zj)
        self.th_clamp = -math.radians(design.alpha_deg) / 2 if design.tapered else 0.0
        self.p0 = np.array([0.0, design.base_radius_mm])
        self.A = np.tril(np.ones((n, n)))  # node k+1 depends on segments 0..k
        self.p_now = 0.0  # pressure of the current law (named in errors)
        self.x_prev = np.zeros(n)  # node x at the start of the last load step (friction)
        self.law(0.0)

    def law(self, pressure_kpa: float) -> None:
        self.p_now = float(pressure_kpa)
        s = section_at(self.d, pressure_kpa)
        self.ell = s["lambda_inner"] * self.dz
        mu_nmm2 = self.d.material.mu_kpa * 1e-3  # kPa -> N/mm^2
        self.B = mu_nmm2 * s["bending_stiffness"] * self.r**4
        self.k0 = CURVATURE_GAIN * s["g"] * s["lambda_inner"] / self.r

    def nodes(self, th: np.ndarray) -> np.ndarray:
        step = self.ell * np.column_stack([np.cos(th), np.sin(th)])
        return np.vstack([self.p0, self.p0 + np.cumsum(step, axis=0)])

    def rest_angles(self) -> np.ndarray:
        return self.th_clamp + np.cumsum(self.k0 * self.dz)

    def energy(self, th: np.ndarray, wall: float | None, fric: _Fric | None):
        prev = np.concatenate([[self.th_clamp], th[:-1]])
        e = th - prev - self.k0 * self.dz
        c = self.B / self.dz
        E = 0.5 * float(np.sum(c * e * e))
        g = c * e
        g[:-1] -= (c * e)[1:]
        H = np.diag(c + np.concatenate([c[1:], [0.0]])) - np.diag(c[1:], 1) - np.diag(c[1:], -1)
        if wall is None:
            return E, g, H
        xy = self.nodes(th)[1:]
        sn, cs = np.sin(th), np.cos(th)
        pen = np.maximum(xy[:, 1] - wall, 0.0)
        act = pen > 0
        Jy = self.A * (self.ell * cs)[None, :]
        Jx = self.A * (-self.ell * sn)[None, :]
        E += 0.5 * K_N * float(np.sum(pen**2))
        g += K_N * Jy.T @ pen
        H += K_N * (Jy[act].T @ Jy[act]) + np.diag(K_N * (self.A.T @ pen) * (-self.ell * sn))
        if fric is not None:  # lagged-normal smooth Coulomb friction on this step's slip
            x_prev, mun = fric
            d = xy[:, 0] - x_prev
            root = np.sqrt(d * d + EPS_SLIP**2)
            E += float(np.sum(mun * (root - EPS_SLIP)))
            w1 = mun * d / root
            w2 = mun * EPS_SLIP**2 / root**3
            g += Jx.T @ w1
            H += (Jx.T * w2) @ Jx + np.diag((self.A.T @ w1) * (-self.ell * cs))
        return E, g, H

    def limit_step(self, th: np.ndarray, d: np.ndarray) -> np.ndarray:
        """Newton step as taken (a subclass may shorten it; the wall takes it whole)."""
        return d

    def solve(self, th: np.ndarray, wall: float | None, fric: _Fric | None) -> np.ndarray:
        """Damped Newton on the rod energy: exact Hessian, shifted until positive definite
        (the contact's geometric term can make it indefinite), Armijo backtracking."""
        scale = float(np.max(self.B / self.dz)) * (1.0 + float(np.max(np.abs(self.k0))) * self.dz)
        for _ in range(200):
            E, g, H = self.energy(th, wall, fric)
            if np.max(np.abs(g)) < 1e-9 * scale:
                return th
            shift = 0.0
            eye = np.eye(self.n)
            while True:
                try:
                    c = np.linalg.cholesky(H + shift * eye)
                    break
                except np.linalg.LinAlgError:
                    shift = max(2.0 * shift, 1e-8 * scale)
            d = self.limit_step(th, -np.linalg.solve(c.T, np.linalg.solve(c, g)))
            slope = float(g @ d)
            t = 1.0
            while True:
                e1 = self.energy(th + t * d, wall, fric)[0]
                if e1 <= E + 1e-4 * t * slope or abs(E - e1) < 1e-13 * max(1.0, abs(E)):
                    break
                t *= 0.5
                if t < 1e-10:
                    raise ConvergenceError(
                        "pressure_kpa", round(self.p_now, 3), "rod equilibrium: line search failed"
                    )
            th = th + t * d
        raise ConvergenceError(
            "pressure_kpa", round(self.p_now, 3), "rod equilibrium not found in 200 Newton steps"
        )


def wall_force(
    design: Design,
    pressure_kpa: float | list[float],
    distance_mm: float = 30.0,
    friction: float = FRICTION,
    n_seg: int = N_SEG,
    steps_per_100kpa: int = 50,
) -> list[RodResult]:
    """Blocked force on the wall at each pressure (one loading path from 0, ascending).

    steps_per_100kpa sets the load step once the arm touches the wall (friction makes the
    answer path-dependent): the normal force changes by ~1 % between 20 and 200 steps; the
    tangential (friction) force is indicative only, it depends on the slip of the last step.
    """
    d_w = require_finite("distance_mm", distance_mm)
    if d_w <= design.base_radius_mm:
        raise ModelError(
            "distance_mm",
            distance_mm,
            f"the wall cuts the arm (base radius {design.base_radius_mm:.1f} mm)",
        )
    if not 0.0 <= require_finite("friction", friction) <= 2.0:
        raise ModelError("friction", friction, "Coulomb coefficient must be in [0, 2]")
    if not 10 <= n_seg <= 400:
        raise ModelError("n_seg", n_seg, "rod segments must be in [10, 400]")
    targets = np.atleast_1d(np.asarray(pressure_kpa, dtype=float))
    if np.any(np.diff(targets) < 0) or np.any(targets < 0):
        raise ModelError("pressure_kpa", pressure_kpa, "pressures must be >= 0 and ascending")
    rod = _Rod(design, n_seg)
    th = rod.rest_angles()
    rod.x_prev = rod.nodes(th)[1:, 0]
    out, p = [], 0.0
    mun = np.zeros(n_seg)
    for target in targets:
        while p < target - 1e-9:
            # no contact, no path dependence: coarse steps until the arm first touches; then
            # friction needs fine ones (the answer converges as the steps shrink)
            fine = bool(np.any(mun > 0)) and friction > 0
            p = min(p + 100.0 / (steps_per_100kpa if fine else 10), float(target))
            rod.law(p)
            th, mun = _step(rod, th, d_w, friction)
        p = float(target)
        out.append(_result(rod, th, d_w, target, mun))
    return out


def _step(rod: _Rod, th: np.ndarray, wall: float, mu_f: float) -> tuple[np.ndarray, np.ndarray]:
    """One load step: friction opposes this step's slip with the normal force lagged from the
    last iterate (a smooth Coulomb law); a few passes make the normal force consistent."""
    x_prev = rod.nodes(th)[1:, 0]
    mun = mu_f * K_N * np.maximum(rod.nodes(th)[1:, 1] - wall, 0.0)
    for _ in range(12):
        th = rod.solve(th, wall, (x_prev, mun) if mu_f > 0 and np.any(mun > 0) else None)
        new = mu_f * K_N * np.maximum(rod.nodes(th)[1:, 1] - wall, 0.0)
        done = np.max(np.abs(new - mun)) <= 1e-3 * (1e-3 + float(np.max(new)))
        mun = new
        if done or mu_f == 0:
            break
    rod.x_prev = x_prev
    return th, mun


def _result(rod: _Rod, th: np.ndarray, wall: float, p: float, mun: np.ndarray) -> RodResult:
    xy = rod.nodes(th)
    pen = np.maximum(xy[1:, 1] - wall, 0.0)
    d = xy[1:, 0] - rod.x_prev
    ft = float(np.sum(mun * d / np.sqrt(d * d + EPS_SLIP**2)))
    force = float(K_N * np.sum(pen))
    if not math.isfinite(force):
        raise ConvergenceError("pressure_kpa", p, "non-finite wall force")
    return RodResult(
        float(p),
        force,
        ft,
        xy,
        np.concatenate([[False], pen > 0]),
        (float(xy[-1, 0]), float(xy[-1, 1])),
    )


def free_shape(design: Design, pressure_kpa: float, n_seg: int = N_SEG) -> np.ndarray:
    """Rod solution without contact (equals the level-3 shape; a check of the rod)."""
    rod = _Rod(design, n_seg)
    rod.law(float(pressure_kpa))
    return rod.nodes(rod.solve(rod.rest_angles() * 0.5, None, None))


def bend(design: Design, pressure_kpa: float) -> BendResult:
    """Level 4 without contact: the rod's own free shape, measured like the others (its nodes
    are the measuring stations: 40 segments of SUB rod elements each)."""
    xy = free_shape(design, pressure_kpa, N_SEGMENTS * SUB)
    s = section_at(design, pressure_kpa)
    base = bend_from_section(
        design,
        pressure_kpa,
        s["g"],
        s["lambda_inner"],
        s["cavity_volume_ratio"],
        level=4,
        gain=CURVATURE_GAIN,
    )
    seg_k = fit_circle_curvatures(xy[_SEG_IDX])
    return replace(
        base,
        segment_kappa_per_mm=seg_k,
        kappa_min=float(seg_k.min()),
        kappa_avg=float(seg_k.mean()),
        kappa_max=float(seg_k.max()),
        tip_xy_mm=(float(xy[-1, 0]), float(xy[-1, 1])),
        inner_line_xy_mm=xy,
    )
