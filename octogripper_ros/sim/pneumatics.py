"""Lumped pneumatics of the two lines: a flow-limited inflation line and a vacuum line.

Inflation: the regulator feeds free air into the actuator's chamber through a flow-limited
valve. Gas balance, d(P_abs V)/dt = P_atm q, with V = V0 r(P) (the chamber balloons as it is
pressurised) gives dP/dt = P_atm q / (V0 (r + P_abs r')). The supply's flow limit is calibrated
so that a fill from 0 to the reference pressure takes the profile's published time.

Vacuum: the generator pulls the line toward a level set by how many suckers are sealed:
near -60 kPa with the suckers open (air streams in), about -80 kPa once they all seal.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

ATMOSPHERE_KPA = 101.325

VolumeRatio = Callable[[float], float]  # chamber volume / undeformed volume at gauge kPa


def rigid_chamber(_gauge_kpa: float) -> float:
    return 1.0


@dataclass(frozen=True)
class InflationParams:
    chamber_volume_mm3: float  # undeformed chamber volume of the actuator
    fill_time_s: float  # published time of a full bend from 0 to reference_kpa
    reference_kpa: float = 250.0
    proportional_band_kpa: float = 8.0  # regulator opens fully this far from its target
    exhaust_flow_factor: float = 2.0  # exhaust valve flow relative to the supply's
    leak_per_s: float = 0.0  # leak: fraction of the gauge pressure lost per second


def _gas_content(volume_ratio: VolumeRatio, gauge_kpa: float) -> float:
    """P_abs * V / V0 in kPa: the gas in the chamber in units of free air at 1 kPa."""
    return (ATMOSPHERE_KPA + gauge_kpa) * volume_ratio(gauge_kpa)


class InflationLine:
    def __init__(self, params: InflationParams, volume_ratio: VolumeRatio = rigid_chamber):
        if params.chamber_volume_mm3 <= 0 or params.fill_time_s <= 0:
            raise ValueError("chamber volume and fill time must be positive")
        self.params = params
        self.volume_ratio = volume_ratio
        gas_needed = _gas_content(volume_ratio, params.reference_kpa) - _gas_content(
            volume_ratio, 0.0
        )
        # Free-air flow (mm^3/s at 1 atm) that fills the chamber in the published time.
        self.max_flow = (
            params.chamber_volume_mm3 * gas_needed / (ATMOSPHERE_KPA * params.fill_time_s)
        )
        self.pressure_kpa = 0.0
        self.peak_kpa = 0.0  # the highest the chamber reached, at any physics sub-step
        self.target_kpa = 0.0
        self.leak_per_s = params.leak_per_s

    def _compliance(self, p: float) -> float:
        """d(P_abs r)/dP, the gas needed per kPa of rise, by a central difference."""
        h = 0.5
        lo = max(p - h, -ATMOSPHERE_KPA + 1.0)
        return (_gas_content(self.volume_ratio, p + h) - _gas_content(self.volume_ratio, lo)) / (
            p + h - lo
        )

    def valve_opening(self) -> float:
        """-1 (exhaust fully open) .. +1 (supply fully open): the regulator's proportional law.
        A board that drives the valves itself (octogripper_ros.emulated) overrides this."""
        error = self.target_kpa - self.pressure_kpa
        return max(-1.0, min(1.0, error / self.params.proportional_band_kpa))

    def step(self, dt: float) -> None:
        """Advance by dt seconds; dt must stay well under the regulator's ~5 ms time constant."""
        p = self.params
        opening = self.valve_opening()
        flow = self.max_flow * (opening if opening > 0 else opening * p.exhaust_flow_factor)
        dp = ATMOSPHERE_KPA * flow / (p.chamber_volume_mm3 * self._compliance(self.pressure_kpa))
        dp -= self.leak_per_s * self.pressure_kpa  # leak: gauge pressure decays proportionally
        self.pressure_kpa = max(0.0, self.pressure_kpa + dp * dt)
        self.peak_kpa = max(self.peak_kpa, self.pressure_kpa)


@dataclass(frozen=True)
class VacuumParams:
    open_level_kpa: float = -60.0  # suckers open: the generator's flow balances the inflow
    sealed_level_kpa: float = -80.0  # all suckers sealed
    pull_down_tau_s: float = 0.3  # first-order pull-down after the generator starts
    seal_tau_s: float = 0.012  # the line's fast response once the inflow is cut
    release_tau_s: float = 0.05  # vent valve back to ambient


class VacuumLine:
    def __init__(self, params: VacuumParams) -> None:
        self.params = params
        self.pressure_kpa = 0.0
        self.level_kpa = 0.0  # commanded generator level (0 = off)
        self.sealed_fraction = 0.0  # share of the connected suckers sealed on a surface
        self.extra_leak_kpa = 0.0  # a leak in the line raises every level by this much

    @property
    def on(self) -> bool:
        return self.level_kpa < 0.0

    def equilibrium_kpa(self) -> float:
        if not self.on:
            return 0.0
        p = self.params
        depth = self.level_kpa / p.sealed_level_kpa  # commanded level relative to the full one
        open_to_sealed = p.open_level_kpa + (p.sealed_level_kpa - p.open_level_kpa) * (
            self.sealed_fraction
        )
        return min(0.0, open_to_sealed * depth + self.extra_leak_kpa)

    def step(self, dt: float) -> None:
        target = self.equilibrium_kpa()
        p = self.params
        if not self.on:
            tau = p.release_tau_s
        elif self.sealed_fraction == 0.0 and target <= self.pressure_kpa:
            tau = p.pull_down_tau_s  # the generator evacuating the line against open suckers
        else:
            tau = p.seal_tau_s  # a seal cuts the inflow, or air rushes in as a sucker lets go
        self.pressure_kpa += (target - self.pressure_kpa) * (1.0 - math.exp(-dt / tau))
