"""The rig the firmware drives: the simulated board's own pneumatics and scene, with the
valves switched by the firmware's pins instead of the simulated regulator's law.

Same gas balance, chamber compliance, supply flow, vacuum levels and contact as
octogripper_ros.sim (nothing is re-implemented but the valves): a fill valve passes the
supply's full flow, the exhaust valve twice that outwards, a proportional valve anything in
between; the vacuum generator pulls the line to the level the suckers allow, and the vent
valve lets it back to ambient.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..sim.pneumatics import InflationLine, InflationParams, VacuumLine, VacuumParams, VolumeRatio
from ..sim.world import SimWorld
from .calibration import Calibration

# Bits of the valve byte the harness sends (firmware/include/pins.h names the pins).
FILL = 0x01  # fill valve energised (normally closed)
EXHAUST_CLOSED = 0x02  # exhaust valve energised (normally open)
VACUUM_ON = 0x04  # vacuum generator valve energised (normally closed)
VENT_CLOSED = 0x08  # vent valve energised (normally open)

OUTPUTS = ("valves", "proportional")


class ValveInflationLine(InflationLine):
    """The inflation line with its opening set from outside (-1 exhaust .. +1 supply)."""

    def __init__(self, params: InflationParams, volume_ratio: VolumeRatio) -> None:
        super().__init__(params, volume_ratio)
        self.opening = -1.0  # de-energised: the exhaust is open

    def valve_opening(self) -> float:
        return self.opening


class ValveVacuumLine(VacuumLine):
    """The vacuum line behind a generator valve and a vent valve."""

    def __init__(self, params: VacuumParams) -> None:
        super().__init__(params)
        self.generator_on = False
        self.vent_closed = False  # de-energised: vented

    @property
    def on(self) -> bool:
        """The board is holding vacuum (vent shut): what the suckers' contact model follows."""
        return self.vent_closed

    def equilibrium_kpa(self) -> float:
        if not (self.vent_closed and self.generator_on):
            return 0.0
        p = self.params
        level = p.open_level_kpa + (p.sealed_level_kpa - p.open_level_kpa) * self.sealed_fraction
        return min(0.0, level + self.extra_leak_kpa)

    def step(self, dt: float) -> None:
        p = self.params
        target = self.equilibrium_kpa()
        if not self.vent_closed:
            tau = p.release_tau_s
        elif self.generator_on:
            pulling_down = self.sealed_fraction == 0.0 and target <= self.pressure_kpa
            tau = p.pull_down_tau_s if pulling_down else p.seal_tau_s
        else:  # shut off: air comes in through the suckers that are not sealed
            unsealed = 1.0 - self.sealed_fraction
            if unsealed <= 0.0 and self.extra_leak_kpa == 0.0:
                return
            tau = p.seal_tau_s / max(unsealed, 1e-3)
        self.pressure_kpa += (target - self.pressure_kpa) * (1.0 - math.exp(-dt / tau))


@dataclass
class RigFaults:
    """Hardware faults a test can cause on the rig (not on the board)."""

    open_sensors: set[str] = field(default_factory=set)  # 'inflation' / 'vacuum': wire cut
    fill_stuck_open: bool = False
    exhaust_blocked: bool = False


class BoardPlant:
    def __init__(self, world: SimWorld, calibration: Calibration, output: str = "valves"):
        if output not in OUTPUTS:
            raise ValueError(f"unknown inflation output {output!r}; expected one of {OUTPUTS}")
        self.world = world
        self.calibration = calibration
        self.output = output
        self.faults = RigFaults()
        # The same line parameters and chamber, with valves the firmware switches.
        world.inflation = ValveInflationLine(world.inflation.params, world.inflation.volume_ratio)
        world.vacuum = ValveVacuumLine(world.vacuum.params)
        self.valves = 0

    def step(self, time_s: float, valves: int, pwm_duty: float) -> tuple[float, float]:
        """Advance to time_s under the outputs set so far, then take the new outputs; return
        both sensors' outputs as a fraction of their supply."""
        world = self.world
        world.advance_to(time_s)
        self.valves = valves
        inflation = world.inflation
        assert isinstance(inflation, ValveInflationLine)
        if self.output == "proportional":
            inflation.opening = max(-1.0, min(1.0, 2.0 * pwm_duty - 1.0))
        else:
            fill = bool(valves & FILL) or self.faults.fill_stuck_open
            exhaust = not valves & EXHAUST_CLOSED and not self.faults.exhaust_blocked
            factor = inflation.params.exhaust_flow_factor
            # Net flow in units of the supply's, as an opening of the line's flow law.
            net = (1.0 if fill else 0.0) - (factor if exhaust else 0.0)
            inflation.opening = net if net >= 0.0 else net / factor
        vacuum = world.vacuum
        assert isinstance(vacuum, ValveVacuumLine)
        vacuum.generator_on = bool(valves & VACUUM_ON)
        vacuum.vent_closed = bool(valves & VENT_CLOSED)
        return self._sensor("inflation"), self._sensor("vacuum")

    def _sensor(self, line: str) -> float:
        if line in self.faults.open_sensors:
            return 0.0  # the input's pull-down
        if line == "inflation":
            return self.calibration.inflation.supply_fraction(self.world.read_inflation_kpa())
        return self.calibration.vacuum.supply_fraction(self.world.read_vacuum_kpa())
