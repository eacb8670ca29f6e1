"""A scene's needs answered by the levels the rule chose (model.levels: the cards and the
rule; this module wires the chosen level of each need to the scene and times it)."""

from __future__ import annotations

import time

import numpy as np

from ..model import force, wrap, wrap_estimates
from ..model.geometry import Design, study_warnings
from ..model.levels import NEEDS, Choice, plan, seconds_text
from .contact_geometry import TouchTable, rigid_touch_table, touch_table

__all__ = ["NEEDS", "SceneModels"]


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
        self.choices: dict[str, Choice] = {c.need.name: c for c in plan(needs)}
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
        if "tip_force" in self.choices:  # a surface out of reach is refused now, not later
            force.check_distance(self.design, surface_distance_mm)
        if "wrap_pressure" in self.choices:
            t0 = time.perf_counter()
            self.wrap_kpa = self._wrap_pressure()
            self.built["wrap_pressure"] = time.perf_counter() - t0

    def _touch_table(self, curvature_per_mm: float) -> TouchTable:
        key = self.choices["sucker_contact_count"].chosen.key
        fn = {"rod": touch_table, "rigid": rigid_touch_table}[key]
        return fn(self.alpha_deg, curvature_per_mm)

    def _wrap_pressure(self) -> float:
        key = self.choices["wrap_pressure"].chosen.key
        r = 1.0 / self.curvature_per_mm
        if key == "wrap_table":
            return wrap_estimates.wrap_table_pressure_kpa(self.design, r)
        if key == "fit":
            return wrap_estimates.curvature_fit_pressure_kpa(self.design, r)
        return wrap.best_pressure_kpa(self.design, r)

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
        """One line per need: which level answers it, at what cost (start-up cost too); first
        a warning for an arm outside the paper's study (its answers are extrapolated)."""
        lines = [f"warning: {w}" for w in study_warnings(self.design)]
        for name, choice in self.choices.items():
            line = choice.describe()
            if name in self.built:
                line += f"; computed at start-up in {seconds_text(self.built[name])}"
            if name == "wrap_pressure" and self.wrap_kpa is not None:
                line += f": {self.wrap_kpa:.1f} kPa"
            if name == "sucker_contact_count" and self.touch is not None:
                top = max(self.touch.counts)
                line += (
                    f": {top} of {self.touch.connected} suckers engaged from "
                    f"{self.touch.best_kpa:g} kPa"
                )
            lines.append(line)
        return "\n".join(lines)
