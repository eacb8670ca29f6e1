"""Scenes: what the suckers meet, when, and what load the object puts on them.

A scene file (YAML under config/scenes/) describes one object. Each time the vacuum is switched
on, the arm is taken to approach the object: the suckers touch it `contact_delay_s` later and
seal over `seal_duration_s`. While sealed, the object stays attached as long as the suckers'
holding force (pull-off force scaled by the vacuum depth) exceeds its weight plus any
disturbance load. Switching the vacuum off releases it.

``model`` says how much of the arm a scene needs. ``lumped`` (default): all connected suckers
meet the object together. ``bend``: the object is curved (``object.curvature_per_mm``) and how
many suckers touch it depends on the arm's bend shape at the current inflation pressure
(sim.contact_geometry); only those seal, and the holding force is a per-sucker share times
their count.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import Any

import yaml

from ..resources import config_file
from .contact_geometry import TouchTable, touch_table

# Pull-off force at -80 kPa on a flat surface, by gripper and surface (PAPER_FACTS, Attachment).
# The alpha=9 deg rough-surface values are not published: scaled by the alpha=4.5 deg ratios.
PULL_OFF_N = {
    4.5: {"smooth": 1.31, "rough_20um": 1.86, "rough_200um": 0.81},
    9.0: {"smooth": 6.59, "rough_20um": 6.59 * 1.86 / 1.31, "rough_200um": 6.59 * 0.81 / 1.31},
}
SURFACES = ("smooth", "rough_20um", "rough_200um")
REFERENCE_VACUUM_KPA = -80.0
MODELS = ("lumped", "bend")

# Best pull-off on the seed's curved surface and its curvature (PAPER_FACTS, Attachment). The
# bend model's per-sucker share is this force over the touching count at the model's own best
# pressure on that surface, so the published best is reproduced wherever the model puts it.
CURVED_REFERENCE_PER_MM = 1.0 / 260.0
CURVED_PULL_OFF_N = {4.5: 1.85, 9.0: 6.55}
MAX_CURVATURE_PER_MM = 0.4  # a 5 mm object, the smallest the seed gripped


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
    model: str = "lumped"
    curvature_per_mm: float = 0.0  # object surface curvature, used by model "bend" only

    def pull_off_n(self, alpha_deg: float, vacuum_kpa: float) -> float:
        """Holding force of the fully sealed suckers at the given vacuum level."""
        table = PULL_OFF_N[min(PULL_OFF_N, key=lambda a: abs(a - alpha_deg))]
        return table[self.surface] * max(0.0, vacuum_kpa / REFERENCE_VACUUM_KPA)


def _number(source: str, data: dict[str, Any], key: str, default: float, lo: float) -> float:
    value = data.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise SceneError(f"{source}: '{key}' must be a number, got {value!r}")
    if value < lo:
        raise SceneError(f"{source}: '{key}' must be >= {lo}, got {value!r}")
    return float(value)


def scene_from_dict(data: Any, source: str = "scene") -> Scene:
    if not isinstance(data, dict):
        raise SceneError(f"{source}: a scene must be a mapping")
    known = {"name", "description", "model", "object"}
    unknown = set(data) - known
    if unknown:
        raise SceneError(f"{source}: unknown key(s) {sorted(unknown)}; expected {sorted(known)}")
    name = data.get("name", Path(source).stem)
    model = data.get("model", "lumped")
    if model not in MODELS:
        raise SceneError(f"{source}: 'model' must be one of {MODELS}, got {model!r}")
    obj = data.get("object")
    if obj is None:
        if model == "bend":
            raise SceneError(f"{source}: 'model: bend' needs an 'object' with curvature_per_mm")
        return Scene(
            name=str(name), description=str(data.get("description", "")), object_present=False
        )
    if not isinstance(obj, dict):
        raise SceneError(f"{source}: 'object' must be a mapping or null")
    obj_keys = {
        "surface",
        "weight_n",
        "contact_delay_s",
        "seal_duration_s",
        "disturbance",
        "curvature_per_mm",
    }
    unknown = set(obj) - obj_keys
    if unknown:
        raise SceneError(f"{source}: unknown object key(s) {sorted(unknown)}")
    surface = obj.get("surface", "smooth")
    if surface not in SURFACES:
        raise SceneError(f"{source}: 'object.surface' must be one of {SURFACES}, got {surface!r}")
    disturbance = None
    if obj.get("disturbance") is not None:
        dist = obj["disturbance"]
        if not isinstance(dist, dict) or set(dist) != {"after_seal_s", "load_n"}:
            raise SceneError(f"{source}: 'object.disturbance' needs after_seal_s and load_n")
        disturbance = Disturbance(
            _number(source, dist, "after_seal_s", 0.0, 0.0), _number(source, dist, "load_n", 0, 0)
        )
    curvature = _curvature(source, model, obj)
    return Scene(
        name=str(name),
        description=str(data.get("description", "")),
        object_present=True,
        model=model,
        curvature_per_mm=curvature,
        surface=surface,
        weight_n=_number(source, obj, "weight_n", 0.05, 0.0),
        contact_delay_s=_number(source, obj, "contact_delay_s", 2.0, 0.0),
        seal_duration_s=_number(source, obj, "seal_duration_s", 0.02, 0.001),
        disturbance=disturbance,
    )


def _curvature(source: str, model: str, obj: dict[str, Any]) -> float:
    """object.curvature_per_mm: required and > 0 for 'bend', refused for 'lumped' (where it
    would be silently ignored)."""
    if model == "lumped":
        if "curvature_per_mm" in obj:
            raise SceneError(
                f"{source}: 'object.curvature_per_mm' is only used with 'model: bend' "
                "(a lumped scene ignores the arm's shape)"
            )
        return 0.0
    if "curvature_per_mm" not in obj:
        raise SceneError(f"{source}: 'model: bend' needs 'object.curvature_per_mm' (> 0, 1/mm)")
    value = obj["curvature_per_mm"]
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise SceneError(f"{source}: 'object.curvature_per_mm' must be a number, got {value!r}")
    if value <= 0.0:
        raise SceneError(
            f"{source}: 'object.curvature_per_mm' must be > 0 (1/radius in 1/mm), got {value!r}; "
            "a flat object is 'model: lumped'"
        )
    if value > MAX_CURVATURE_PER_MM:
        raise SceneError(
            f"{source}: 'object.curvature_per_mm' must be <= {MAX_CURVATURE_PER_MM} "
            f"(objects down to 5 mm across were gripped), got {value!r}"
        )
    return float(value)


def load_scene(name_or_path: str) -> Scene:
    """Load a scene by file path, or by name from the package's config/scenes."""
    path = config_file("scenes", name_or_path)
    if not path.is_file():
        raise SceneError(f"scene file {path} does not exist")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise SceneError(f"{path}: malformed YAML: {exc}") from exc
    return scene_from_dict(data, str(path))


