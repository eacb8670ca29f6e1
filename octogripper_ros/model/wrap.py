"""Level 4 on a round object, as the paper ran its curved-surface test (Fig. 4D/E).

"Octopus Arm-Inspired Tapered Soft Actuators with Suckers for Improved Grasping", curved-surface
pull-off: the most proximal sucker is positioned adjacent to the edge of the object and engaged
(the other suckers not in contact); the actuator is pressurised from 0 to 240 kPa in 10 kPa
steps to adapt to the curvature; the sucker vacuum (-80 kPa) is applied after; the arm is
pulled off vertically; the best pressure is the one with the largest pull-off force, where "the
arm best approximates the surface and all suckers are engaged".

The scene (sucker_rod.SuckerRod on a fixed Disc): the base clamped at its taper heading, the
object's surface tangent to the unbent arm's line of connected sucker faces at sucker 1 (its
centre on that line's normal, r away), sucker 1 sealed on it from the start and holding with
its vacuum. The arm lies on the object suckers down (it is pulled off vertically), so its
weight acts across that line, toward the object: for the slender alpha = 4.5 deg arm this is
what lays its sucker row on the object at the paper's pressure (without it the bare tip curls
~3x tighter than the row and the row reaches the object only ~50 kPa later). Contact is
frictionless; the path is one loading path from 0.

Engaged at a pressure: the connected cups whose rim lies on the object, or within SEAL_GAP_MM
of it, facing it, at the end of the inflation: those seal when the vacuum comes on. A sealed cup
pulls only on itself: the model does not let it draw its neighbours on (the paper finds the
number engaged set by the inflation pressure). Past the best pressure an arm curling tighter
than the object hugs it (it cannot pass through a fixed object), so the count stays.

Best pressure: the lowest pressure at which the most cups are engaged (all of them, when the
arm gets there). No self-contact: the pressure range is limits.pressure_limit's.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from octogripper_ros.model import tip_curl
from octogripper_ros.model.calibration import CURVATURE_GAIN
from octogripper_ros.model.errors import ConvergenceError, ModelError, require_finite
from octogripper_ros.model.geometry import Design, sucker_layout
from octogripper_ros.model.limits import check_pressure_path, pressure_limit
from octogripper_ros.model.rod import N_SEG
from octogripper_ros.model.sucker_rod import Disc, SuckerRod
from octogripper_ros.model.suckers import LINE_VACUUM_KPA, SUCKER_E_KPA

STEP_KPA = 2.5  # the grid of wrap_path (the paper inflated in 10 kPa steps)
PAPER_STEP_KPA = 10.0
PROTOCOL_TOP_KPA = 240.0  # the paper's protocol ends here; the model's path runs to its limit
SEAL_GAP_MM = 0.1  # a cup's lip this close to the surface closes on it under the vacuum
MIN_TOUCHING = 3  # an object fewer suckers than this are ever engaged on is not held
R_MAX_MM = 1e4
SCENE_VERSION = 3  # bump when the scene changes in a way model_constants() does not show


def model_constants() -> dict[str, float]:
    """What a table of this scene's answers depends on (stored with it, checked on load)."""
    return {
        "sucker_e_kpa": SUCKER_E_KPA,
        "vacuum_kpa": LINE_VACUUM_KPA,
        "step_kpa": STEP_KPA,
        "seal_gap_mm": SEAL_GAP_MM,
        "min_touching": float(MIN_TOUCHING),
        "n_seg": float(N_SEG),
        "gain": CURVATURE_GAIN,
        "version": float(SCENE_VERSION),
    }


@dataclass(frozen=True)
class WrapResult:
    pressure_kpa: float
    touching: np.ndarray  # bool per sucker (layout order, base first): engaged by the vacuum
    gap_mm: np.ndarray  # per sucker: its face's gap to the object (< 0: its rim pressed on)
    compression_mm: np.ndarray  # per sucker (0 where it does not touch)
    sucker_force_n: np.ndarray  # per sucker: its rim's push on the object
    touching_connected: int  # engaged suckers on the vacuum channel
    wrap_deg: float  # how far around the object the arm lies on it
    skin_contact: np.ndarray  # bool per node (N_SEG + 1): the skin itself on the object
    normal_force_n: float  # rims + skin
    xy_mm: np.ndarray  # (N_SEG + 1, 2) inner line, base to tip
    centre_mm: tuple[float, float]
    object_radius_mm: float

    @property
    def held(self) -> bool:
        return self.touching_connected > 0


