"""The level rule: which model level answers each of a scene's needs (model no more than a
scene needs).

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
from dataclasses import dataclass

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
        "level 4: rod with soft suckers on the object (wrap.best_pressure_kpa)",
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
            f"{n.quantity}: level {c.level} ({c.method}), {seconds_text(c.seconds)} per "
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


def seconds_text(s: float) -> str:
    if s >= 1.0:
        return f"{s:.1f} s"
    if s >= 1e-3:
        return f"{s * 1e3:.3g} ms"
    return f"{s * 1e6:.3g} us"
