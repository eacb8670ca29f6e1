"""Level 4 pull-off: the arm, its suckers sealed on a surface, pulled off at its base.

The paper's attachment tests ("Octopus Arm-Inspired Tapered Soft Actuators with Suckers for
Improved Grasping", Fig. 4): the vacuum at -80 kPa, the arm pulled off perpendicular to the
surface at 0.1 mm/s (quasi-static here), the peak force recorded. On a flat smooth surface the
arm lies uninflated with its suckers parallel to the substrate (Fig. 4A-C); on the curved one it
is first inflated with its proximal sucker engaged, then the vacuum comes on (Fig. 4D/E,
wrap.py). The paper's finding: the tapered arm peels sucker by sucker (a stair-step force), the
cylindrical one lets go of all at once (a sharp drop), and the tapered holds more.

Nothing here is fitted to those forces: each sealed cup holds the vacuum over its inner
opening (suckers.hold_n) and lets go once its rim comes off the surface; how the load spreads
over the cups is the arm's own compliance (the level-4 rod with the level-2 law) and the cups'
(their rim springs). The arm lies on the surface suckers down and its weight is on; the force
reported is what the base carries beyond the arm's weight (a load cell zeroed with the arm
hanging free), against the lift of the base, as the curve a test records.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from octogripper_ros.model.errors import ConvergenceError, ModelError
from octogripper_ros.model.geometry import Design
from octogripper_ros.model.limits import check_pressure
from octogripper_ros.model.rod import N_SEG
from octogripper_ros.model.sucker_rod import Flat, SuckerRod
from octogripper_ros.model.suckers import LINE_VACUUM_KPA, check_vacuum
from octogripper_ros.model.wrap import inflation_path

FIRST_LIFT_MM = 0.05  # the first lift step: the cups' rims give by tenths of a millimetre
MAX_LIFT_STEP_MM = 4.0
RELEASE_TOL_MM = 0.01  # a let-go's lift is bisected to this
MAX_LIFT_MM = 600.0  # the arm is 200 mm long: by then every cup has let go
ALL_AT_ONCE = 0.5  # one let-go taking at least this share of the sealed cups: "all at once"


@dataclass(frozen=True)
class Release:
    lift_mm: float
    force_before_n: float
    force_after_n: float
    cups: int  # how many let go in this event (a cascade counts as one event)


@dataclass(frozen=True)
class PullOff:
    design: Design
    surface: str  # "flat" or "curved"
    object_radius_mm: float | None
    pressure_kpa: float
    vacuum_kpa: float
    sealed: int  # connected cups sealed when the pull starts
    connected: int
    lift_mm: np.ndarray  # the recorded curve: base lift ...
    force_n: np.ndarray  # ... and the force beyond the arm's weight
    releases: tuple[Release, ...]
    weight_n: float

    @property
    def peak_n(self) -> float:
        return float(np.max(self.force_n)) if len(self.force_n) else 0.0

    @property
    def peel(self) -> str:
        """'all at once' when one let-go takes at least half of the sealed cups (the force
        drops sharply), 'stair-step' when they go in smaller groups, 'none' if none sealed."""
        if not self.releases:
            return "none"
        most = max(r.cups for r in self.releases)
        return "all at once" if most >= ALL_AT_ONCE * self.sealed else "stair-step"


def flat_rod(design: Design, n_seg: int, vacuum_kpa: float) -> tuple[SuckerRod, np.ndarray]:
    """The arm laid on a flat substrate through its unbent connected sucker faces (the first
    and the last), weight toward it; the up direction (away from the substrate)."""
    probe = SuckerRod(design, n_seg, Flat((0.0, -1.0), -1e9))
    f = probe.faces(np.full(n_seg, probe.th_clamp))[0]
    last = int(np.flatnonzero(probe.sk.active)[-1])
    t = (f[last] - f[0]) / np.hypot(*(f[last] - f[0]))
    down = np.array([-t[1], t[0]])
    surface = Flat((float(-down[0]), float(-down[1])), float(-down @ f[0]))
    rod = SuckerRod(design, n_seg, surface, (float(down[0]), float(down[1])), vacuum_kpa)
    return rod, -down


def pull_off(
    design: Design,
    surface: str = "flat",
    object_radius_mm: float | None = None,
    pressure_kpa: float = 0.0,
    vacuum_kpa: float = LINE_VACUUM_KPA,
    n_seg: int = N_SEG,
) -> PullOff:
    """The pull-off test on a flat surface (the arm uninflated: pressure_kpa must be 0, as the
    paper ran it) or on a round object of object_radius_mm at pressure_kpa (the curved test's
    protocol). ModelError names the input the scene cannot take."""
    v = check_vacuum(vacuum_kpa)
    if surface == "flat":
        if object_radius_mm is not None:
            raise ModelError("object_radius_mm", object_radius_mm, "a flat surface has none")
        p = check_pressure(design, pressure_kpa)
        if p != 0.0:
            raise ModelError(
                "pressure_kpa",
                pressure_kpa,
                "the flat pull-off is run uninflated (the paper's Fig. 4A-C); an inflated "
                "arm curls off a flat surface",
            )
        rod, up = flat_rod(design, n_seg, v)
        rod.law(0.0)
        th = rod.settle(np.full(n_seg, rod.th_clamp))
        r = None
    elif surface == "curved":
        if object_radius_mm is None:
            raise ModelError("object_radius_mm", None, "the curved surface needs its radius")
        p = check_pressure(design, pressure_kpa)
        *_, state = inflation_path(design, [p], object_radius_mm, n_seg, v)
        rod, th = state.vacuum_on()
        up = -state.rod.down
        r = float(object_radius_mm)
    else:
        raise ModelError("surface", surface, "must be 'flat' or 'curved'")
    return _peel(rod, th, up, design, surface, r, p, v)


def _peel(
    rod: SuckerRod,
    th: np.ndarray,
    up: np.ndarray,
    design: Design,
    surface: str,
    r: float | None,
    p: float,
    v: float,
) -> PullOff:
    weight = float(rod.weight.sum())
    sealed = int(np.count_nonzero(rod.pull))
    lifts, forces, releases = [0.0], [rod.pull_force_n(th, up) - weight], []
    u, du = 0.0, FIRST_LIFT_MM
    while np.any(rod.pull > 0):
        if u > MAX_LIFT_MM:
            raise ConvergenceError(
                "pressure_kpa", p, f"cups still sealed after a {MAX_LIFT_MM:g} mm pull"
            )
        u_try = u + du
        try:
            th_try = _lift(rod, th, u_try, up)
        except ConvergenceError:
            if du <= RELEASE_TOL_MM:
                raise
            du /= 2.0  # a step too far for Newton: a shorter one
            rod.set_lift(u, up)
            continue
        if np.any((rod.pull > 0) & ~rod.rim_on(th_try)):
            if du > RELEASE_TOL_MM:  # a cup lets go in this step: find where
                du /= 2.0
                rod.set_lift(u, up)
                continue
            before = rod.pull_force_n(th_try, up) - weight
            lifts.append(u_try)
            forces.append(before)
            cups = 0
            while (k := rod.release(th_try)) > 0:  # a cascade: the others may follow
                cups += k
                try:
                    th_try = rod.solve(th_try)
                except ConvergenceError:
                    # no equilibrium with the rest held: the arm snaps off them all at once
                    cups += int(np.count_nonzero(rod.pull))
                    rod.pull[:] = 0.0
                    th_try = _landed(rod, th_try)
            after = rod.pull_force_n(th_try, up) - weight
            releases.append(Release(u_try, before, after, cups))
            lifts.append(u_try)
            forces.append(after)
            u, th, du = u_try, th_try, FIRST_LIFT_MM
            continue
        u, th = u_try, th_try
        lifts.append(u)
        forces.append(rod.pull_force_n(th, up) - weight)
        du = min(2.0 * du, MAX_LIFT_STEP_MM)
    return PullOff(
        design=design,
        surface=surface,
        object_radius_mm=r,
        pressure_kpa=p,
        vacuum_kpa=v,
        sealed=sealed,
        connected=int(np.count_nonzero(rod.sk.active)),
        lift_mm=np.array(lifts),
        force_n=np.array(forces),
        releases=tuple(releases),
        weight_n=weight,
    )


def _lift(rod: SuckerRod, th: np.ndarray, u: float, up: np.ndarray) -> np.ndarray:
    rod.set_lift(u, up)
    return rod.solve(th)


def _landed(rod: SuckerRod, th: np.ndarray) -> np.ndarray:
    """Where the arm comes to rest once it has snapped off every cup: Newton from the shape it
    snapped from, else (the contact set jumping too far for one solve) from the straight arm
    at the clamp's heading, which the unsealed arm springs back toward."""
    try:
        return rod.solve(th)
    except ConvergenceError:
        return rod.solve(np.full(rod.n, rod.th_clamp))
