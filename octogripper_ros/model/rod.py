"""Level 4: planar rod with the level-2 law, quasi-static; the scenes add contact to it.

The rod line is the arm's inner (sucker) side, the side that meets walls and objects. Its
constitutive law comes from the section model (through the level-3 tables): at pressure P the
rest rotation rate is k0(z) = gain * g * lambda_in / R_o(z) (per reference length) and the
bending stiffness B(z) = mu * s(P) * R_o(z)^4 (s = dM/db of the section at fixed P); each
segment stretches by lambda_in. Free of contact it reproduces level 3.

Unknowns are the segment headings theta (base clamped at the taper heading, turned by the
scene's mount). Every contact point of the scenes (a node of the line, the tip cap's nearest
point, a sucker face) is a sum of per-segment terms, so its Hessian in theta is diagonal: a
scene gives the points' values, gradients and diagonal second derivatives, and the rod's damped
Newton does the rest (force.py: the tip pressing on a flat surface; wrap.py: the arm on a
round object).

The arm's weight (``gravity``, a unit vector in the scene's frame) acts at each segment's
section centre, |y_inner| R_o behind the inner line: the same per-segment form, so it keeps
the Hessian diagonal too. The free arm of the bending tests carries no weight (the paper's FE
leaves it out); the rigs that ran in a laboratory carry it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from octogripper_ros.model.calibration import CURVATURE_GAIN
from octogripper_ros.model.errors import ConvergenceError, ModelError
from octogripper_ros.model.geometry import Design
from octogripper_ros.model.limits import check_pressure
from octogripper_ros.model.shape import (
    _SEG_IDX,
    N_SEGMENTS,
    SUB,
    BendResult,
    bend_from_section,
    fit_circle_curvatures,
)
from octogripper_ros.model.tables import section_at

SectionLaw = Callable[[float], dict[str, float]]
N_SEG = 60
K_N = 2.0e3  # contact penalty (N/mm): penetration ~1e-3 mm at 1 N
MAX_NEWTON = 200
ROUND_OFF = 1e-6  # residual (of the bending scale) accepted once the line search stalls
G_M_S2 = 9.81


class Rod:
    """The discretised arm at one pressure's law; scenes subclass it and add ``contact``.

    The unknowns are the n segment headings, then ``n_extra`` scene dofs (an object's
    position, say), which only the scene's contact energy sees."""

    n_extra = 0

    def __init__(
        self,
        design: Design,
        n: int,
        section_law: SectionLaw | None = None,
        turn_rad: float = 0.0,
        gravity: tuple[float, float] | None = None,
    ) -> None:
        """section_law(P) gives the section answers (tables.section_at's keys); by default
        the level-3 tables (another law: a sensitivity study, say). turn_rad turns the whole
        mount (base point and clamp heading) about the base's axis point: the scene's frame.
        gravity: the direction of g in that frame (None: weightless)."""
        self.d, self.n = design, n
        self.section = section_law or (lambda p: section_at(design, p))
        L = design.length_mm
        self.dz = L / n
        self.zj = L - self.dz * np.arange(n)  # joint j at the start (base side) of segment j
        self.z_nodes = L - self.dz * np.arange(n + 1)  # node k, base (L) to tip (0)
        self.r = design.r_o(self.zj)
        taper = -math.radians(design.alpha_deg) / 2 if design.tapered else 0.0
        self.th_clamp = taper + turn_rad
        rb = design.base_radius_mm
        self.p0 = np.array([-rb * math.sin(turn_rad), rb * math.cos(turn_rad)])
        self.g_dir: np.ndarray | None = None
        self.weight = np.zeros(n)  # N per segment
        if gravity is not None:
            g = np.asarray(gravity, dtype=float)
            if g.shape != (2,) or not abs(float(np.hypot(*g)) - 1.0) < 1e-9:
                raise ModelError("gravity", gravity, "must be a unit vector (gx, gy)")
            self.g_dir = g
            r_mid = design.r_o(self.zj - 0.5 * self.dz)
            area = math.pi * r_mid**2 * (1.0 - design.chamber_fraction)  # silicone, mm^2
            self.weight = design.material.density_kg_mm3 * G_M_S2 * area * self.dz
        self.A = np.tril(np.ones((n, n)))  # node k+1 depends on segments 0..k
        self.p_now = 0.0  # pressure of the current law (named in errors)
        self.law(0.0)

    def law(self, pressure_kpa: float) -> None:
        self.p_now = float(pressure_kpa)
        s = self.section(pressure_kpa)
        self.ell = s["lambda_inner"] * self.dz
        mu_nmm2 = self.d.material.mu_kpa * 1e-3  # kPa -> N/mm^2
        self.B = mu_nmm2 * s["bending_stiffness"] * self.r**4
        self.k0 = CURVATURE_GAIN * s["g"] * s["lambda_inner"] / self.r
        # the section centre lies |y_inner| R_o behind the inner line (ballooning moves it)
        self.centre_off = abs(s.get("y_inner", -1.0)) * self.d.r_o(self.zj - 0.5 * self.dz)
        # a penalty at least 10x the base's translational stiffness B/dz^3, so a thick
        # (large-alpha) base pressing on something still penetrates < 0.01 mm
        self.k_n = max(K_N, 10.0 * float(np.max(self.B)) / self.dz**3)

    def nodes(self, th: np.ndarray) -> np.ndarray:
        step = self.ell * np.column_stack([np.cos(th), np.sin(th)])
        return np.vstack([self.p0, self.p0 + np.cumsum(step, axis=0)])

    def node_jacobians(self, th: np.ndarray) -> tuple[np.ndarray, ...]:
        """For nodes 1..n: d x / d theta, d y / d theta, and their (diagonal) second
        derivatives, each (n nodes, n segments)."""
        sn, cs = self.ell * np.sin(th), self.ell * np.cos(th)
        return self.A * -sn, self.A * cs, self.A * -cs, self.A * -sn

    def rest_angles(self) -> np.ndarray:
        return self.th_clamp + np.cumsum(self.k0 * self.dz)

    def turns(self) -> float:
        """Turns the free arm makes at the current law."""
        return float(np.sum(self.k0 * self.dz)) / (2 * math.pi)

    def _bend_strain(self, th: np.ndarray) -> np.ndarray:
        prev = np.concatenate([[self.th_clamp], th[:-1]])
        out: np.ndarray = th - prev - self.k0 * self.dz
        return out

    def bending(self, th: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        e = self._bend_strain(th)
        c = self.B / self.dz
        g = c * e
        g[:-1] -= (c * e)[1:]
        n = self.n
        H = np.zeros((n, n))
        i = np.arange(n)
        H[i, i] = c + np.concatenate([c[1:], [0.0]])
        H[i[:-1], i[1:]] = -c[1:]
        H[i[1:], i[:-1]] = -c[1:]
        return 0.5 * float(np.sum(c * e * e)), g, H

    def gravity_energy(self, th: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        """Potential of the weight (N mm) with its gradient and (diagonal) Hessian in theta.
        Segment j's centre: the nodes before it, half of its own step, then centre_off
        behind the inner line; -w_j g . c_j summed."""
        assert self.g_dir is not None
        gx, gy = float(self.g_dir[0]), float(self.g_dir[1])
        w, ell, r = self.weight, self.ell, self.centre_off
        c, s = np.cos(th), np.sin(th)
        beyond = np.concatenate([np.cumsum(w[::-1])[::-1][1:], [0.0]])  # weight past node j+1
        lever = beyond + 0.5 * w  # what one step of segment j carries
        along = c * gx + s * gy  # g . tangent
        across = -s * gx + c * gy  # g . (sucker-side normal)
        # c_j = p0 + sum_{k<j} ell_k t_k + ell_j t_j / 2 - r_j n_j
        e = -float(np.sum(lever * ell * along)) + float(np.sum(w * r * across))
        e -= float(np.sum(w)) * float(self.p0 @ self.g_dir)
        g = -lever * ell * across - w * r * along
        h = lever * ell * along - w * r * across
        return e, g, np.diag(h)

    def energy_value(self, th: np.ndarray) -> float:
        """The rod's energy alone (what a line search needs; no derivatives)."""
        x = th[: self.n]
        e = self._bend_strain(x)
        total = 0.5 * float(np.sum(self.B / self.dz * e * e))
        if self.g_dir is not None:
            total += self.gravity_energy(x)[0]
        return total + self.contact_value(th)

    def contact_value(self, th: np.ndarray) -> float:
        c = self.contact(th)
        return 0.0 if c is None else c[0]

    def contact(self, th: np.ndarray) -> tuple[float, np.ndarray, np.ndarray] | None:
        """Contact energy, gradient and Hessian of the scene (None: free rod)."""
        return None

    def contact_summary(self, th: np.ndarray) -> str:
        return "free rod"

    def energy(self, th: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        E, g, H = self.bending(th[: self.n])
        if self.g_dir is not None:
            eg, gg, hg = self.gravity_energy(th[: self.n])
            E, g, H = E + eg, g + gg, H + hg
        if self.n_extra:
            g = np.concatenate([g, np.zeros(self.n_extra)])
            H = np.pad(H, (0, self.n_extra))
        c = self.contact(th)
        if c is not None:
            E, g, H = E + c[0], g + c[1], H + c[2]
        return E, g, H

    def limit_step(self, th: np.ndarray, d: np.ndarray) -> np.ndarray:
        """Newton step as taken (a scene may shorten it)."""
        return d

    def solve(self, th: np.ndarray) -> np.ndarray:
        """Damped Newton on the rod energy: exact Hessian, shifted until positive definite
        (a contact's geometric term can make it indefinite), Armijo backtracking."""
        scale = float(np.max(self.B / self.dz)) * (1.0 + float(np.max(np.abs(self.k0))) * self.dz)
        eye = np.eye(len(th))
        for it in range(MAX_NEWTON):
            E, g, H = self.energy(th)
            res = float(np.max(np.abs(g)))
            if res < 1e-9 * scale:
                return th
            shift = 0.0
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
                e1 = self.energy_value(th + t * d)
                if e1 <= E + 1e-4 * t * slope or abs(E - e1) < 1e-13 * max(1.0, abs(E)):
                    break
                t *= 0.5
                if t < 1e-10:
                    if res < ROUND_OFF * scale:
                        return th  # converged to round-off: no step can lower the energy
                    raise ConvergenceError(
                        "pressure_kpa", round(self.p_now, 3), self._why(th, it, res / scale)
                    )
            th = th + t * d
        if res < ROUND_OFF * scale:
            return th  # converged to round-off
        raise ConvergenceError(
            "pressure_kpa", round(self.p_now, 3), self._why(th, MAX_NEWTON, res / scale)
        )

    def _why(self, th: np.ndarray, it: int, rel_res: float) -> str:
        turns = self.turns()
        cause = (
            f"the free arm would turn {turns:.2f} times here; past about one turn it needs "
            "self-contact, not modelled"
            if turns > 0.9
            else "the contact set changes more within this load step than Newton can follow "
            "(a smaller pressure step, or the arm snapping between two shapes)"
        )
        return (
            f"no rod equilibrium: Newton stalled after {it} steps with the residual at "
            f"{rel_res:.1e} of the bending scale ({self.contact_summary(th)}); {cause}"
        )


def free_shape(design: Design, pressure_kpa: float, n_seg: int = N_SEG) -> np.ndarray:
    """Rod solution without contact (equals the level-3 shape; a check of the rod)."""
    rod = Rod(design, n_seg)
    rod.law(check_pressure(design, pressure_kpa))
    return rod.nodes(rod.solve(rod.rest_angles() * 0.5))


def bend(design: Design, pressure_kpa: float) -> BendResult:
    """Level 4 without contact: the rod's own free shape, measured like the others (its nodes
    are the measuring stations: 40 segments of SUB rod elements each)."""
    p = check_pressure(design, pressure_kpa)
    xy = free_shape(design, p, N_SEGMENTS * SUB)
    s = section_at(design, p)
    base = bend_from_section(
        design,
        p,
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
