"""Level 4 tip force: the arm, clamped at its base, bends onto a rigid flat surface.

The scene as the paper set it up ("Octopus Arm-Inspired Tapered Soft Actuators with Suckers
for Improved Grasping", bending-force tests and their FE, Fig. S11): the actuator is fixed at
its base and placed at a horizontal distance d from a rigid flat surface (a six-axis force
transducer; in the FE a rigid body surface with Coulomb friction 0.5); inflated, it bends and
its tip presses on the surface. d = 10, 20, 30, 40 mm for every taper angle 3-13.5 deg,
0-200 kPa.

Which line d is measured to, the text does not say; two physical readings (``MOUNTS``):

* ``inner_line`` (the default): the arm is mounted with its inner (gripping) line parallel
  to the surface, d from it. "A horizontal distance d" is then one number along the whole arm
  (with the axis parallel it varies by L tan(alpha/2) = 5-24 mm from base to tip); it is how
  the paper mounts its arms in its attachment tests (the suckers' line parallel to the
  substrate); and every taper angle starts with its tip d from the surface, so the force
  compares arms, not starting gaps.
* ``axis``: the arm's axis is parallel to the surface, d counted from its nearest point (the
  sucker-side skin at the clamped base): the surface is y = R_o(L) + d and the tip starts
  d + L tan(alpha/2) away.

Either way d is counted from the skin, never the axis (the 13.5 deg arm's base radius is
27.9 mm: d = 10 or 20 mm from the axis would cut the arm). The arm hangs from its base, the
surface vertical beside it: its weight acts along the unbent mount line and, once the arm
bends, pulls it back toward the vertical (``gravity=False`` leaves it out, as the FE did).
The suckers are not modelled here (their faces would stand up to 0.35 R_o(L) off the skin).

Frame of a result ("the rig"): x down along the surface, y across toward it, origin at the
base's axis point; the surface is the line y = wall_y_mm.

Contact points: the tip cap (a round end of the tip's radius around the tip section's
centre, which lies R_tip behind the inner line's end; its point nearest the surface) and
every other node of the inner line. Each is a stiff penalty; friction is a smoothed Coulomb
law on each load step's slip (for the cap: the slip of its material point, centre motion
minus rolling) with the normal force lagged and iterated; pressure is applied in steps, since
friction makes the answer path-dependent. The measured force is the total normal force on the
surface, as a transducer reads it; the result says how much of it the tip cap carries and how
much the body (the arm laid along the surface behind the tip). A surface the arm can reach at
no pressure is refused, with the reach (``reach_mm``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from octogripper_ros.model.errors import ConvergenceError, ModelError, require_finite
from octogripper_ros.model.geometry import Design
from octogripper_ros.model.limits import check_pressure_path, pressure_limit
from octogripper_ros.model.rod import N_SEG, Rod, SectionLaw

FRICTION = 0.5  # the paper's FE: arm on the rigid surface
EPS_SLIP = 1e-3  # mm: slip below this is treated as sticking (smoothed Coulomb law)
DISTANCES_MM = (10.0, 20.0, 30.0, 40.0)  # the tested surface distances
MAX_DISTANCE_MM = 400.0
MOUNTS = ("inner_line", "axis")  # which line of the unbent arm stands parallel to the surface
HANGING = (1.0, 0.0)  # g in the rig's frame: down along the surface
REACH_STEP_KPA = 5.0


def mount_turn_rad(design: Design, mount: str) -> float:
    """How far the mount turns the arm from the shape frame (axis along x) into the rig's."""
    if mount not in MOUNTS:
        raise ModelError("mount", mount, f"must be one of {list(MOUNTS)}")
    if mount == "axis" or not design.tapered:
        return 0.0
    return math.radians(design.alpha_deg) / 2.0  # the inner line turned onto the x axis


def surface_y_mm(design: Design, mount: str, distance_mm: float) -> float:
    """The surface's line y = this, in the rig's frame, at distance_mm from the mount line."""
    return design.base_radius_mm * math.cos(mount_turn_rad(design, mount)) + distance_mm


