"""Small objects: held in the tip's curl, not by the suckers at the base.

"Octopus Arm-Inspired Tapered Soft Actuators with Suckers for Improved Grasping" grips a 20 mm
test tube, an egg and a can with both arms (the alpha = 4.5 deg one more easily) and items down
to 5 mm across; at 250 kPa its alpha = 4.5 deg arm curls into a spiral past its own base. An
object too small for the sucker row (fewer than wrap.MIN_TOUCHING of its cups ever lie on it)
is held by that curl: once the arm has turned a full turn, its distal turn is a closed loop,
and an object that fits inside the loop is caged in it (it cannot fall out through a gap that
is not there), resting on the suckers that line the loop.

The scene: the free arm's level-3 shape (kappa(z) = gain g / R_o(z): the tip curls ~3x tighter
than the base, so the loop forms at the tip). At a pressure, the loop is the inner line's last
360 deg of turn; the room inside it is the distance from the loop's centroid to the nearest
sucker face on the loop (the faces stand h_j inward of the skin). The grip pressure for an
object of radius r is the lowest pressure (on a 2.5 kPa grid up to the model's limit) at which
the loop has closed with room for it; the tighter the loop gets past that, the snugger.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from octogripper_ros.model.errors import ModelError
from octogripper_ros.model.geometry import Design, sucker_layout
from octogripper_ros.model.tables import bend, max_pressure_kpa

STEP_KPA = 2.5
# the smallest item the paper's arms gripped was 5 mm across: below that the model has no grip
# (a closed loop far wider than the object cages it only in the loop's plane)
MIN_RADIUS_MM = 2.5


@dataclass(frozen=True)
class Curl:
    pressure_kpa: float
    turn_deg: float  # how far the free arm turns, base to tip
    room_mm: float  # radius of the room inside the distal loop (0: no loop yet)


def curl_at(design: Design, pressure_kpa: float) -> Curl:
    """The tip's curl at this pressure: the turn and the room inside a closed loop."""
    b = bend(design, pressure_kpa)
    xy = b.inner_line_xy_mm  # base to tip
    t = np.gradient(xy, axis=0)
    th = np.unwrap(np.arctan2(t[:, 1], t[:, 0]))
    turn = float(th[-1] - th[0])
    if turn < 2.0 * math.pi:
        return Curl(float(pressure_kpa), math.degrees(turn), 0.0)
    start = int(np.searchsorted(th, th[-1] - 2.0 * math.pi))
    loop = xy[start:]
    centre = loop.mean(axis=0)
    # the suckers on the loop stand inward (toward the curl) of the skin by their standoff
    lay = sucker_layout(design)
    z = np.linspace(design.length_mm, 0.0, len(xy))[start:]
    h = np.interp(z, lay.z_mm[::-1], (lay.x_mm - design.r_o(lay.z_mm))[::-1])
    on_arm = (z >= lay.z_mm.min() - 1e-9) & (z <= lay.z_mm.max() + 1e-9)
    h = np.where(on_arm, h, 0.0)
    room = float(np.min(np.hypot(*(loop - centre).T) - h))
    return Curl(float(pressure_kpa), math.degrees(turn), max(room, 0.0))


def grip_kpa(design: Design, object_radius_mm: float) -> tuple[float, Curl]:
    """The lowest pressure at which the tip's loop has closed with room for the object (it
    is caged from there on until the loop tightens onto it), and the curl there;
    ModelError(object_radius_mm) if no loop closes up to the model's limit, or the loop is
    too small for it when it does."""
    if object_radius_mm < MIN_RADIUS_MM:
        raise ModelError(
            "object_radius_mm",
            object_radius_mm,
            f"smaller than the smallest item the paper's arms gripped ({2 * MIN_RADIUS_MM:g} mm "
            "across): the model has no grip for it",
        )
    top = max_pressure_kpa(design)
    for p in [*np.arange(0.0, top - 1e-9, STEP_KPA), top]:
        c = curl_at(design, float(p))
        if c.room_mm == 0.0:
            continue
        if c.room_mm >= object_radius_mm:
            return float(p), c
        raise ModelError(
            "object_radius_mm",
            object_radius_mm,
            f"too big for the tip's curl: its loop closes at {p:.1f} kPa with {c.room_mm:.1f} "
            "mm of room and only tightens after",
        )
    final = curl_at(design, top)
    raise ModelError(
        "object_radius_mm",
        object_radius_mm,
        f"no closed curl to hold it in: the tip turns only {final.turn_deg:.0f} deg up to "
        f"{top:.1f} kPa (the model's limit)",
    )
