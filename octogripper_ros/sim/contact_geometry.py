"""Which suckers touch a curved object, from the arm's level-3 bend shape.

Contact geometry (2-D, in the bend plane; frame of model.shape: x along the unbent arm, y toward
the sucker side):

* The object is a convex circle of radius R = 1 / curvature, on the arm's sucker side.
* Each sucker's face sits on the normal of the bent inner line at its station z_j, at x_j from
  the arm's axis (PAPER_FACTS sucker layout), i.e. ``x_j - R_o(z_j)`` off the skin. The faces
  stand off the skin by 4.2 mm at the base and less toward the tip, so this matters at the
  scale of the infundibulum height.
* Placement ("laid against it from the base"): the object is pressed onto the face of sucker 1
  (nearest the base, where the arm is held) and the arm is rolled onto it about that face until
  it meets a second point of the arm (another sucker face or the skin toward the tip). This is
  the rest position of a rigid arm shape on the object, anchored at the base sucker, and it never
  interpenetrates. An arm straighter than the object rests on its first suckers and lifts away
  toward the tip; an arm curled tighter rests on sucker 1 and a point farther out, and the
  suckers in between lift off.
* A connected sucker touches (and so can seal) when its face lies within its infundibulum height
  e_j = d_j / 4 of the object's surface and faces it (sucker normal toward the object).

The base skin behind sucker 1 is not checked: it lies below sucker 1's face (which stands off
4 mm), so it cannot reach the object first.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..model.geometry import Design, sucker_layout
from ..model.shape import BendResult
from ..model.tables import bend, max_pressure_kpa

# The peak of the touching count is only ~10 kPa wide (the tip curls past the object quickly),
# so a 5 kPa grid can miss it; 1 kPa costs ~0.25 s once per arm and object.
TABLE_STEP_KPA = 1.0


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
) -> np.ndarray:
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
    return touch[layout.active]


@dataclass(frozen=True)
class TouchTable:
    """Touching count of the connected suckers vs inflation pressure, for one arm and object."""

    alpha_deg: float
    curvature_per_mm: float
    pressures_kpa: tuple[float, ...]
    counts: tuple[int, ...]
    connected: int
    step_kpa: float = TABLE_STEP_KPA

    def count_at(self, pressure_kpa: float) -> int:
        """Nearest tabulated count: a few float operations, cheap enough for every sub-step.
        Pressures past the table's end (Gent locking) keep its last shape."""
        i = int(pressure_kpa / self.step_kpa + 0.5) if pressure_kpa > 0.0 else 0
        return self.counts[min(i, len(self.counts) - 1)]

    def peak(self) -> tuple[float, int]:
        """(pressure, count) of the most suckers touching; the lowest such pressure."""
        best = max(self.counts)
        return self.pressures_kpa[self.counts.index(best)], best


@lru_cache(maxsize=16)
def touch_table(alpha_deg: float, curvature_per_mm: float) -> TouchTable:
    """Tabulate the touching count every TABLE_STEP_KPA from 0 to the model's max pressure
    (once per arm and object: ~280 level-3 shapes, about a millisecond each)."""
    design = Design(alpha_deg=alpha_deg)
    top = max_pressure_kpa(design)
    pressures = np.arange(0.0, top + 1e-9, TABLE_STEP_KPA)
    counts = [
        int(np.count_nonzero(touching_suckers(design, bend(design, float(p)), curvature_per_mm)))
        for p in pressures
    ]
    connected = int(np.count_nonzero(sucker_layout(design).active))
    return TouchTable(
        alpha_deg, curvature_per_mm, tuple(float(p) for p in pressures), tuple(counts), connected
    )