@dataclass(frozen=True)
class ForceResult:
    pressure_kpa: float
    distance_mm: float
    force_n: float  # total normal force on the surface (what the transducer reads)
    tip_force_n: float  # the part the tip cap carries
    body_force_n: float  # the part the inner line behind the tip carries
    friction_n: float  # tangential force on the surface (indicative: last step's slip)
    contact: np.ndarray  # bool per node (N_SEG + 1), base to tip; last = the tip cap
    body_contact_mm: tuple[float, float] | None  # arc length from the base of body contact
    xy_mm: np.ndarray  # (N_SEG + 1, 2) inner line, base to tip (frame of shape.py)
    tip_xy_mm: tuple[float, float]
    wall_y_mm: float  # the surface: y = wall_y_mm
    max_penetration_mm: float  # deepest contact point (tip cap included) past the surface

    @property
    def carried_by(self) -> str:
        """'tip', 'body' (more than half of the force behind the tip) or 'none'."""
        if self.force_n <= 0.0:
            return "none"
        return "tip" if self.tip_force_n >= 0.5 * self.force_n else "body"

    @property
    def tip_share(self) -> float:
        return self.tip_force_n / self.force_n if self.force_n > 0 else 0.0


class _WallRod(Rod):
    """The rod against the surface y = wall_y: body nodes and the tip cap, with friction."""

    def __init__(
        self,
        design: Design,
        n: int,
        wall_y: float,
        friction: float,
        section_law: SectionLaw | None = None,
        turn_rad: float = 0.0,
        gravity: tuple[float, float] | None = None,
    ) -> None:
        super().__init__(design, n, section_law, turn_rad, gravity)
        self.wall_y, self.mu_f = wall_y, friction
        self.r_tip = float(design.r_o(0.0))
        self.slip0 = np.zeros(n)  # slip coordinate of each point at the load step's start
        self.mun = np.zeros(n)  # friction coefficient x lagged normal force, per point

    def points(self, th: np.ndarray) -> tuple[np.ndarray, ...]:
        """Height y and slip coordinate s of each contact point (body nodes 1..n-1, then the
        tip cap), with their gradients and diagonal second derivatives in theta."""
        xy = self.nodes(th)[1:]
        jx, jy, hx, hy = self.node_jacobians(th)
        t, r = float(th[-1]), self.r_tip
        e = np.zeros(self.n)
        e[-1] = 1.0
        # cap centre c = tip + r (sin t, -cos t); nearest point to the surface c + (0, r);
        # its material point slips by dc_x - r dt (the cap rolls as the tip turns)
        y = np.append(xy[:-1, 1], xy[-1, 1] - r * math.cos(t) + r)
        s = np.append(xy[:-1, 0], xy[-1, 0] + r * math.sin(t) - r * t)
        gy = np.vstack([jy[:-1], jy[-1] + e * r * math.sin(t)])
        ggy = np.vstack([hy[:-1], hy[-1] + e * r * math.cos(t)])
        gs = np.vstack([jx[:-1], jx[-1] + e * (r * math.cos(t) - r)])
        ggs = np.vstack([hx[:-1], hx[-1] - e * r * math.sin(t)])
        return y, s, gy, ggy, gs, ggs

    def penetration(self, th: np.ndarray) -> np.ndarray:
        return np.maximum(self.points(th)[0] - self.wall_y, 0.0)

    def contact(self, th: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        y, s, gy, ggy, gs, ggs = self.points(th)
        k = self.k_n
        pen = np.maximum(y - self.wall_y, 0.0)
        act = pen > 0
        E = 0.5 * k * float(pen @ pen)
        g = k * gy.T @ pen
        H = k * (gy[act].T @ gy[act]) + np.diag(k * (ggy.T @ pen))
        if np.any(self.mun > 0):
            u = s - self.slip0
            root = np.sqrt(u * u + EPS_SLIP**2)
            E += float(np.sum(self.mun * (root - EPS_SLIP)))
            w1 = self.mun * u / root
            w2 = self.mun * EPS_SLIP**2 / root**3
            g = g + gs.T @ w1
            H = H + (gs.T * w2) @ gs + np.diag(ggs.T @ w1)
        return E, g, H

    def contact_summary(self, th: np.ndarray) -> str:
        pen = self.penetration(th)
        return (
            f"{int(np.count_nonzero(pen[:-1]))} body nodes and "
            f"{'the' if pen[-1] > 0 else 'not the'} tip cap on the surface"
        )

    def step(self, th: np.ndarray) -> np.ndarray:
        """One load step at the current law: friction opposes this step's slip with the
        normal force lagged from the last iterate; a few passes make the normal consistent."""
        self.slip0 = self.points(th)[1]
        self.mun = self.mu_f * self.k_n * self.penetration(th)
        for _ in range(12):
            th = self.solve(th)
            new = self.mu_f * self.k_n * self.penetration(th)
            done = np.max(np.abs(new - self.mun)) <= 1e-3 * (1e-3 + float(np.max(new)))
            self.mun = new
            if done or self.mu_f == 0:
                break
        return th


def tip_force(
    design: Design,
    pressure_kpa: float | Sequence[float] | np.ndarray,
    distance_mm: float = 30.0,
    friction: float = FRICTION,
    n_seg: int = N_SEG,
    steps_per_100kpa: int = 50,
    section_law: SectionLaw | None = None,
    mount: str = "inner_line",
    gravity: bool = True,
) -> list[ForceResult]:
    """Force on the surface at each pressure (one loading path from 0, ascending).

    distance_mm: the gap between the surface and the mount line (``MOUNTS``); a surface
    beyond the arm's reach at every pressure the model answers is refused (ModelError
    distance_mm, with the reach). steps_per_100kpa sets the load step once the arm touches
    the surface (friction makes the answer path-dependent): the normal force changes by ~1 %
    between 20 and 200 steps; the tangential force is indicative only (it depends on the slip
    of the last step). section_law replaces the tables' section answers (a sensitivity study);
    gravity=False leaves the arm's weight out."""
    turn = mount_turn_rad(design, mount)
    d_w = check_distance(design, distance_mm, mount, gravity and section_law is None)
    if not 0.0 <= require_finite("friction", friction) <= 2.0:
        raise ModelError("friction", friction, "Coulomb coefficient must be in [0, 2]")
    if not 10 <= n_seg <= 400:
        raise ModelError("n_seg", n_seg, "rod segments must be in [10, 400]")
    if not 5 <= steps_per_100kpa <= 1000:
        raise ModelError("steps_per_100kpa", steps_per_100kpa, "must be in [5, 1000]")
    targets = check_pressure_path(design, pressure_kpa)
    g = HANGING if gravity else None
    wall = surface_y_mm(design, mount, d_w)
    rod = _WallRod(design, n_seg, wall, friction, section_law, turn, g)
    rod.law(0.0)
    th = rod.step(rod.rest_angles())  # hanging under its weight before any pressure
    out, p = [], 0.0
    for target in targets:
        while p < target - 1e-9:
            # no contact, no path dependence: coarse steps until the arm first touches; then
            # friction needs fine ones (the answer converges as the steps shrink)
            fine = bool(np.any(rod.mun > 0)) and friction > 0
            dp = 100.0 / (steps_per_100kpa if fine else 10)
            th, p = _advance(rod, th, p, min(p + dp, float(target)))
        out.append(_result(rod, th, float(target), d_w))
    return out


def check_distance(
    design: Design, distance_mm: float, mount: str = "inner_line", gravity: bool = True
) -> float:
    """The surface distance as a float, or ModelError(distance_mm): outside [0, 400] mm, or
    beyond the arm's reach (the free arm never comes that far out at any pressure)."""
    mount_turn_rad(design, mount)
    d_w = require_finite("distance_mm", distance_mm)
    if not 0.0 <= d_w <= MAX_DISTANCE_MM:
        raise ModelError(
            "distance_mm",
            distance_mm,
            f"gap between the surface and the arm's {_MOUNT_LINE[mount]} must be in [0, "
            f"{MAX_DISTANCE_MM:.0f}] mm (below 0 the surface cuts the arm)",
        )
    top, reach = reach_mm(design, mount, gravity)
    if d_w > reach:
        raise ModelError(
            "distance_mm",
            distance_mm,
            f"beyond the arm's reach: up to {top:.1f} kPa (the model's limit) it comes at "
            f"most {reach:.1f} mm out from its {_MOUNT_LINE[mount]}, so it never touches this "
            "surface",
        )
    return d_w


_MOUNT_LINE = {
    "inner_line": "inner (gripping) line",
    "axis": "sucker-side skin at the base (axis parallel to the surface)",
}


def arm_weight_n(design: Design) -> float:
    """The arm's weight (N): its silicone, the suckers left out."""
    return float(Rod(design, N_SEG, gravity=HANGING).weight.sum())


def mount_line(mount: str) -> str:
    """What d is counted from under this mount, in words."""
    mount_turn_rad(Design(0.0), mount)  # raises on an unknown mount
    return _MOUNT_LINE[mount]


@lru_cache(maxsize=64)
def reach_mm(
    design: Design, mount: str = "inner_line", gravity: bool = True
) -> tuple[float, float]:
    """(top pressure, reach): how far out from its mount line the free arm (hanging under its
    weight, or not) comes at any pressure the model answers, the tip cap included, on a
    REACH_STEP_KPA grid. A surface further out is never touched."""
    top = pressure_limit(design).kpa
    rod = Rod(design, N_SEG, None, mount_turn_rad(design, mount), HANGING if gravity else None)
    base_line = surface_y_mm(design, mount, 0.0)
    r_tip = float(design.r_o(0.0))
    th = rod.rest_angles()
    reach = 0.0
    for p in [*np.arange(0.0, top - 1e-9, REACH_STEP_KPA), top]:
        rod.law(float(p))
        th = rod.solve(th)
        xy = rod.nodes(th)
        cap = xy[-1, 1] - r_tip * math.cos(float(th[-1])) + r_tip
        reach = max(reach, float(xy[:, 1].max()) - base_line, cap - base_line)
    return top, reach


def _advance(rod: _WallRod, th: np.ndarray, p: float, p_next: float) -> tuple[np.ndarray, float]:
    """Step the law from p to p_next, halving the step (down to 1/64) where Newton fails."""
    sub = p_next - p
    while p < p_next - 1e-9:
        p_try = min(p + sub, p_next)
        rod.law(p_try)
        try:
            th = rod.step(th)
        except ConvergenceError:
            if sub <= (p_next - p) / 64 or sub < 1e-3:
                raise
            sub /= 2.0
            continue
        p = p_try
    return th, p


def _result(rod: _WallRod, th: np.ndarray, p: float, distance: float) -> ForceResult:
    xy = rod.nodes(th)
    pen = rod.penetration(th)
    f = rod.k_n * pen
    s = rod.points(th)[1] - rod.slip0
    ft = float(np.sum(rod.mun * s / np.sqrt(s * s + EPS_SLIP**2)))
    total = float(f.sum())
    if not math.isfinite(total) or not math.isfinite(ft):
        raise ConvergenceError("pressure_kpa", p, "non-finite force on the surface")
    body = np.flatnonzero(pen[:-1] > 0) + 1  # node indices
    span = None
    if body.size:
        span = (float(body.min() * rod.ell), float(body.max() * rod.ell))
    return ForceResult(
        pressure_kpa=p,
        distance_mm=distance,
        force_n=total,
        tip_force_n=float(f[-1]),
        body_force_n=float(f[:-1].sum()),
        friction_n=ft,
        contact=np.concatenate([[False], pen > 0]),
        body_contact_mm=span,
        xy_mm=xy,
        tip_xy_mm=(float(xy[-1, 0]), float(xy[-1, 1])),
        wall_y_mm=rod.wall_y,
        max_penetration_mm=float(pen.max()),
    )
