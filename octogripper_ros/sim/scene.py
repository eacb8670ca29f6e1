"""Scenes: what the suckers meet, when, and what load the object puts on them.

A scene file (YAML under config/scenes/) describes one object. Each time the vacuum is switched
on, the arm is taken to approach the object: the suckers touch it `contact_delay_s` later and
seal over `seal_duration_s`. While sealed, the object stays attached as long as the suckers'
holding force (pull-off force scaled by the vacuum depth) exceeds its weight plus any
disturbance load. Switching the vacuum off releases it.

``needs`` says what the scene needs of the actuator model (model.levels picks the cheapest level
answering each within its tolerance, and says so at start-up):

* ``gas_volume`` (always): the chamber's pressure-dependent gas volume, for the inflation line;
* ``sucker_contact_count``: the object is curved (``object.curvature_per_mm``) and how many
  suckers touch it follows the arm at the current inflation pressure (sim.contact_geometry);
  only those seal, and the holding force is a per-sucker share times their count. Without it
  all connected suckers meet the object together (a flat object);
* ``wrap_pressure``: the pressure the task would wrap this curved object at (reported);
* ``tip_force``: the force the tip presses on a flat surface ``object.surface_distance_mm``
  from the arm's inner (gripping) line (reported, as a function of pressure; the force rig's
  default reading, model.force).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum
from functools import lru_cache
from pathlib import Path
from typing import Any

from ..model import pulloff_table
from ..model.errors import ModelError
from ..model.geometry import Design
from ..quote import number_hint, quote
from ..resources import config_file, missing_name
from ..yaml_file import YamlFileError, read_yaml, shown
from . import levels
from .contact_geometry import TouchTable

# What holds the object: the model's predicted pull-off at -80 kPa on a flat smooth surface
# (model.pulloff: each sealed cup holds the vacuum over its opening, the arm peels them off one
# by one; tabulated, model.pulloff_table), the same for every object. The model has no surface
# roughness: a rough finish scales it by the paper's measured ratio on the alpha = 4.5 deg arm
# (attachment tests: 1.86 N at Ra 20 um, 0.81 N at Ra 200 um, against 1.31 N smooth).
SURFACE_FACTOR = {"smooth": 1.0, "rough_20um": 1.86 / 1.31, "rough_200um": 0.81 / 1.31}
SURFACES = tuple(SURFACE_FACTOR)
REFERENCE_VACUUM_KPA = -80.0
CURVED_NEEDS = ("sucker_contact_count", "wrap_pressure")  # need object.curvature_per_mm
MAX_CURVATURE_PER_MM = 0.4  # a 5 mm object, the smallest the paper's arms gripped
MIN_CURVATURE_PER_MM = 1e-4  # a 20 m object: the model's flattest (wrap.R_MAX_MM)


class SceneError(ValueError):
    """A scene file that cannot be used; the message names the file and the field."""


@dataclass(frozen=True)
class Disturbance:
    after_seal_s: float  # when the extra load is applied, counted from the seal
    load_n: float  # pull-off load on top of the weight (a knock, an acceleration)


@dataclass(frozen=True)
class Scene:
    name: str
    description: str = ""
    object_present: bool = True
    surface: str = "smooth"
    weight_n: float = 0.05
    contact_delay_s: float = 2.0
    seal_duration_s: float = 0.02
    disturbance: Disturbance | None = None
    needs: tuple[str, ...] = ("gas_volume",)
    curvature_per_mm: float = 0.0  # object surface curvature (curved needs only)
    surface_distance_mm: float = 0.0  # flat surface for the tip_force need

    @property
    def counts_suckers(self) -> bool:
        return "sucker_contact_count" in self.needs

    def pull_off_n(self, alpha_deg: float, vacuum_kpa: float) -> float:
        """Holding force of the fully sealed suckers at the given vacuum level."""
        full = flat_pull_off_n(alpha_deg, self.surface)
        return full * max(0.0, vacuum_kpa / REFERENCE_VACUUM_KPA)


@lru_cache(maxsize=64)  # asked at every physics sub-step while sealed: a Design is costly
def flat_pull_off_n(alpha_deg: float, surface: str = "smooth") -> float:
    """The model's predicted pull-off of the arm's sealed suckers on a flat surface of this
    finish at -80 kPa (N)."""
    return pulloff_table.flat_pull_off_n(Design(alpha_deg)) * SURFACE_FACTOR[surface]


def _number(source: str, data: dict[str, Any], key: str, default: float, lo: float) -> float:
    value = data.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise SceneError(
            f"{source}: '{key}' must be a number, got {quote(value)}{number_hint(value)}"
        )
    if value < lo:
        raise SceneError(f"{source}: '{key}' must be >= {lo}, got {value!r}")
    return float(value)


def _needs(source: str, data: dict[str, Any]) -> tuple[str, ...]:
    if "model" in data:
        raise SceneError(
            f"{source}: 'model' is replaced by 'needs' (a list of {list(levels.NEEDS)}); "
            "'model: bend' is 'needs: [sucker_contact_count]'"
        )
    raw = data.get("needs", [])
    if not isinstance(raw, list) or not all(isinstance(n, str) for n in raw):
        raise SceneError(f"{source}: 'needs' must be a list of names, got {quote(raw)}")
    unknown = sorted(set(raw) - set(levels.NEEDS))
    if unknown:
        raise SceneError(
            f"{source}: 'needs' has unknown {quote(unknown)}; expected {list(levels.NEEDS)}"
        )
    return tuple(n for n in levels.NEEDS if n in raw or n == "gas_volume")


def scene_from_dict(data: Any, source: str = "scene") -> Scene:
    if not isinstance(data, dict):
        raise SceneError(f"{source}: a scene must be a mapping")
    known = {"name", "description", "needs", "object"}
    unknown = set(data) - known - {"model"}
    if unknown:
        raise SceneError(
            f"{source}: unknown key(s) {quote(sorted(map(str, unknown)))}; expected {sorted(known)}"
        )
    name, description = data.get("name", Path(source).stem), data.get("description", "")
    for key, text in (("name", name), ("description", description)):
        if not isinstance(text, str):
            raise SceneError(f"{source}: '{key}' must be a string, got {quote(text)}")
    needs = _needs(source, data)
    obj = data.get("object")
    if obj is None:
        if set(needs) - {"gas_volume"}:
            raise SceneError(f"{source}: 'needs' {list(needs)} need an 'object'")
        return Scene(name=name, description=description, object_present=False)
    if not isinstance(obj, dict):
        raise SceneError(f"{source}: 'object' must be a mapping or null")
    obj_keys = {
        "surface",
        "weight_n",
        "contact_delay_s",
        "seal_duration_s",
        "disturbance",
        "curvature_per_mm",
        "surface_distance_mm",
    }
    unknown = set(obj) - obj_keys
    if unknown:
        raise SceneError(f"{source}: unknown object key(s) {quote(sorted(map(str, unknown)))}")
    surface = obj.get("surface", "smooth")
    if not isinstance(surface, str) or surface not in SURFACES:
        raise SceneError(
            f"{source}: 'object.surface' must be one of {SURFACES}, got {quote(surface)}"
        )
    disturbance = None
    if obj.get("disturbance") is not None:
        dist = obj["disturbance"]
        if not isinstance(dist, dict) or set(dist) != {"after_seal_s", "load_n"}:
            raise SceneError(f"{source}: 'object.disturbance' needs after_seal_s and load_n")
        disturbance = Disturbance(
            _number(source, dist, "after_seal_s", 0.0, 0.0), _number(source, dist, "load_n", 0, 0)
        )
    return Scene(
        name=name,
        description=description,
        object_present=True,
        needs=needs,
        curvature_per_mm=_curvature(source, needs, obj),
        surface_distance_mm=_surface_distance(source, needs, obj),
        surface=surface,
        weight_n=_number(source, obj, "weight_n", 0.05, 0.0),
        contact_delay_s=_number(source, obj, "contact_delay_s", 2.0, 0.0),
        seal_duration_s=_number(source, obj, "seal_duration_s", 0.02, 0.001),
        disturbance=disturbance,
    )


def _curvature(source: str, needs: tuple[str, ...], obj: dict[str, Any]) -> float:
    """object.curvature_per_mm: required and > 0 for the curved needs, refused otherwise
    (where it would be silently ignored)."""
    key = "'object.curvature_per_mm'"
    if not set(CURVED_NEEDS) & set(needs):
        if "curvature_per_mm" in obj:
            raise SceneError(
                f"{source}: {key} is only used with the needs {list(CURVED_NEEDS)} "
                "(without them all suckers meet the object together)"
            )
        return 0.0
    if "curvature_per_mm" not in obj:
        raise SceneError(f"{source}: the needs {list(CURVED_NEEDS)} need {key} (> 0, 1/mm)")
    value = obj["curvature_per_mm"]
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise SceneError(f"{source}: {key} must be a number, got {quote(value)}")
    if value <= 0.0:
        raise SceneError(
            f"{source}: {key} must be > 0 (1/radius in 1/mm), got {value!r}; "
            "a flat object needs no sucker_contact_count"
        )
    if not MIN_CURVATURE_PER_MM <= value <= MAX_CURVATURE_PER_MM:
        raise SceneError(
            f"{source}: {key} must be in [{MIN_CURVATURE_PER_MM}, {MAX_CURVATURE_PER_MM}] "
            f"(objects from 5 mm to 20 m across), got {value!r}"
        )
    return float(value)


def _surface_distance(source: str, needs: tuple[str, ...], obj: dict[str, Any]) -> float:
    key = "object.surface_distance_mm"
    if "tip_force" not in needs:
        if "surface_distance_mm" in obj:
            raise SceneError(f"{source}: '{key}' is only used with the need 'tip_force'")
        return 0.0
    if "surface_distance_mm" not in obj:
        raise SceneError(
            f"{source}: the need 'tip_force' needs '{key}' (mm from the arm's inner line)"
        )
    value = _number(source, obj, "surface_distance_mm", 0.0, 0.0)
    if value > 400.0:
        raise SceneError(f"{source}: '{key}' must be <= 400 mm, got {value!r}")
    return value


def load_scene(name_or_path: str) -> Scene:
    """Load a scene by file path, or by name from the package's config/scenes (read by
    yaml_file.read_yaml: a hostile file is refused in one line)."""
    path = config_file("scenes", name_or_path)
    if missing := missing_name("scenes", name_or_path):
        raise SceneError(f"scene file {shown(path)}: {missing}")
    try:
        data = read_yaml(path)
    except YamlFileError as exc:
        raise SceneError(f"scene file {exc}") from None
    return scene_from_dict(data, shown(path))


class SceneContactState(StrEnum):
    """Where a SceneContact is, in the simulated world (the task's ContactDetector has its own
    ContactState: what it concludes from the vacuum line)."""

    AWAY = "away"  # vacuum off: the arm is not at the object
    APPROACHING = "approaching"
    SEALING = "sealing"
    SEALED = "sealed"
    DETACHED = "detached"  # slipped off; stays off until the vacuum is cycled


class SceneContact:
    """Sucker contact over time for one scene: the sealed fraction the vacuum line sees.

    What the scene needs of the actuator model is answered once, here, by the levels
    model.levels picks (``models``; ``describe`` says which, at what cost): for a scene that
    counts suckers, the touching count vs inflation pressure is tabulated, so each 0.5 ms
    sub-step costs one table look-up.
    """

    def __init__(self, scene: Scene, alpha_deg: float) -> None:
        self.scene = scene
        self.alpha_deg = alpha_deg
        self.state = SceneContactState.AWAY
        self._since = 0.0
        self.sealed_at: float | None = None
        self.detached_at: float | None = None
        self.touch: TouchTable | None = None
        self.per_sucker_n = 0.0
        try:
            self.models = levels.SceneModels(
                scene.needs if scene.object_present else ("gas_volume",),
                alpha_deg,
                scene.curvature_per_mm,
                scene.surface_distance_mm,
            )
            if scene.counts_suckers and scene.object_present:
                self.touch = self.models.touch
                # each engaged cup holds its share of the arm's predicted flat pull-off
                self.per_sucker_n = (
                    flat_pull_off_n(alpha_deg, scene.surface) / self.models.touch.connected
                    if self.models.touch is not None
                    else 0.0
                )
        except ModelError as exc:
            raise SceneError(
                f"scene {scene.name!r}: the actuator model cannot answer: {exc}"
            ) from None

    def describe(self) -> str:
        """Which model level answers each of the scene's needs, and what holds the object
        (printed at start-up)."""
        text = self.models.describe()
        if not self.scene.object_present:
            return text
        full = flat_pull_off_n(self.alpha_deg, self.scene.surface)
        how = (
            f"each engaged sucker's share, {self.per_sucker_n:.3f} N"
            if self.touch is not None
            else "all connected suckers sealed"
        )
        return (
            f"{text}\nsucker hold: level 4 pull-off, predicted (model.pulloff, tabulated): "
            f"{full:.2f} N at -80 kPa on this {self.scene.surface} surface; {how}"
        )

    def pull_off_n(self, vacuum_kpa: float, inflation_kpa: float) -> float:
        """Holding force now: the arm's predicted flat pull-off (all connected suckers sealed), or
        a per-sucker share of it x the engaged count for a curved scene; both scaled by the
        vacuum depth."""
        if self.touch is None:
            return self.scene.pull_off_n(self.alpha_deg, vacuum_kpa)
        count = self.touch.count_at(inflation_kpa)
        return self.per_sucker_n * count * max(0.0, vacuum_kpa / REFERENCE_VACUUM_KPA)

    def update(
        self, now: float, vacuum_on: bool, vacuum_kpa: float, inflation_kpa: float = 0.0
    ) -> float:
        """Advance the contact state; return the sealed fraction of the suckers (0..1).

        ``inflation_kpa`` (the arm's chamber pressure) matters to bend scenes only: it decides
        how many suckers touch, and it is read live, so inflating after the seal can peel
        suckers off (or bring more onto the object)."""
        scene = self.scene
        if not vacuum_on:
            self.state = SceneContactState.AWAY
            return 0.0
        if self.state is SceneContactState.AWAY:
            self.state, self._since = SceneContactState.APPROACHING, now
        if not scene.object_present:
            return 0.0
        if (
            self.state is SceneContactState.APPROACHING
            and now - self._since >= scene.contact_delay_s
        ):
            self.state, self._since = SceneContactState.SEALING, now
        touching = 1.0  # share of the connected suckers on the object
        touch = self.touch
        if touch is not None:
            touching = touch.count_at(inflation_kpa) / touch.connected
        if self.state is SceneContactState.SEALING:
            fraction = (now - self._since) / scene.seal_duration_s
            if fraction < 1.0:
                return fraction * touching
            self.state, self._since, self.sealed_at = SceneContactState.SEALED, now, now
        if self.state is SceneContactState.SEALED:
            load = scene.weight_n
            dist = scene.disturbance
            if dist is not None and now - self._since >= dist.after_seal_s:
                load += dist.load_n
            if load > self.pull_off_n(vacuum_kpa, inflation_kpa) and now > self._since + 0.5:
                # Grace of 0.5 s after sealing: the line is still pulling down to full depth.
                self.state, self.detached_at = SceneContactState.DETACHED, now
                return 0.0
            return touching
        return 0.0
