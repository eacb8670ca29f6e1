"""The driver's settings: one typed object from its parameters to the links (no ROS).

Every field is named after the parameter that sets it (the simulated board's take a `sim_`
prefix), so the parameters map onto the dataclasses by name, never copied field by field, and a
concept keeps one name from the parameter file to the wire.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import TYPE_CHECKING, Any, TypeVar

from .emulated.factory import EMULATED_PORTS, EmulatedBoards
from .hardware import HardwareSettings
from .link import LinkSettings, PortRouter, SerialPorts, TransportFactory
from .safety import EnvelopeError, SafetyEnvelope, dwell_threshold_for
from .sim.factory import SimBoards, SimSettings
from .sim.scene import SceneError

SIM_PORT = "sim"
SIMULATED_PORTS = frozenset({SIM_PORT, *EMULATED_PORTS})  # boards this process starts itself
SIM_PREFIX = "sim_"
if TYPE_CHECKING:
    from _typeshed import DataclassInstance

T = TypeVar("T", bound="DataclassInstance")


class SettingsError(ValueError):
    """A parameter value the driver cannot run with; the message names the parameter."""


@dataclass(frozen=True)
class DriverSettings:
    hardware: HardwareSettings
    sim: SimSettings | None = None  # only when a port is 'sim'

    @property
    def sim_ports(self) -> bool:
        """A port is the simulated board, or the firmware emulated on the simulated rig."""
        return bool(SIMULATED_PORTS & {self.hardware.port, self.hardware.vacuum_port})


def _by_name(cls: type[T], values: Mapping[str, Any], prefix: str = "", **nested: Any) -> T:
    """`cls` built from the values named like its fields; fields not given keep defaults."""
    given = {
        f.name: values[prefix + f.name]
        for f in fields(cls)
        if prefix + f.name in values and f.name not in nested
    }
    return cls(**given, **nested)


def driver_settings(values: Mapping[str, Any]) -> DriverSettings:
    """Build and cross-check the settings; raise SettingsError naming the culprit."""
    # The dwell threshold is no parameter: it follows the maximum (safety.dwell_threshold_for),
    # so no maximum in the parameter's range is refused for it.
    default_max = SafetyEnvelope().max_inflation_kpa
    threshold = dwell_threshold_for(values.get("max_inflation_kpa", default_max))
    try:
        envelope = _by_name(SafetyEnvelope, values, dwell_threshold_kpa=threshold)
    except EnvelopeError as exc:
        raise SettingsError(f"parameter {exc}") from exc
    link = _by_name(LinkSettings, values)
    hardware = _by_name(HardwareSettings, values, link=link, envelope=envelope)
    if link.heartbeat_period_s * 1000.0 >= hardware.watchdog_timeout_ms / 2:
        raise SettingsError(
            f"parameter 'heartbeat_period_s' ({link.heartbeat_period_s!r} s) must be under half "
            f"of 'watchdog_timeout_ms' ({hardware.watchdog_timeout_ms!r} ms): one lost heartbeat "
            "must not trip the board's watchdog"
        )
    try:
        envelope.check_vacuum(hardware.vacuum_level_kpa)
    except EnvelopeError as exc:
        raise SettingsError(f"parameter 'vacuum_level_kpa': {exc}") from exc
    if hardware.vacuum_port and hardware.vacuum_port == hardware.port != SIM_PORT:
        raise SettingsError("parameter 'vacuum_port' names the same port as 'port'; leave it ''")
    settings = DriverSettings(hardware)
    if not settings.sim_ports:
        return settings
    sim = _by_name(SimSettings, values, SIM_PREFIX)
    try:
        sim.load()
    except SceneError as exc:
        raise SettingsError(f"parameter 'sim_scene': {exc}") from exc
    except ValueError as exc:
        raise SettingsError(f"parameter 'sim_gripper': {exc}") from exc
    return DriverSettings(hardware, sim)


def transports_for(settings: DriverSettings) -> TransportFactory:
    """Serial ports, with port 'sim' routed to simulated boards in this process and 'emulated'
    to the reference firmware on an emulated MCU (octogripper_ros.emulated)."""
    serial_ports = SerialPorts(settings.hardware.link.baud)
    if settings.sim is None:
        return serial_ports
    routes: dict[str, TransportFactory] = {SIM_PORT: SimBoards(settings.sim, serial_ports.baud)}
    emulated = EmulatedBoards(settings.sim, serial_ports.baud)  # 'emulated', '...-proportional'
    routes.update(dict.fromkeys(EMULATED_PORTS, emulated))
    return PortRouter(routes, serial_ports)
