"""The physical side of the simulated board: both lines, their sensors, and the scene.

Physics advances lazily to whatever time a caller asks for, in sub-steps short enough for the
regulator's time constant, so one world can sit behind one board or be shared by two boards
(regulator and vacuum generator on separate ports).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .pneumatics import (
    InflationLine,
    InflationParams,
    VacuumLine,
    VacuumParams,
    VolumeRatio,
    rigid_chamber,
)
from .scene import Scene, SceneContact

MAX_SUBSTEP_S = 0.0005


@dataclass(frozen=True)
class SensorParams:
    noise_kpa: float = 0.3  # standard deviation of each reading
    offset_kpa: float = 0.0  # calibration offset of the sensor
    seed: int | None = None


@dataclass(frozen=True)
class GripperParams:
    """What the sim needs of the gripper: its taper, chamber volume and fill time."""

    alpha_deg: float = 4.5
    chamber_volume_mm3: float = 2236.0
    fill_time_s: float = 0.3  # 0 -> 250 kPa, as published: 0.3 s at 4.5 deg, 1.2 s at 9 deg
    volume_ratio: VolumeRatio = rigid_chamber  # chamber gas volume / undeformed, by pressure


@dataclass
class SimWorld:
    gripper: GripperParams
    scene: Scene
    inflation_sensor: SensorParams = field(default_factory=SensorParams)
    vacuum_sensor: SensorParams = field(default_factory=SensorParams)
    vacuum_params: VacuumParams = field(default_factory=VacuumParams)
    leak_per_s: float = 0.0

    def __post_init__(self) -> None:
        params = InflationParams(
            chamber_volume_mm3=self.gripper.chamber_volume_mm3,
            fill_time_s=self.gripper.fill_time_s,
            leak_per_s=self.leak_per_s,
        )
        self.inflation = InflationLine(params, self.gripper.volume_ratio)
        self.vacuum = VacuumLine(self.vacuum_params)
        self.contact = SceneContact(self.scene, self.gripper.alpha_deg)
        self.time = 0.0
        self._started = False
        self._rng_inf = np.random.default_rng(self.inflation_sensor.seed)
        self._rng_vac = np.random.default_rng(
            None if self.vacuum_sensor.seed is None else self.vacuum_sensor.seed + 1
        )

    def advance_to(self, now: float) -> None:
        if not self._started:
            self.time, self._started = now, True
            return
        remaining = now - self.time
        if remaining <= 0.0:
            return
        steps = max(1, math.ceil(remaining / MAX_SUBSTEP_S))
        dt = remaining / steps
        for _ in range(steps):
            self.time += dt
            self.vacuum.sealed_fraction = self.contact.update(
                self.time, self.vacuum.on, self.vacuum.pressure_kpa, self.inflation.pressure_kpa
            )
            self.inflation.step(dt)
            self.vacuum.step(dt)
        self.time = now

    def set_leak(self, leak_per_s: float) -> None:
        self.inflation.leak_per_s = leak_per_s

    def read_inflation_kpa(self) -> float:
        s = self.inflation_sensor
        return self.inflation.pressure_kpa + s.offset_kpa + s.noise_kpa * self._rng_inf.normal()

    def read_vacuum_kpa(self) -> float:
        s = self.vacuum_sensor
        return self.vacuum.pressure_kpa + s.offset_kpa + s.noise_kpa * self._rng_vac.normal()
