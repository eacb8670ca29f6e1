"""Level 4: planar rod with the level-2 law, quasi-static, with contact along the body.

The rod line is the arm's inner (sucker) side, the side that meets walls and objects. Its
constitutive law comes from the section model (through the level-3 tables): at pressure P the
rest rotation rate is k0(z) = gain * g * lambda_in / R_o(z) (per reference length) and the
bending stiffness B(z) = mu * s(P) * R_o(z)^4 (s = dM/db of the section at fixed P); each
segment stretches by lambda_in. Free of contact it reproduces level 3 exactly.

Wall scene (the seed's blocked-force setup): base clamped, a rigid wall parallel to the unbent
axis at distance d from it, on the sucker side, Coulomb friction 0.5. Contact is a stiff
penalty at every node of the body, friction a stick spring with return mapping; pressure is
applied in steps because friction makes the answer path-dependent.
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


@dataclass(frozen=True)
class RodResult:
    pressure_kpa: float
    force_n: float  # total normal force on the wall
    friction_n: float  # total tangential force on the wall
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

    def law(self, pressure_kpa: float) -> None:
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

    def energy(self, th: np.ndarray, wall: float | None, anchors: dict[int, float]):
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
        if anchors:
            idx = np.fromiter(anchors, int)
            dx = xy[idx, 0] - np.fromiter(anchors.values(), float)
            E += 0.5 * K_N * float(np.sum(dx**2))
            g += K_N * Jx[idx].T @ dx
            w = np.zeros(self.n)
            np.add.at(w, idx, dx)
            H += K_N * (Jx[idx].T @ Jx[idx]) + np.diag(K_N * (self.A.T @ w) * (-self.ell * cs))
        return E, g, H

    def solve(self, th: np.ndarray, wall: float | None, anchors: dict[int, float]) -> np.ndarray:
        """Damped Newton on the rod energy: exact Hessian, shifted until positive definite
        (the contact's geometric term can make it indefinite), Armijo backtracking."""
        scale = float(np.max(self.B / self.dz)) * (1.0 + float(np.max(np.abs(self.k0))) * self.dz)
        for _ in range(200):
            E, g, H = self.energy(th, wall, anchors)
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
            d = -np.linalg.solve(c.T, np.linalg.solve(c, g))
            slope = float(g @ d)
            t = 1.0
            while True:
                e1 = self.energy(th + t * d, wall, anchors)[0]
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
    steps_per_100kpa: int = 100,
) -> list[RodResult]:
    """Blocked force on the wall at each pressure (one loading path from 0, ascending).

    steps_per_100kpa sets the load step once the arm touches the wall (friction makes the
    answer path-dependent; at 100 the force is within ~5 % of the step -> 0 limit).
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
    rod.p_now = 0.0
    rod.law(0.0)
    th = rod.rest_angles()
    anchors: dict[int, float] = {}
    out, p = [], 0.0
    for target in targets:
        while p < target - 1e-9:
            # no contact, no path dependence: coarse steps until the arm first touches; then
            # the stick/slip history needs fine ones (answers converge as steps shrink)
            fine = bool(anchors) or friction == 0.0
            dp = 100.0 / (steps_per_100kpa if fine and friction > 0 else 10)
            p = min(p + dp, float(target))
            rod.p_now = p
            rod.law(p)
            th = _friction_solve(rod, th, d_w, anchors, friction)
        p = float(target)
        out.append(_result(rod, th, d_w, anchors, target))
    return out


def _friction_solve(
    rod: _Rod, th: np.ndarray, wall: float, anchors: dict[int, float], mu_f: float
) -> np.ndarray:
    """Solve with stick springs, then return-map: slipping nodes move their anchors."""
    for _ in range(30):
        th = rod.solve(th, wall, anchors if mu_f > 0 else {})
        xy = rod.nodes(th)[1:]
        pen = np.maximum(xy[:, 1] - wall, 0.0)
        changed = False
        for k in list(anchors):
            if pen[k] <= 0:
                del anchors[k]  # lift-off
                changed = True
        for k in np.flatnonzero(pen > 0):
            if k not in anchors:
                # a new contact sticks where it lands: the stick spring is unstretched there,
                # so the equilibrium is unchanged and needs no re-solve
                anchors[int(k)] = float(xy[k, 0])
                continue
            ft = K_N * (xy[k, 0] - anchors[k])
            limit = mu_f * K_N * pen[k]
            if abs(ft) > limit * (1 + 1e-6):
                anchors[int(k)] = float(xy[k, 0] - math.copysign(limit, ft) / K_N)
                changed = True
        if not changed or mu_f == 0:
            return th
    return th  # stick/slip pattern settled to within the spring regularisation


def _result(
    rod: _Rod, th: np.ndarray, wall: float, anchors: dict[int, float], p: float
) -> RodResult:
    xy = rod.nodes(th)
    pen = np.maximum(xy[1:, 1] - wall, 0.0)
    ft = sum(K_N * (xy[k + 1, 0] - a) for k, a in anchors.items())
    force = float(K_N * np.sum(pen))
    if not math.isfinite(force):
        raise ConvergenceError("pressure_kpa", p, "non-finite wall force")
    return RodResult(
        float(p),
        force,
        float(ft),
        xy,
        np.concatenate([[False], pen > 0]),
        (float(xy[-1, 0]), float(xy[-1, 1])),
    )


def free_shape(design: Design, pressure_kpa: float, n_seg: int = N_SEG) -> np.ndarray:
    """Rod solution without contact (equals the level-3 shape; a check of the rod)."""
    rod = _Rod(design, n_seg)
    rod.p_now = float(pressure_kpa)
    rod.law(float(pressure_kpa))
    return rod.nodes(rod.solve(rod.rest_angles() * 0.5, None, {}))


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