class ContactState(StrEnum):
    AWAY = "away"  # vacuum off: the arm is not at the object
    APPROACHING = "approaching"
    SEALING = "sealing"
    SEALED = "sealed"
    DETACHED = "detached"  # slipped off; stays off until the vacuum is cycled


def _nearest(table: dict[float, Any], alpha_deg: float) -> Any:
    return table[min(table, key=lambda a: abs(a - alpha_deg))]


class SceneContact:
    """Sucker contact over time for one scene: the sealed fraction the vacuum line sees.

    For a ``bend`` scene the touching count vs inflation pressure is tabulated here, once
    (sim.contact_geometry), so each 0.5 ms sub-step costs one table look-up.
    """

    def __init__(self, scene: Scene, alpha_deg: float) -> None:
        self.scene = scene
        self.alpha_deg = alpha_deg
        self.state = ContactState.AWAY
        self._since = 0.0
        self.sealed_at: float | None = None
        self.detached_at: float | None = None
        self.touch: TouchTable | None = None
        self.per_sucker_n = 0.0
        if scene.model == "bend" and scene.object_present:
            self.touch = touch_table(alpha_deg, scene.curvature_per_mm)
            _, best = touch_table(alpha_deg, CURVED_REFERENCE_PER_MM).peak()
            # Calibrated on the seed's curved surface (treated as smooth); other finishes
            # scale it as they scale the flat pull-off.
            surface = _nearest(PULL_OFF_N, alpha_deg)
            self.per_sucker_n = (
                _nearest(CURVED_PULL_OFF_N, alpha_deg)
                / max(best, 1)
                * surface[scene.surface]
                / surface["smooth"]
            )

    def pull_off_n(self, vacuum_kpa: float, inflation_kpa: float) -> float:
        """Holding force now: the lumped scene's full pull-off, or per-sucker share x touching
        count for a bend scene; both scaled by the vacuum depth."""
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
            self.state = ContactState.AWAY
            return 0.0
        if self.state is ContactState.AWAY:
            self.state, self._since = ContactState.APPROACHING, now
        if not scene.object_present:
            return 0.0
        if self.state is ContactState.APPROACHING and now - self._since >= scene.contact_delay_s:
            self.state, self._since = ContactState.SEALING, now
        touching = 1.0  # share of the connected suckers on the object
        touch = self.touch
        if touch is not None:
            touching = touch.count_at(inflation_kpa) / touch.connected
        if self.state is ContactState.SEALING:
            fraction = (now - self._since) / scene.seal_duration_s
            if fraction < 1.0:
                return fraction * touching
            self.state, self._since, self.sealed_at = ContactState.SEALED, now, now
        if self.state is ContactState.SEALED:
            load = scene.weight_n
            dist = scene.disturbance
            if dist is not None and now - self._since >= dist.after_seal_s:
                load += dist.load_n
            if load > self.pull_off_n(vacuum_kpa, inflation_kpa) and now > self._since + 0.5:
                # Grace of 0.5 s after sealing: the line is still pulling down to full depth.
                self.state, self.detached_at = ContactState.DETACHED, now
                return 0.0
            return touching
        return 0.0
