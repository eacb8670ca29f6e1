"""Model no more than a scene needs: which model level answers each of a scene's needs.

A scene states what it needs (``Scene.needs``): the chamber's gas volume (the inflation line
always does), the sucker contact count on a curved object, the wrap pressure for that object,
the tip force on a flat surface. For each need the candidate levels are listed cheapest first,
each with its error against the need's reference (the most faithful model the project has for
that quantity) and its cost per evaluation, both measured by bench/model_levels.py and stated
here (the bench prints a fresh card and exits 1 when one of these has gone stale). The rule:
**the cheapest candidate (by measured cost) whose measured error is within the need's
tolerance answers it**; the reference always qualifies. ``describe`` says, at start-up,
which level answers what, at what cost, and which cheaper candidates were passed over and why.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..model import force, tables, wrap
from ..model.geometry import Design
from .contact_geometry import TouchTable, rigid_touch_table, touch_table

NEEDS = ("gas_volume", "sucker_contact_count", "wrap_pressure", "tip_force")


@dataclass(frozen=True)
class Candidate:
    level: int
    key: str  # which implementation answers (SceneModels dispatches on it)
    method: str
    error: float  # worst case against the reference over the bench's cases, in Need.unit
    seconds: float  # cost of one evaluation (bench/model_levels.py, this 2-core machine)


@dataclass(frozen=True)
class Need:
    name: str
    quantity: str
    unit: str
    tolerance: float
    reference: str
    candidates: tuple[Candidate, ...]  # the last one is the reference (error 0)


# Measured by bench/model_levels.py (alpha 3-13.5 deg, objects r = 40-1000 mm; the wrap table
# off its grid, alpha 2.25-12.75 deg: it refuses objects level 4 holds (error inf) and is off by
# up to 48 kPa elsewhere). Costs on this 2-core machine, shared.
CARDS: dict[str, Need] = {
    "gas_volume": Need(
        "gas_volume",
        "chamber gas volume",
        "%",
        2.0,
        "level 2 section FE at the tables' mesh (h = 0.05 R_o)",
        (
            Candidate(1, "beam", "small-strain beam (end-cap stretch only)", 95.9, 1.2e-5),
            Candidate(3, "tables", "level-2 tables, bilinear in (K, P)", 1.56, 1.5e-5),
            Candidate(2, "section_fe", "section FE, h = 0.05 R_o", 0.0, 23.0),
        ),
    ),
    "sucker_contact_count": Need(
        "sucker_contact_count",
        "best pressure of the touching count",
        "kPa",
        5.0,
        "level 4: rod with soft suckers on the object, suction zipping",
        (
            Candidate(
                3,
                "rigid",
                "rigid level-3 shape laid on the object, suckers within their cup height",
                146.0,
                0.12,
            ),
            Candidate(4, "rod", "rod with soft suckers on the object (one path)", 0.0, 0.36),
        ),
    ),
    "wrap_pressure": Need(
        "wrap_pressure",
        "wrap pressure for the object",
        "kPa",
        5.0,
        "level 4: rod with soft suckers on the object (wrap.wrap_pressure_kpa)",
        (
            Candidate(3, "wrap_table", "level 4 tabulated over (alpha, log r)", math.inf, 2.6e-5),
            Candidate(3, "fit", "curvature fit of the free level-3 arm", 110.0, 2.4e-5),
            Candidate(4, "rod", "rod with soft suckers on the object (one path)", 0.0, 0.36),
        ),
    ),
    "tip_force": Need(
        "tip_force",
        "tip force on a flat surface",
        "%",
        3.0,
        "level 4: rod pressing on the surface, tip cap and body contact, friction 0.5",
        (Candidate(4, "rod", "rod on the surface (one loading path, 0-200 kPa)", 0.0, 0.83),),
    ),
}


@dataclass(frozen=True)
class Choice:
    need: Need
    chosen: Candidate
    passed_over: tuple[Candidate, ...]  # cheaper candidates whose error is over tolerance

    def describe(self) -> str:
        n, c = self.need, self.chosen
        err = "the reference" if c.error == 0.0 else f"error {c.error:g} {n.unit}"
        line = (
            f"{n.quantity}: level {c.level} ({c.method}), {_seconds(c.seconds)} per "
            f"evaluation, {err} (tolerance {n.tolerance:g} {n.unit})"
        )
        for p in self.passed_over:
            line += (
                f"; not level {p.level} ({p.method}): error {p.error:g} {n.unit} > {n.tolerance:g}"
            )
        return line


def choose(need: Need) -> Choice:
    """The cheapest candidate whose error is within tolerance; the cheaper ones it passes
    over (error too large) are named, cheapest first."""
    by_cost = sorted(need.candidates, key=lambda c: c.seconds)
    for i, c in enumerate(by_cost):
        if c.error <= need.tolerance:
            return Choice(need, c, tuple(by_cost[:i]))
    raise ValueError(f"need {need.name!r}: no candidate within {need.tolerance} {need.unit}")


def plan(needs: tuple[str, ...]) -> tuple[Choice, ...]:
    unknown = set(needs) - set(NEEDS)
    if unknown:
        raise ValueError(f"unknown need(s) {sorted(unknown)}; expected some of {NEEDS}")
    return tuple(choose(CARDS[n]) for n in NEEDS if n in needs)


def _seconds(s: float) -> str:
    if s >= 1.0:
        return f"{s:.1f} s"
    if s >= 1e-3:
        return f"{s * 1e3:.3g} ms"
    return f"{s * 1e6:.3g} us"


class SceneModels:
    """A scene's needs, each answered by the level the rule chose. The contact count is
    tabulated here once (its cost is timed and reported); the wrap pressure is evaluated once;
    the tip force is solved on first use (one loading path) and interpolated."""

    def __init__(
        self,
        needs: tuple[str, ...],
        alpha_deg: float,
        curvature_per_mm: float,
        surface_distance_mm: float,
    ) -> None:
        self.choices = {c.need.name: c for c in plan(needs)}
        self.alpha_deg = alpha_deg
        self.design = Design(alpha_deg=alpha_deg)
        self.curvature_per_mm, self.surface_distance_mm = curvature_per_mm, surface_distance_mm
        self.touch: TouchTable | None = None
        self.wrap_kpa: float | None = None
        self.built: dict[str, float] = {}  # need -> seconds spent answering it at start-up
        self._force: tuple[np.ndarray, np.ndarray] | None = None
        if "sucker_contact_count" in self.choices:
            t0 = time.perf_counter()
            self.touch = self._touch_table(curvature_per_mm)
            self.built["sucker_contact_count"] = time.perf_counter() - t0
        if "wrap_pressure" in self.choices:
            t0 = time.perf_counter()
            self.wrap_kpa = self._wrap_pressure()
            self.built["wrap_pressure"] = time.perf_counter() - t0

    def _touch_table(self, curvature_per_mm: float) -> TouchTable:
        key = self.choices["sucker_contact_count"].chosen.key
        fn = {"rod": touch_table, "rigid": rigid_touch_table}[key]
        return fn(self.alpha_deg, curvature_per_mm)

    def reference_touch(self, curvature_per_mm: float) -> TouchTable:
        """The same level's table for another object (the pull-off calibration surface)."""
        return self._touch_table(curvature_per_mm)

    def _wrap_pressure(self) -> float:
        key = self.choices["wrap_pressure"].chosen.key
        r = 1.0 / self.curvature_per_mm
        if key == "wrap_table":
            return tables.wrap_table_pressure_kpa(self.design, r)
        if key == "fit":
            return tables.curvature_fit_pressure_kpa(self.design, r)
        return wrap.wrap_pressure_kpa(self.design, r)[0]

    def tip_force_n(self, pressure_kpa: float) -> float:
        """Force the tip presses on the scene's surface at this pressure (0-200 kPa)."""
        if "tip_force" not in self.choices:
            raise ValueError("this scene does not need the tip force")
        if self._force is None:
            p = np.arange(0.0, 200.01, 5.0)
            res = force.tip_force(self.design, list(p), self.surface_distance_mm)
            self._force = (p, np.array([r.force_n for r in res]))
        p, f = self._force
        return float(np.interp(pressure_kpa, p, f))

    def describe(self) -> str:
        """One line per need: which level answers it, at what cost (start-up cost too)."""
        lines = []
        for name, choice in self.choices.items():
            line = choice.describe()
            if name in self.built:
                line += f"; computed at start-up in {_seconds(self.built[name])}"
            if name == "wrap_pressure" and self.wrap_kpa is not None:
                line += f": {self.wrap_kpa:.1f} kPa"
            if name == "sucker_contact_count" and self.touch is not None:
                lo, hi = self.touch.window_kpa
                top = max(self.touch.counts)
                line += (
                    f": {max(top - 1, 1)}-{top} of {self.touch.connected} suckers touch over "
                    f"{lo:g}-{hi:g} kPa"
                )
            lines.append(line)
        return "\n".join(lines)
