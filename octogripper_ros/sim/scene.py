"""Scenes: what the suckers meet, when, and what load the object puts on them.

A scene file (YAML under config/scenes/) describes one object. Each time the vacuum is switched
on, the arm is taken to approach the object: the suckers touch it `contact_delay_s` later and
seal over `seal_duration_s`. While sealed, the object stays attached as long as the suckers'
holding force (pull-off force scaled by the vacuum depth) exceeds its weight plus any
disturbance load. Switching the vacuum off releases it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import Any

import yaml

from ..resources import config_file

# Pull-off force at -80 kPa on a flat surface, by gripper and surface (PAPER_FACTS, Attachment).
# The alpha=9 deg rough-surface values are not published: scaled by the alpha=4.5 deg ratios.
PULL_OFF_N = {
    4.5: {"smooth": 1.31, "rough_20um": 1.86, "rough_200um": 0.81},
    9.0: {"smooth": 6.59, "rough_20um": 6.59 * 1.86 / 1.31, "rough_200um": 6.59 * 0.81 / 1.31},
}
SURFACES = ("smooth", "rough_20um", "rough_200um")
REFERENCE_VACUUM_KPA = -80.0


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
    known = {"name", "description", "object"}
    unknown = set(data) - known
    if unknown:
        raise SceneError(f"{source}: unknown key(s) {sorted(unknown)}; expected {sorted(known)}")
    name = data.get("name", Path(source).stem)
    obj = data.get("object")
    if obj is None:
        return Scene(
            name=str(name), description=str(data.get("description", "")), object_present=False
        )
    if not isinstance(obj, dict):
        raise SceneError(f"{source}: 'object' must be a mapping or null")
    obj_keys = {"surface", "weight_n", "contact_delay_s", "seal_duration_s", "disturbance"}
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
    return Scene(
        name=str(name),
        description=str(data.get("description", "")),
        object_present=True,
        surface=surface,
        weight_n=_number(source, obj, "weight_n", 0.05, 0.0),
        contact_delay_s=_number(source, obj, "contact_delay_s", 2.0, 0.0),
        seal_duration_s=_number(source, obj, "seal_duration_s", 0.02, 0.001),
        disturbance=disturbance,
    )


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


class SceneContact:
    """Sucker contact over time for one scene: the sealed fraction the vacuum line sees."""

    def __init__(self, scene: Scene, alpha_deg: float) -> None:
        self.scene = scene
        self.alpha_deg = alpha_deg
        self.state = ContactState.AWAY
        self._since = 0.0
        self.sealed_at: float | None = None
        self.detached_at: float | None = None

    def update(self, now: float, vacuum_on: bool, vacuum_kpa: float) -> float:
        """Advance the contact state; return the sealed fraction of the suckers (0..1)."""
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
        if self.state is ContactState.SEALING:
            fraction = (now - self._since) / scene.seal_duration_s
            if fraction < 1.0:
                return fraction
            self.state, self._since, self.sealed_at = ContactState.SEALED, now, now
        if self.state is ContactState.SEALED:
            load = scene.weight_n
            dist = scene.disturbance
            if dist is not None and now - self._since >= dist.after_seal_s:
                load += dist.load_n
            if load > scene.pull_off_n(self.alpha_deg, vacuum_kpa) and now > self._since + 0.5:
                # Grace of 0.5 s after sealing: the line is still pulling down to full depth.
                self.state, self.detached_at = ContactState.DETACHED, now
                return 0.0
            return 1.0
        return 0.0