@dataclass(frozen=True)
class WrapPath:
    """A loading path and its best pressure."""

    design: Design
    results: tuple[WrapResult, ...]
    connected: int  # suckers on the vacuum channel

    @property
    def pressures_kpa(self) -> np.ndarray:
        return np.array([w.pressure_kpa for w in self.results])

    @property
    def counts(self) -> np.ndarray:
        return np.array([w.touching_connected for w in self.results])

    def best(self) -> tuple[float, int]:
        """(pressure, most): the lowest pressure at which the most cups are engaged."""
        return best_pressure(self.pressures_kpa, self.counts)

    @property
    def best_kpa(self) -> float:
        return self.best()[0]


def best_pressure(pressures: np.ndarray, counts: np.ndarray) -> tuple[float, int]:
    """(pressure, most): the lowest pressure at which the most cups are engaged."""
    c, p = np.asarray(counts), np.asarray(pressures, dtype=float)
    top = int(c.max())
    return float(p[int(np.argmax(c >= top))]), top


class ArmOnObject(SuckerRod):
    """The arm laid on the fixed object at its base sucker, its weight toward the object."""

    def __init__(
        self,
        design: Design,
        n: int,
        r: float,
        vacuum_kpa: float,
        weight: bool = True,
        anchor: int = 0,
    ) -> None:
        probe = SuckerRod(design, n, Disc((0.0, 0.0), 1.0))
        f = probe.faces(np.full(n, probe.th_clamp))[0]
        last = int(np.flatnonzero(probe.sk.active)[-1])
        t = (f[last] - f[0]) / np.hypot(*(f[last] - f[0]))
        self.down = np.array([-t[1], t[0]])  # across the face line, toward the object
        centre = f[anchor] + r * self.down
        super().__init__(
            design,
            n,
            Disc((float(centre[0]), float(centre[1])), r),
            gravity=(float(self.down[0]), float(self.down[1])) if weight else None,
            vacuum_kpa=vacuum_kpa,
        )
        self.radius, self.anchor = r, anchor

    def engage_first(self) -> None:
        """The anchor sucker (sucker 1, the most proximal, in the paper's test) placed on the
        object and engaged."""
        self.seal(np.arange(self.sk.m) == self.anchor)

    def wrap_deg(self, th: np.ndarray) -> float:
        """How far around the object the arm lies on it (deg): the angular span, about the
        object's centre, of the faces and skin nodes within SEAL_GAP_MM of it."""
        pts = self.points(th)
        near = self.surface.gap(pts)[0] >= -SEAL_GAP_MM
        if np.count_nonzero(near) < 2:
            return 0.0
        c = np.asarray(self.surface.centre if isinstance(self.surface, Disc) else (0.0, 0.0))
        # along the arm: the faces sit between the nodes of their segments
        order = np.argsort(
            np.concatenate([self.sk.seg + self.sk.frac / self.dz, np.arange(1, self.n + 1)])
        )
        v = (pts - c)[order][near[order]]
        ang = np.unwrap(np.arctan2(v[:, 1], v[:, 0]))
        return float(np.degrees(ang.max() - ang.min()))

    def engaged(self, th: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(engaged, gap): connected cups facing the object with their lip on it or within
        SEAL_GAP_MM of it (sucker 1 while its seal holds), and each face's gap (mm)."""
        f, nrm = self.faces(th)
        gap = -self.compressions(th)[: self.sk.m]
        near = (gap <= SEAL_GAP_MM) & self.surface.facing(f, nrm) & self.sk.active
        return near | (self.pull > 0), gap

    def result(self, th: np.ndarray, p: float) -> WrapResult:
        delta = self.compressions(th)
        m = self.sk.m
        _, de, _ = self._spring(np.maximum(delta, 0.0), np.arange(len(delta)))
        force = np.where(delta > 0, de, 0.0)
        if not np.all(np.isfinite(force)):
            raise ConvergenceError("pressure_kpa", p, "non-finite contact on the object")
        engaged, gap = self.engaged(th)
        c = self.surface.centre if isinstance(self.surface, Disc) else (math.nan, math.nan)
        return WrapResult(
            pressure_kpa=p,
            touching=engaged,
            gap_mm=gap,
            compression_mm=np.maximum(delta[:m], 0.0),
            sucker_force_n=force[:m],
            touching_connected=int(np.count_nonzero(engaged)),
            wrap_deg=self.wrap_deg(th),
            skin_contact=np.concatenate([[False], delta[m:] > 0]),
            normal_force_n=float(force.sum()),
            xy_mm=self.nodes(th),
            centre_mm=(float(c[0]), float(c[1])),
            object_radius_mm=self.radius,
        )


def check_radius(object_radius_mm: float) -> float:
    r = require_finite("object_radius_mm", object_radius_mm)
    if r <= 0:
        raise ModelError("object_radius_mm", object_radius_mm, "must be positive")
    if r > R_MAX_MM:
        raise ModelError("object_radius_mm", object_radius_mm, f"must be <= {R_MAX_MM:g} mm")
    return r


@dataclass
class ProtocolState:
    """The arm on its inflation path (before the vacuum) at one pressure: where the vacuum
    (and then perhaps the pull-off) starts. Valid until the path moves on."""

    rod: ArmOnObject
    th: np.ndarray
    pressure_kpa: float

    def vacuum_on(self) -> tuple[ArmOnObject, np.ndarray]:
        """The rod with the engaged cups sealed, at equilibrium (the path's rod: use it for
        this branch only, the path does not go on after it)."""
        rod = self.rod
        rod.seal(rod.engaged(self.th)[0])
        return rod, rod.solve(self.th.copy())


def inflation_path(
    design: Design,
    pressures_kpa: float | list[float] | np.ndarray,
    object_radius_mm: float,
    n_seg: int = N_SEG,
    vacuum_kpa: float = LINE_VACUUM_KPA,
    weight: bool = True,
    anchor: int = 0,
) -> Iterator[ProtocolState]:
    """The protocol's inflation, sucker 1 engaged, to each pressure (ascending, from 0): the
    state at each, yielded while the rod is there. weight=False leaves the arm's weight out
    (how much it matters)."""
    r = check_radius(object_radius_mm)
    if not 10 <= n_seg <= 400:
        raise ModelError("n_seg", n_seg, "rod segments must be in [10, 400]")
    targets = check_pressure_path(design, pressures_kpa)
    rod = ArmOnObject(design, n_seg, r, vacuum_kpa, weight, anchor)
    rod.engage_first()
    rod.law(0.0)
    th = _hold_first(rod, rod.rest_angles())
    p = 0.0
    for target in targets:
        step = PAPER_STEP_KPA
        while p < target - 1e-9:
            p_try = min(p + step, float(target))
            rod.law(p_try)
            try:
                th_new = _hold_first(rod, th)
            except ConvergenceError as exc:
                if step <= PAPER_STEP_KPA / 256:
                    raise ConvergenceError(
                        "pressure_kpa",
                        round(p_try, 3),
                        f"on the object, with the pressure step cut to {step:g} kPa: {exc.reason}",
                    ) from None
                step /= 2.0
                continue
            th, p, step = th_new, p_try, min(2.0 * step, PAPER_STEP_KPA)
        rod.law(float(target))
        yield ProtocolState(rod, th.copy(), float(target))


def _hold_first(rod: ArmOnObject, th: np.ndarray) -> np.ndarray:
    """Equilibrium with only the sealed cups pulling (the vacuum not on yet); a sealed cup
    whose rim came off lets go."""
    th = rod.solve(th)
    while rod.release(th):
        th = rod.solve(th)
    return th


def wrap_contact(
    design: Design,
    pressures_kpa: float | list[float] | np.ndarray,
    object_radius_mm: float,
    n_seg: int = N_SEG,
    vacuum_kpa: float = LINE_VACUUM_KPA,
    weight: bool = True,
    anchor: int = 0,
) -> list[WrapResult]:
    """The protocol at each pressure: inflated with the anchor sucker engaged (sucker 1, as
    the paper ran it); what the vacuum seals."""
    states = inflation_path(
        design, pressures_kpa, object_radius_mm, n_seg, vacuum_kpa, weight, anchor
    )
    return [s.rod.result(s.th, s.pressure_kpa) for s in states]


def wrap_path(design: Design, object_radius_mm: float, step_kpa: float = STEP_KPA) -> WrapPath:
    """The protocol on a step_kpa grid from 0 to the model's pressure limit (cached: the
    simulated board and the task ask for the same object)."""
    r = check_radius(object_radius_mm)
    if not 0.5 <= require_finite("step_kpa", step_kpa) <= 50.0:
        raise ModelError("step_kpa", step_kpa, "must be in [0.5, 50] kPa")
    return _wrap_path(design, r, float(step_kpa))


@lru_cache(maxsize=32)
def _wrap_path(design: Design, r: float, step_kpa: float) -> WrapPath:
    top = pressure_limit(design).kpa
    grid = [*np.arange(0.0, top - 1e-9, step_kpa), top]
    res = wrap_contact(design, grid, r)
    return WrapPath(design, tuple(res), int(np.count_nonzero(sucker_layout(design).active)))


def wrap_pressure_kpa(design: Design, object_radius_mm: float) -> tuple[float, WrapPath]:
    """Best pressure for this object (the lowest at which the most cups are engaged) and the
    path behind it; ModelError(object_radius_mm) if fewer than MIN_TOUCHING suckers are ever
    engaged on it."""
    r = check_radius(object_radius_mm)
    lay = sucker_layout(design)
    smallest = float(np.min(lay.outer_diameter_mm[lay.active])) / 2
    if r < smallest:
        raise ModelError(
            "object_radius_mm",
            object_radius_mm,
            f"cannot be held by the suckers: smaller than the arm's smallest connected sucker "
            f"(radius {smallest:.1f} mm)",
        )
    path = wrap_path(design, r)
    best, top = path.best()
    if top < MIN_TOUCHING:
        raise ModelError(
            "object_radius_mm",
            object_radius_mm,
            f"cannot be held by the suckers: at no pressure up to {path.pressures_kpa[-1]:.0f} "
            f"kPa are more than {top} of the {path.connected} connected suckers engaged on it "
            f"(need {MIN_TOUCHING})",
        )
    return best, path


@dataclass(frozen=True)
class Grip:
    """How the arm holds an object of this radius, and at what pressure."""

    kind: str  # "suckers" (the row on a bulky object) or "tip curl" (caged in the tip's loop)
    pressure_kpa: float
    path: WrapPath | None  # the suckers' protocol path (None for the tip curl)
    curl: tip_curl.Curl | None  # the tip's curl at the pressure (None for the suckers)


def grip(design: Design, object_radius_mm: float) -> Grip:
    """The suckers' wrap pressure where at least MIN_TOUCHING of them are ever engaged on the
    object; for a smaller object, the tip's curl (tip_curl.grip_kpa). ModelError
    (object_radius_mm) when neither holds it, saying why each cannot."""
    r = check_radius(object_radius_mm)
    try:
        p, path = wrap_pressure_kpa(design, r)
        return Grip("suckers", p, path, None)
    except ModelError as by_suckers:
        try:
            p, curl = tip_curl.grip_kpa(design, r)
        except ModelError as by_curl:
            raise ModelError(
                "object_radius_mm",
                object_radius_mm,
                f"{by_suckers.reason}; and {by_curl.reason}",
            ) from None
        return Grip("tip curl", p, None, curl)


def best_pressure_kpa(design: Design, object_radius_mm: float) -> float:
    """The wrap pressure the task commands for an object of this radius (object_radius_mm):
    grip()'s answer, from the same scene the simulated board counts suckers with (solved once
    per arm and object, cached). ModelError(object_radius_mm) where the arm cannot hold it."""
    return grip(design, object_radius_mm).pressure_kpa
