"""Which suckers touch a curved object: level 4 (what the board counts) and a rigid level-3
estimate (the cheaper candidate model.levels weighs against it).

Level 4 (``touch_table``): model.wrap's scene, the paper's curved-surface protocol: the arm
with its soft suckers and its weight, its base sucker engaged on the object, inflated along
the pressure path from 0 to the model's limit; at each pressure the cups that lie on the
object are what the vacuum seals. The same scene gives the task its wrap pressure
(model.wrap.best_pressure_kpa), so what the task commands and what the board counts come from
one model. Tabulated once per arm and object (a second or two), then each 0.5 ms sub-step is
one look-up.

Level 3 (``rigid_touch_counts``): the free level-3 bend shape, rigid, laid against the object
from the base (the object pressed onto the face of sucker 1 and the arm rolled onto it until it
meets a second point: the rest position of a rigid arm shape, anchored at the base sucker); a
connected sucker counts when its face lies within its infundibulum height e_j = d_j / 4 of the
surface and faces it. No compliance and no suction: its touching window is only a few kPa wide.
Frame of model.shape: x along the unbent arm, y toward the sucker side.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import numpy.typing as npt

from ..model import wrap
from ..model.geometry import Design, sucker_layout
from ..model.shape import BendResult
from ..model.tables import bend, max_pressure_kpa

RIGID_STEP_KPA = 1.0  # the rigid estimate's window is a few kPa wide: a fine grid


def _on_line(bend_result: BendResult, design: Design, z_mm: np.ndarray) -> tuple[np.ndarray, ...]:
    """Points and unit sucker-side normals of the bent inner line at reference stations z."""
    xy = bend_result.inner_line_xy_mm  # base to tip, stations z = linspace(L, 0, n)
    z_line = np.linspace(design.length_mm, 0.0, len(xy))[::-1]  # ascending, for np.interp
    tangent = np.gradient(xy, axis=0)
    heading = np.unwrap(np.arctan2(tangent[:, 1], tangent[:, 0]))
    px = np.interp(z_mm, z_line, xy[::-1, 0])
    py = np.interp(z_mm, z_line, xy[::-1, 1])
    th = np.interp(z_mm, z_line, heading[::-1])
    # the sucker side is +y for a heading along +x: the normal is the tangent turned left
    return np.column_stack([px, py]), np.column_stack([-np.sin(th), np.cos(th)])


def touching_suckers(
    design: Design, bend_result: BendResult, curvature_per_mm: float
) -> npt.NDArray[np.bool_]:
    """Boolean mask over the connected suckers (base first): which touch the object."""
    if not curvature_per_mm > 0.0:
        raise ValueError(f"curvature_per_mm must be > 0, got {curvature_per_mm!r}")
    radius = 1.0 / curvature_per_mm
    layout = sucker_layout(design)
    skin, normal = _on_line(bend_result, design, layout.z_mm)
    faces = skin + (layout.x_mm - design.r_o(layout.z_mm))[:, None] * normal
    anchor, n1 = faces[0], normal[0]
    # Obstacles on the tip side: the other sucker faces and the skin from sucker 1 to the tip.
    z_skin = np.linspace(0.0, layout.z_mm[0], 120)
    skin_tip, _ = _on_line(bend_result, design, z_skin)
    obstacles = np.vstack([faces[1:], skin_tip]) - anchor
    # Local frame at the anchor: u along the arm toward the tip, n1 toward the object.
    u = np.array([n1[1], -n1[0]])
    qx, qy = obstacles @ u, obstacles @ n1
    dist = np.hypot(qx, qy)
    # The object's centre at c(t) = anchor + R (-sin t, cos t) in (u, n1): t = 0 is tangent to
    # the arm at the anchor, larger t lifts the object off the tip side. A point at angle psi
    # lies inside the circle while sin(psi - t) > |q| / 2R; roll down from lifted until the
    # first point is met: t* = max over points of (psi - asin(|q| / 2R)).
    a = dist / (2.0 * radius)
    reach = (a < 1.0) & (dist > 1e-9)
    psi = np.arctan2(qy[reach], qx[reach])
    t_star = float(np.max(psi - np.arcsin(a[reach]), initial=-math.pi / 2))
    t_star = min(t_star, math.pi / 2)  # never roll past a quarter turn: the arm's back
    centre = anchor + radius * (-math.sin(t_star) * u + math.cos(t_star) * n1)
    to_centre = centre - faces
    gap = np.hypot(to_centre[:, 0], to_centre[:, 1]) - radius
    facing = np.einsum("ij,ij->i", to_centre, normal) > 0.0
    touch = facing & (gap <= layout.infundibulum_height_mm + 1e-9)
    connected: npt.NDArray[np.bool_] = touch[layout.active]
    return connected


@dataclass(frozen=True)
class TouchTable:
    """Touching count of the connected suckers vs inflation pressure, for one arm and object
    (a regular grid from 0 kPa: counts[i] at i * step_kpa)."""

    alpha_deg: float
    curvature_per_mm: float
    pressures_kpa: tuple[float, ...]
    counts: tuple[int, ...]
    connected: int
    step_kpa: float
    best_kpa: float  # the lowest pressure with the most suckers engaged
    level: int
    build_seconds: float

    def count_at(self, pressure_kpa: float) -> int:
        """Nearest tabulated count: a few float operations, cheap enough for every sub-step.
        Pressures past the table's end (the model's limit) keep its last count."""
        i = int(pressure_kpa / self.step_kpa + 0.5) if pressure_kpa > 0.0 else 0
        return self.counts[min(i, len(self.counts) - 1)]

    def peak(self) -> tuple[float, int]:
        """(pressure, count): the best pressure and the most suckers touching."""
        return self.best_kpa, max(self.counts)


@lru_cache(maxsize=16)
def touch_table(alpha_deg: float, curvature_per_mm: float) -> TouchTable:
    """Level 4: the touching count along model.wrap's loading path (STEP_KPA grid)."""
    t0 = time.perf_counter()
    path = wrap.wrap_path(Design(alpha_deg=alpha_deg), 1.0 / curvature_per_mm)
    return TouchTable(
        alpha_deg,
        curvature_per_mm,
        tuple(float(p) for p in path.pressures_kpa),
        tuple(int(c) for c in path.counts),
        path.connected,
        wrap.STEP_KPA,
        path.best_kpa,
        4,
        time.perf_counter() - t0,
    )


@lru_cache(maxsize=16)
def rigid_touch_table(alpha_deg: float, curvature_per_mm: float) -> TouchTable:
    """Level 3: the rigid estimate every RIGID_STEP_KPA from 0 to the model's limit (~280
    level-3 shapes, about a millisecond each)."""
    t0 = time.perf_counter()
    design = Design(alpha_deg=alpha_deg)
    top = max_pressure_kpa(design)
    pressures = np.arange(0.0, top + 1e-9, RIGID_STEP_KPA)
    counts = [
        int(np.count_nonzero(touching_suckers(design, bend(design, float(p)), curvature_per_mm)))
        for p in pressures
    ]
    best, _ = wrap.best_pressure(pressures, np.array(counts))
    return TouchTable(
        alpha_deg,
        curvature_per_mm,
        tuple(float(p) for p in pressures),
        tuple(counts),
        int(np.count_nonzero(sucker_layout(design).active)),
        RIGID_STEP_KPA,
        best,
        3,
        time.perf_counter() - t0,
    )
