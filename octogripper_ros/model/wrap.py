"""Level 4 wrap: the rod of rod.py inflating against a rigid circular object.

Scene (the wall scene's conventions): base clamped at its taper heading, frame of shape.py, the
rod line is the inner (sucker) side. A rigid disc of radius r touches the unbent inner line at
arc length ``touch_mm`` from the base (default 20 mm, a tenth of the seed's arm: the object
pushed against the arm near its root), its centre on the inner-side normal there, so at 0 kPa
the straight arm is tangent to it and inflation curls the arm around it. (At touch_mm = 0 the
clamp's moment would be reacted by the first node alone: a force that grows as the segments
shrink; 20 mm of free arm keeps the forces mesh-converged, ~3 % between 60 and 120 segments.)

Contact is the wall's stiff node penalty (K_N, or 10 B_max / dz^3 where the base is stiffer) on
the circle, frictionless (no slip history), with the rod's own law and damped Newton. Pressure
is continued in STEP_KPA steps (halved where Newton needs it) and no Newton step may move a node
more than 2 mm, so the solve follows one branch and cannot jump the arm across the disc (which a
node penalty would not see). Only the nodes see the disc: a segment's chord may dip into it by
its sagitta ell^2 / (8 r) (0.05 mm for 3.3 mm segments on r = 30 mm). No self-contact: an arm
curling past one full turn would pass through itself.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from octogripper_ros.model.errors import ConvergenceError, ModelError, require_finite
from octogripper_ros.model.geometry import Design
from octogripper_ros.model.rod import K_N, N_SEG, _Rod
from octogripper_ros.model.tables import max_pressure_kpa

TOUCH_MM = 20.0  # mm from the base where the object touches the unbent inner line
STEP_KPA = 5.0  # continuation step
WRAP_SHARE = 0.9  # wrap pressure: where the contact length reaches this share of its max
MIN_FRACTION = 0.1  # an object the arm lies on over less than this is not wrapped
_Disc = tuple[float, float, float]  # centre x, centre y, radius (mm)


@dataclass(frozen=True)
class WrapResult:
    pressure_kpa: float
    contact: np.ndarray  # bool per node (N_SEG + 1), base to tip: touching the object
    contact_length_mm: float  # deformed length of the segments with both ends touching
    contact_fraction: float  # contact_length_mm / deformed arm length
    wrap_angle_deg: float  # angle of the object covered by those segments
    normal_force_n: float  # sum of the contact forces' magnitudes
    resultant_n: tuple[float, float]  # resultant force of the arm on the object (x, y)
    max_penetration_mm: float  # deepest node inside the disc (penalty contact)
    xy_mm: np.ndarray  # (N_SEG + 1, 2) inner line, base to tip
    centre_mm: tuple[float, float]
    object_radius_mm: float


class _WrapRod(_Rod):
    """The rod with a disc instead of a wall (same law, same damped Newton, but no Newton
    step moves a node further than max_move (mm): a long step could jump the arm across the
    disc, where the node penalty sees no penetration)."""

    max_move = 2.0  # mm

    def law(self, pressure_kpa: float) -> None:
        super().law(pressure_kpa)
        # penalty at least 10x the base's translational bending stiffness B/dz^3, so a thick
        # (large-alpha) base pressing on the object still penetrates < 0.01 mm
        self.k_n = max(K_N, 10.0 * float(np.max(self.B)) / self.dz**3)

    def limit_step(self, th: np.ndarray, d: np.ndarray) -> np.ndarray:
        step = self.ell * np.column_stack([-np.sin(th), np.cos(th)]) * d[:, None]
        move = float(np.max(np.hypot(*np.cumsum(step, axis=0).T)))
        return d if move <= self.max_move else d * (self.max_move / move)

    def energy(self, th: np.ndarray, disc: _Disc | None, fric: None = None):  # type: ignore[override]
        E, g, H = super().energy(th, None, None)
        if disc is None:
            return E, g, H
        cx, cy, r = disc
        xy = self.nodes(th)[1:]
        v = xy - np.array([cx, cy])
        rho = np.hypot(v[:, 0], v[:, 1])
        pen = r - rho
        act = pen > 0
        if not np.any(act):
            return E, g, H
        pen, rho, u = pen[act], rho[act], v[act] / rho[act, None]
        A = self.A[act]
        sn, cs = np.sin(th), np.cos(th)
        Jx = A * (-self.ell * sn)[None, :]
        Jy = A * (self.ell * cs)[None, :]
        G = u[:, :1] * Jx + u[:, 1:] * Jy  # d rho_k / d theta_j
        E += 0.5 * self.k_n * float(np.sum(pen * pen))
        g -= self.k_n * G.T @ pen
        w = self.k_n * pen / rho
        curv = (Jx.T * w) @ Jx + (Jy.T * w) @ Jy - (G.T * w) @ G
        d2x = A * (-self.ell * (u[:, :1] * cs[None, :] + u[:, 1:] * sn[None, :]))
        H += self.k_n * (G.T @ G) - curv - np.diag(self.k_n * (pen @ d2x))
        return E, g, H


def _disc(design: Design, r: float, touch_mm: float) -> _Disc:
    th = -math.radians(design.alpha_deg) / 2 if design.tapered else 0.0
    px, py = touch_mm * math.cos(th), design.base_radius_mm + touch_mm * math.sin(th)
    return (px - r * math.sin(th), py + r * math.cos(th), r)


def _check(design: Design, object_radius_mm: float, touch_mm: float) -> tuple[float, float]:
    r = require_finite("object_radius_mm", object_radius_mm)
    if r <= 0:
        raise ModelError("object_radius_mm", object_radius_mm, "must be positive")
    if r > 1e4:
        raise ModelError("object_radius_mm", object_radius_mm, "must be <= 1e4 mm (a wall)")
    t = require_finite("touch_mm", touch_mm)
    if not 0.0 <= t <= 0.9 * design.length_mm:
        raise ModelError(
            "touch_mm",
            touch_mm,
            f"the object must touch the arm within [0, {0.9 * design.length_mm:.0f}] mm "
            "of its base, or the arm cannot reach around it",
        )
    return r, t


def wrap_contact(
    design: Design,
    pressures_kpa: float | list[float],
    object_radius_mm: float,
    touch_mm: float = TOUCH_MM,
    n_seg: int = N_SEG,
) -> list[WrapResult]:
    """The arm wrapping a disc at each pressure (one loading path from 0, ascending)."""
    r, t = _check(design, object_radius_mm, touch_mm)
    if not 10 <= n_seg <= 400:
        raise ModelError("n_seg", n_seg, "rod segments must be in [10, 400]")
    targets = np.atleast_1d(np.asarray(pressures_kpa, dtype=float))
    if not np.all(np.isfinite(targets)):
        raise ModelError("pressure_kpa", pressures_kpa, "must be finite")
    if np.any(np.diff(targets) < 0) or np.any(targets < 0):
        raise ModelError("pressure_kpa", pressures_kpa, "pressures must be >= 0 and ascending")
    pmax = max_pressure_kpa(design)
    if targets.size and targets[-1] > pmax:
        raise ModelError("pressure_kpa", float(targets[-1]), f"must be <= {pmax:.0f} kPa")
    disc = _disc(design, r, t)
    rod = _WrapRod(design, n_seg)
    th = rod.rest_angles()
    out, p = [], 0.0
    for target in targets:
        step = STEP_KPA
        while p < target - 1e-9 or p == 0.0:
            p_try = min(p + step, float(target))
            rod.law(p_try)
            try:
                th = rod.solve(th, disc, None)  # type: ignore[arg-type]
            except ConvergenceError:
                # a slender arm curling fast needs more capped Newton steps than one step
                # allows: halve the pressure step (down to STEP_KPA / 64), then grow it back
                if step <= STEP_KPA / 64:
                    turns = float(np.sum(rod.k0 * rod.dz)) / (2 * math.pi)
                    raise ConvergenceError(
                        "pressure_kpa",
                        round(p_try, 3),
                        f"no rod equilibrium on the object (the free arm would turn {turns:.2f} "
                        "times here; past about one turn it needs self-contact, not modelled)",
                    ) from None
                step /= 2.0
                continue
            p, step = p_try, min(2.0 * step, STEP_KPA)
            if p == 0.0:
                break
        out.append(_result(rod, th, disc, float(target)))
    return out


def _result(rod: _WrapRod, th: np.ndarray, disc: _Disc, p: float) -> WrapResult:
    cx, cy, r = disc
    xy = rod.nodes(th)
    v = xy - np.array([cx, cy])
    rho = np.hypot(v[:, 0], v[:, 1])
    pen = np.maximum(r - rho, 0.0)
    pen[0] = 0.0  # the clamped base node is not a contact node
    contact = pen > 0
    seg = contact[1:] & contact[:-1]
    phi = np.unwrap(np.arctan2(v[:, 1], v[:, 0]))
    wrap = float(np.sum(np.abs(np.diff(phi))[seg]))
    f_vec = (rod.k_n * pen)[:, None] * (-v / np.maximum(rho, 1e-12)[:, None])
    res = (float(f_vec[:, 0].sum()), float(f_vec[:, 1].sum()))
    length = float(np.sum(seg)) * rod.ell
    nf = float(rod.k_n * pen.sum())
    if not all(math.isfinite(x) for x in (*res, nf, wrap, length)):
        raise ConvergenceError("pressure_kpa", p, "non-finite wrap contact")
    return WrapResult(
        pressure_kpa=p,
        contact=contact,
        contact_length_mm=length,
        contact_fraction=length / (rod.n * rod.ell),
        wrap_angle_deg=math.degrees(wrap),
        normal_force_n=nf,
        resultant_n=res,
        max_penetration_mm=float(pen.max()),
        xy_mm=xy,
        centre_mm=(cx, cy),
        object_radius_mm=r,
    )


def wrap_pressure_kpa(
    design: Design,
    object_radius_mm: float,
    touch_mm: float = TOUCH_MM,
    step_kpa: float = STEP_KPA,
) -> tuple[float, list[WrapResult]]:
    """Level-4 wrap pressure and the loading path behind it (a step_kpa grid from 0 to
    max_pressure_kpa): the lowest pressure at which the arm's length in contact with the object
    reaches WRAP_SHARE of its maximum over the path. The contact length jumps as the arm snaps
    onto the object and then saturates (the tip curls on, bridging off the object), so its
    bare argmax would sit anywhere on the plateau."""
    r, t = _check(design, object_radius_mm, touch_mm)
    if not 1.0 <= require_finite("step_kpa", step_kpa) <= 50.0:
        raise ModelError("step_kpa", step_kpa, "must be in [1, 50] kPa")
    pmax = max_pressure_kpa(design)
    grid = [*np.arange(0.0, pmax - 1e-9, step_kpa), pmax]
    res = wrap_contact(design, grid, r, t)
    frac = np.array([w.contact_fraction for w in res])
    if frac.max() < MIN_FRACTION:
        raise ModelError(
            "object_radius_mm",
            object_radius_mm,
            f"cannot be wrapped: at no pressure up to {pmax:.0f} kPa does more than "
            f"{MIN_FRACTION:.0%} of the arm lie on it (at most {frac.max():.1%}; the base "
            "is too thick to curl that tightly)",
        )
    i = int(np.argmax(frac >= WRAP_SHARE * frac.max()))
    return float(grid[i]), res
